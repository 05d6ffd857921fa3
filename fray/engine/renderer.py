"""`render(scene, ...)`: the driver every integrator runs under.

The image is rendered in bands of rows, so progress can be shown and an interrupted
render still has its finished bands. For each band the driver makes the camera rays
and traces their closest hits, hands both to the integrator (`integrators`) for the
radiance of each sample, averages samples into pixels and fills the first-hit AOVs.
Kernels run nogil in chunks on the accelerator's threads (`Band.each`).
"""

from __future__ import annotations

import time
from dataclasses import replace

import numba
import numpy as np

from .._version import __version__
from .adaptive import refine
from .band import Band
from .build import build
from .image import Image
from .implicit import TraceStats
from .integrators import get_integrator
from .kernels import camera_rays, first_hit_aovs, strata_rays
from .pixel_kernels import pixel_means_kernel
from .sampler import INDEPENDENT, code, used
from .texturing import textured_albedo
from .tracer import closest_hit

__all__ = ["render", "render_band", "RenderInterrupted"]


class RenderInterrupted(Exception):
    """Raised by `render` on Ctrl-C; `.image` holds the bands finished so far."""

    def __init__(self, image):
        super().__init__("render interrupted")
        self.image = image


def _check_size(width, height, spp, seed=0):
    for name, v in (("width", width), ("height", height), ("spp", spp)):
        if not isinstance(v, int | np.integer) or isinstance(v, bool) or v <= 0:
            raise ValueError(f"{name} must be a positive integer, got {v!r}")
    if not isinstance(seed, int | np.integer) or isinstance(seed, bool) or \
            not 0 <= seed < 2**64:
        raise ValueError(f"seed must be a whole number in 0..2**64-1, got {seed!r}")
    if width * height > 64_000_000:
        raise ValueError(f"image of {width}x{height} pixels is too large (max 64 Mpixels)")


def _check_aa(aa, aa_depth, spp):
    if aa is None:
        return
    if isinstance(aa, bool) or not isinstance(aa, int | float) or not aa >= 0:
        raise ValueError(f"aa must be a colour threshold >= 0, got {aa!r}")
    if not isinstance(aa_depth, int | np.integer) or isinstance(aa_depth, bool) \
            or not 1 <= aa_depth <= 4:
        raise ValueError(f"aa_depth must be an integer in 1..4, got {aa_depth!r}")
    if spp != 1:
        raise ValueError(f"adaptive anti-aliasing starts from 1 sample per pixel; got spp={spp}")


def _window(region, width, height, pad):
    """(x0, y0, x1, y1) of `region` (default: the whole image) checked against the image,
    and the window actually rendered: grown by `pad` pixels each way, within the image."""
    box = (0, 0, width, height) if region is None else tuple(region)
    if len(box) != 4 or not all(isinstance(v, int | np.integer) and not isinstance(v, bool)
                                for v in box) or not (0 <= box[0] < box[2] <= width
                                                      and 0 <= box[1] < box[3] <= height):
        raise ValueError(f"region must be (x0, y0, x1, y1) with 0 <= x0 < x1 <= {width} and "
                         f"0 <= y0 < y1 <= {height}, got {region!r}")
    x0, y0, x1, y1 = box
    return box, (max(0, x0 - pad), max(0, y0 - pad), min(width, x1 + pad),
                 min(height, y1 + pad))


def render_band(band: Band, integrator, width, height, grid=0, sampler=INDEPENDENT):
    """(radiance (n, 3), first hits) of the band's n = len(pixels) * spp samples: camera
    rays (jittered by `sampler`, a `sampler` code), their closest hits, and the
    integrator's radiance for them. With `grid` > 0 (adaptive anti-aliasing, spp =
    grid**2) the samples are stratified on that grid."""
    camera = band.scene.camera
    eye, right, up, fwd = camera.basis()
    tan_half = np.tan(np.radians(camera.fov) / 2)
    n = band.n_samples
    origins = np.broadcast_to(np.asarray(eye, dtype=np.float64), (n, 3))  # read-only view
    dirs = band.buffer("dirs", (n, 3))
    if grid:
        band.each(strata_rays, n, right, up, fwd, tan_half, width, height, band.pixels,
                  grid, band.seed, dirs)
    else:
        band.each(camera_rays, n, right, up, fwd, tan_half, width, height, band.pixels,
                  band.spp, band.seed, dirs, sampler)
    own = getattr(integrator, "with_hits", None)  # an integrator that traces them itself
    done = own(band, origins, dirs) if own is not None else None
    if done is not None:
        return done
    first = closest_hit(band.built, origins, dirs, np.inf, band.stats)
    return integrator(band, origins, dirs, first), first


