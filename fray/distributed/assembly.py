"""The client's side of the results: a still's tile grid and the mosaic that puts the
tiles' images together, and an animation's frames encoded into a video.

A tile is rendered by `fray.render(..., region=)` with exactly the pixels the whole
render has there, so the mosaic of all tiles is the single-process image, bit for bit
(with adaptive anti-aliasing too: the renderer pads each tile by the refinement's reach).
"""

from __future__ import annotations

import time

import numpy as np

__all__ = ["DEFAULT_TILE", "tile_grid", "Mosaic", "encode_video"]

DEFAULT_TILE = 256  # pixels a side: ~65536 camera rays, one band of the renderer

# What the renderer leaves in a pixel no sample reached: a tile not (yet) rendered.
_EMPTY = {"depth": np.inf, "object_id": -1.0}
# Counters summed over tiles; the other metadata is the same in every tile.
_SUMMED = ("step_limit_rays", "nan_rays", "texture_nan_hits", "samples")


def tile_grid(width, height, tile_w=DEFAULT_TILE, tile_h=None):
    """[((row, col), (x0, y0, x1, y1))] of the tiles covering the image, row-major."""
    tile_h = tile_h or tile_w
    return [((r, c), (x0, y0, min(width, x0 + tile_w), min(height, y0 + tile_h)))
            for r, y0 in enumerate(range(0, height, tile_h))
            for c, x0 in enumerate(range(0, width, tile_w))]


class Mosaic:
    """The whole image, filled in tile by tile (`add`); `image()` at any point, so an
    interrupted render keeps its finished tiles."""

    def __init__(self, width, height):
        self.width, self.height = width, height
        self.planes: dict[str, np.ndarray] = {}
        self.meta: dict = {}
        self.stats = None
        self.tiles = 0
        self.start = time.perf_counter()

    def add(self, img):
        """Put a tile's `fray.Image` (its metadata names its region) in place."""
        x0, y0, x1, y1 = img.metadata["region"]
        for name in img.names:
            plane = img[name]
            if name not in self.planes:
                self.planes[name] = np.full((self.height, self.width, *plane.shape[2:]),
                                            _EMPTY.get(name, 0.0), dtype=np.float32)
            self.planes[name][y0:y1, x0:x1] = plane
        for key, value in img.metadata.items():
            if key in _SUMMED:
                self.meta[key] = self.meta.get(key, 0) + value
            elif key not in ("region", "render_time", "scene_time", "rows_done"):
                self.meta.setdefault(key, value)
        if self.stats is None:
            self.stats = img.stats
        else:
            for name, value in vars(img.stats).items():
                if isinstance(value, int):
                    setattr(self.stats, name, getattr(self.stats, name) + value)
        self.tiles += 1

    def image(self, total_tiles):
        """The `fray.Image` of the tiles added so far, with metadata as a single render's
        (counters summed, `render_time` the wall time, `tiles_done` of the total)."""
        from ..engine.image import Image

        meta = {**self.meta, "render_time": round(time.perf_counter() - self.start, 4),
                "rows_done": self.height if self.tiles == total_tiles else 0,
                "tiles_done": f"{self.tiles}/{total_tiles}"}
        planes = dict(self.planes)
        img = Image(planes.pop("beauty"), planes.pop("alpha"), planes, meta)
        img.stats = self.stats
        return img


def encode_video(frames, out, fps, exposure=0.0):
    """Encode the EXR `frames` (paths, in order) into the H.264 video `out` (its
    extension picks the container) with the ffmpeg that imageio-ffmpeg ships; written
    atomically. Odd sizes are padded to even by repeating the last row or column."""
    import imageio_ffmpeg

    from ..engine.image import Image
    from ..io.atomic import atomic_write
    from ..io.png import to_srgb8

    first = Image.load(frames[0])
    h, w = first.height, first.width
    size = (w + w % 2, h + h % 2)
    with atomic_write(out) as temp:
        writer = imageio_ffmpeg.write_frames(str(temp), size, fps=fps, codec="libx264",
                                             pix_fmt_out="yuv420p", macro_block_size=2,
                                             quality=8, ffmpeg_log_level="error")
        writer.send(None)  # start ffmpeg
        try:
            for path in frames:
                img = first if path == frames[0] else Image.load(path)
                if (img.height, img.width) != (h, w):
                    raise ValueError(f"{path}: {img.width}x{img.height}, the first frame "
                                     f"is {w}x{h}")
                rgb = np.pad(to_srgb8(img.beauty, exposure),
                             ((0, h % 2), (0, w % 2), (0, 0)), mode="edge")
                writer.send(np.ascontiguousarray(rgb))
        finally:
            writer.close()
    return out
