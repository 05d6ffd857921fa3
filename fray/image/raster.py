"""Rasters as images: `sample(raster)` turns pixels (an array, a PNG or an EXR) into a
function (x, y) -> colour by bilinear filtering, so photographs compose with the rest.

The raster covers a window of the image plane, by default the same window
`render_image` gives an image of that size, so rendering `sample(r)` at r's size and
one sample per pixel centre gives r back.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..expr.node import Expr
from ..expr.vec import Vec
from .core import ImageError, ImageFn
from .kernels import BORDER_MODES, bilinear

__all__ = ["default_window", "load_raster", "sample", "srgb_decode"]


def default_window(width: int, height: int) -> tuple[float, float, float, float]:
    """(x0, y0, x1, y1) of a width x height image: y in [-1, 1], square pixels."""
    a = width / height
    return (-a, -1.0, a, 1.0)


def srgb_decode(encoded: np.ndarray) -> np.ndarray:
    """sRGB-encoded values in [0, 1] to linear (the inverse of fray.io.png.srgb_encode)."""
    e = np.asarray(encoded, dtype=np.float64)
    return np.where(e <= 0.04045, e / 12.92, ((e + 0.055) / 1.055) ** 2.4)


def load_raster(path: str | os.PathLike[str], srgb: bool = True) -> np.ndarray:
    """Pixels of a PNG (or any format Pillow reads) or an EXR as (H, W, 1 or 3) float64
    linear values. Integer (8/16-bit) files are sRGB-decoded unless `srgb=False`."""
    path = Path(path)
    try:
        if path.suffix.lower() == ".exr":
            from ..io.exr import read_exr

            channels, _ = read_exr(path)
            if all(c in channels for c in "RGB"):
                data = np.stack([channels[c] for c in "RGB"], axis=-1)
            elif len(channels) == 1 or "Y" in channels:
                data = np.asarray(channels.get("Y", next(iter(channels.values()))))[..., None]
            else:
                raise ImageError(f"cannot read raster {path}: no R, G, B or single channel "
                                 f"(it has {', '.join(channels)})")
            return np.asarray(data, dtype=np.float64)
        from PIL import Image as PILImage

        with PILImage.open(path) as im:
            top = {"F": 1.0, "I": 65535.0, "I;16": 65535.0}.get(im.mode, 255.0)
            mode = "F" if top != 255.0 else "L" if im.mode in ("1", "L", "LA") else "RGB"
            arr = np.asarray(im.convert(mode), dtype=np.float64) / top
            encoded = im.mode != "F"  # integer pixels are sRGB-encoded, floats linear
    except ImageError:
        raise
    except (OSError, ValueError) as e:
        raise ImageError(f"cannot read raster {path}: {e}") from None
    if srgb and encoded:
        arr = srgb_decode(arr)
    return arr[..., None] if arr.ndim == 2 else arr


def _as_pixels(raster) -> np.ndarray:
    if isinstance(raster, str | os.PathLike):
        return load_raster(raster)
    data = np.asarray(raster, dtype=np.float64)
    if data.ndim == 2:
        data = data[..., None]
    if data.ndim != 3 or data.shape[2] not in (1, 3, 4) or 0 in data.shape:
        raise ImageError(f"a raster has shape (H, W) or (H, W, 1/3/4), got {data.shape}")
    return np.ascontiguousarray(data[..., :3])


def sample(raster, window=None, border: str = "clamp", border_value=0.0) -> ImageFn:
    """The raster (array, or path of a PNG/EXR) as an image, bilinearly filtered.

    `window` (x0, y0, x1, y1) is the part of the plane it covers (default
    `default_window`); outside it `border` decides: "clamp" (edge pixels), "wrap"
    (tiled), "mirror", or "constant" (`border_value`)."""
    data = _as_pixels(raster)
    h, w, nc = data.shape
    if border not in BORDER_MODES:
        raise ImageError(f"border must be one of {sorted(BORDER_MODES)}, got {border!r}")
    x0, y0, x1, y1 = default_window(w, h) if window is None else map(float, window)
    if x1 == x0 or y1 == y0:
        raise ImageError(f"sample: empty window {window}")
    mode = BORDER_MODES[border]
    fill = np.asarray(border_value, dtype=np.float64).ravel()
    fill = np.repeat(fill, nc) if fill.size == 1 else fill
    if fill.size != nc:
        raise ImageError(f"border_value needs {nc} channels, got {border_value!r}")
    sx, sy = w / (x1 - x0), h / (y1 - y0)

    def img(x, y):
        if isinstance(x, Expr) or isinstance(y, Expr):
            raise ImageError("sample(): a raster is read by the NumPy evaluator "
                             "(render_image(..., backend='numpy')); the tape has no lookup")
        xs, ys = np.broadcast_arrays(np.asarray(x, dtype=np.float64),
                                     np.asarray(y, dtype=np.float64))
        px = np.ascontiguousarray(((xs - x0) * sx).ravel())
        py = np.ascontiguousarray(((y1 - ys) * sy).ravel())
        out = np.empty((px.size, nc))
        bilinear(data, px, py, mode, fill, out)
        chans = [out[:, c].reshape(xs.shape) for c in range(nc)]
        if xs.ndim == 0:
            chans = [float(c) for c in chans]
        return chans[0] if nc == 1 else Vec(*chans)

    return img