def render(scene, width=640, height=480, spp=1, seed=0, threads=None, progress=None,
           bands=None, scene_path=None, integrator=None, aa=None, aa_depth=2,
           region=None, built=None, denoise=False) -> Image:
    """Render `scene`; returns an `Image` (beauty, alpha, depth/normal/albedo/object_id).

    The same scene, size, spp and seed give a bit-identical image for any thread count.
    `progress(done_rows, total_rows)` is called after each band. `integrator` names one
    of `integrators.INTEGRATORS`. `aa` (a colour threshold, e.g. 0.3) turns on adaptive
    anti-aliasing (`adaptive.refine`) up to `aa_depth` levels after a first pass of one
    sample per pixel; then `spp` must be 1, and the image gets a `samples` AOV.
    `region` (x0, y0, x1, y1) renders only that tile of the width x height image, with
    the very pixels of the whole render: random numbers are keyed by the image's pixel
    index. With `aa` the tile is rendered padded by `aa_depth` pixels and cropped, since
    refinement at level L looks L pixels away. `built` (`build(scene)`, made once)
    spares each tile of a scene the build.
    """
    _check_size(width, height, spp, seed)
    _check_aa(aa, aa_depth, spp)
    (x0, y0, x1, y1), (wx0, wy0, wx1, wy1) = _window(region, width, height,
                                                     0 if aa is None else aa_depth)
    tw, th = wx1 - wx0, wy1 - wy0  # the window rendered, its pixel i the image's below

    def image_pixels(local):
        if tw == width:  # whole rows: the same numbers without two integer divisions
            return local + wy0 * width
        return (wy0 + local // tw) * width + wx0 + local % tw
    integrator = scene.integrator if integrator is None else integrator
    shade = get_integrator(integrator)
    sampler = used(scene, integrator)
    sampler_code = code(sampler)
    start = time.perf_counter()
    if threads is not None:
        numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    built = build(scene, threads=threads) if built is None else built
    stats = TraceStats()
    beauty = np.zeros((th * tw, 3))
    alpha = np.zeros(th * tw)
    # planes no later pass reads are kept as the image stores them: the kernels round
    # each value to float32 as it is written (as the copy to float32 did, after); 33 MB
    # less to zero, fill and convert at 640x480
    depth = np.full(th * tw, np.inf, dtype=np.float32)
    normal = np.zeros((th * tw, 3), dtype=np.float32)
    albedo = np.zeros((th * tw, 3), dtype=np.float32)
    object_id = np.full(th * tw, -1.0, dtype=np.float32)
    rows_per_band = bands or max(1, min(th, 65536 // max(1, tw * spp) + 1))
    done_rows = 0
    counts = None
    interrupted = False
    buffers = {}  # reused by every band (`Band.buffer`)
    try:
        for r0 in range(0, th, rows_per_band):
            r1 = min(th, r0 + rows_per_band)
            local = np.arange(r0 * tw, r1 * tw, dtype=np.int64)
            band = Band(built, scene, image_pixels(local), spp, seed, stats, buffers=buffers)
            rad, first = render_band(band, shade, width, height, sampler=sampler_code)
            band.each(pixel_means_kernel, len(local), rad, spp, r0 * tw, beauty)
            band.each(first_hit_aovs, len(local), local, spp, first.obj, first.t,
                      first.normal, built.materials, alpha, depth, normal, albedo, object_id)
            textured_albedo(built, first, local, spp, albedo)
            planes = {"albedo": albedo, "normal": normal}
            for name, per_sample in band.aovs.items():  # the integrator's own AOVs
                means = band.buffer("aov means", (len(local), 3))  # float64, as beauty's
                band.each(pixel_means_kernel, len(local), per_sample, spp, 0, means)
                planes[name][r0 * tw:r1 * tw] = means
            done_rows = r1
            if progress is not None:
                progress(done_rows, th)
        if aa is not None:  # refine sees the window as its image, the kernels the image
            counts = refine(built, scene, shade, lambda b, f, g: render_band(
                                replace(b, pixels=image_pixels(b.pixels)), f, width, height, g),
                            tw, th, seed, stats, float(aa), aa_depth, beauty, alpha)
    except KeyboardInterrupt:
        interrupted = True
    elapsed = time.perf_counter() - start
    meta = {
        "renderer": f"fray {__version__}", "integrator": integrator,
        "max_depth": scene.max_depth, "spp": spp, "seed": seed, "sampler": sampler,
        "render_time": round(elapsed, 4), "scene": scene_path or "",
        "rows_done": done_rows, "step_limit_rays": stats.step_limit,
        "nan_rays": stats.nan_rays,
        "texture_nan_hits": getattr(built.texturing, "nan_hits", 0),
    }
    if region is not None:
        meta["region"] = [int(v) for v in (x0, y0, x1, y1)]

    def tile(a):  # the asked-for tile of a window-sized plane
        return a.reshape(th, tw, *a.shape[1:])[y0 - wy0:y1 - wy0, x0 - wx0:x1 - wx0]

    def crop(a):  # a float32 plane of the whole image is stored as it is
        return np.ascontiguousarray(tile(a), dtype=np.float32)

    aovs = {}
    if aa is not None:
        meta.update(aa=float(aa), aa_depth=aa_depth, samples=int(tile(counts).sum())
                    if counts is not None else done_rows * tw)
        if counts is not None:
            aovs["samples"] = crop(counts)
    img = Image(crop(beauty), crop(alpha),
                {"depth": crop(depth), "normal": crop(normal), "albedo": crop(albedo),
                 "object_id": crop(object_id), **aovs},
                meta)
    img.stats = stats
    if interrupted:
        raise RenderInterrupted(img)
    if denoise:
        from .denoise import denoise_image

        img = denoise_image(img)
    return img
