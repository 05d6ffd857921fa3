"""`render(scene, ...)`: the Whitted integrator, driven pass by pass over batches of rays.

Python only orchestrates: camera rays, closest hits, light samples, shadow rays
and scattered rays are each one batched call into Embree or a nogil numba kernel,
shared out in chunks over the accelerator's threads.
The image is rendered in bands of rows so progress can be shown and an
interrupted render still has its finished bands.
"""

from __future__ import annotations

import time

import numba
import numpy as np

from .._version import __version__
from .build import build
from .image import Image
from .implicit import TraceStats
from .layout import LIGHT_SAMPLES
from .shading_kernels import (
    add_hit_radiance,
    add_sky,
    camera_rays,
    first_hit_aovs,
    light_samples,
    scatter,
)
from .tracer import closest_hit, shadow_transmittance

__all__ = ["render", "RenderInterrupted"]

MIN_WEIGHT = 1e-3


class RenderInterrupted(Exception):
    """Raised by `render` on Ctrl-C; `.image` holds the bands finished so far."""

    def __init__(self, image):
        super().__init__("render interrupted")
        self.image = image


def _check_size(width, height, spp):
    for name, v in (("width", width), ("height", height), ("spp", spp)):
        if not isinstance(v, int | np.integer) or isinstance(v, bool) or v <= 0:
            raise ValueError(f"{name} must be a positive integer, got {v!r}")
    if width * height > 64_000_000:
        raise ValueError(f"image of {width}x{height} pixels is too large (max 64 Mpixels)")


def _chunked(acc, kernel, n, *args):
    """kernel(a, b, *args) over chunks of range(n) on the accelerator's threads: for the
    kernels that write each item's own outputs."""
    acc.map(lambda a, b: kernel(a, b, *args), n, 1)


def _in_order(acc, kernel, n, *args):
    """kernel(0, n, *args) in one call: for sums where items may share a target."""
    kernel(0, n, *args)


def _shade_band(built, scene, pixels, width, height, spp, seed, stats):
    """Radiance of each sample of `pixels` (n*spp, 3) and the first-hit AOVs.

    The kernels read the batch's ray arrays in place through index arrays (no per-hit
    copies) and run in chunks on the accelerator's threads. Sums are chunked on the
    first bounce only, which has one ray per sample; later bounces (a reflected and a
    refracted ray may share a sample) sum in one call, in ray order.
    """
    acc = built.accelerator
    eye, right, up, fwd = scene.camera.basis()
    tan_half = np.tan(np.radians(scene.camera.fov) / 2)
    n = len(pixels) * spp
    origins = np.broadcast_to(np.asarray(eye, dtype=np.float64), (n, 3))  # read-only view
    dirs = np.empty((n, 3))
    _chunked(acc, camera_rays, n, right, up, fwd, tan_half, width, height, pixels, spp, seed,
             dirs)
    radiance = np.zeros((n, 3))
    weight = np.broadcast_to(np.ones(3), (n, 3))  # w * x == x: the first bounce's weight
    sample_id = np.arange(n)
    ambient = np.asarray(scene.ambient, dtype=np.float64)
    horizon = np.asarray(scene.background.horizon, dtype=np.float64)
    zenith = np.asarray(scene.background.zenith, dtype=np.float64)
    materials = built.materials
    lights = built.lights
    total = int(lights[:, LIGHT_SAMPLES].sum()) if len(lights) else 0
    no_light = np.zeros((0, 3))
    first = None
    for depth in range(scene.max_depth + 1):
        if len(origins) == 0:
            break
        h = closest_hit(built, origins, dirs, np.inf, stats)
        if depth == 0:
            first = h
        sums = _chunked if depth == 0 else _in_order
        sums(acc, add_sky, len(origins), radiance, sample_id, weight, dirs, h.obj, horizon,
             zenith)
        idx = np.flatnonzero(h.obj >= 0)
        m = len(idx)
        if m == 0:
            break
        srgb = vis = no_light
        if total:
            so = np.empty((m * total, 3))
            sd = np.empty((m * total, 3))
            st = np.empty(m * total)
            srgb = np.empty((m * total, 3))
            _chunked(acc, light_samples, m, idx, h.obj, h.position, h.normal, dirs, materials,
                     h.offset, sample_id, pixels, spp, lights, total, seed, depth, so, sd,
                     st, srgb)
            vis = shadow_transmittance(built, so, sd, st, stats)
        sums(acc, add_hit_radiance, m, radiance, sample_id, weight, idx, h.obj, materials,
             ambient, srgb, vis, total)
        if depth == scene.max_depth:
            break
        ro, rd, rw = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
        to, td, tw = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
        _chunked(acc, scatter, m, idx, h.obj, h.position, h.normal, h.geo_normal, dirs,
                 materials, weight, h.offset, ro, rd, rw, to, td, tw)
        keep_r = rw.max(axis=1) > MIN_WEIGHT
        keep_t = tw.max(axis=1) > MIN_WEIGHT
        sid = sample_id[idx]
        origins = np.concatenate([ro[keep_r], to[keep_t]])
        dirs = np.concatenate([rd[keep_r], td[keep_t]])
        weight = np.concatenate([rw[keep_r], tw[keep_t]])
        sample_id = np.concatenate([sid[keep_r], sid[keep_t]])
    return radiance, first


def render(scene, width=640, height=480, spp=1, seed=0, threads=None, progress=None,
           bands=None, scene_path=None) -> Image:
    """Render `scene`; returns an `Image` (beauty, alpha, depth/normal/albedo/object_id).

    The same scene, size, spp and seed give a bit-identical image for any thread count.
    `progress(done_rows, total_rows)` is called after each band.
    """
    _check_size(width, height, spp)
    start = time.perf_counter()
    if threads is not None:
        numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    built = build(scene, threads=threads)
    stats = TraceStats()
    beauty = np.zeros((height * width, 3))
    alpha = np.zeros(height * width)
    depth = np.full(height * width, np.inf)
    normal = np.zeros((height * width, 3))
    albedo = np.zeros((height * width, 3))
    object_id = np.full(height * width, -1.0)
    rows_per_band = bands or max(1, min(height, 65536 // max(1, width * spp) + 1))
    done_rows = 0
    interrupted = False
    try:
        for y0 in range(0, height, rows_per_band):
            y1 = min(height, y0 + rows_per_band)
            pixels = np.arange(y0 * width, y1 * width, dtype=np.int64)
            rad, first = _shade_band(built, scene, pixels, width, height, spp, seed, stats)
            beauty[pixels] = rad if spp == 1 else rad.reshape(-1, spp, 3).mean(axis=1)
            _chunked(built.accelerator, first_hit_aovs, len(pixels), pixels, spp, first.obj,
                     first.t, first.normal, built.materials, alpha, depth, normal, albedo,
                     object_id)
            done_rows = y1
            if progress is not None:
                progress(done_rows, height)
    except KeyboardInterrupt:
        interrupted = True
    elapsed = time.perf_counter() - start
    meta = {
        "renderer": f"fray {__version__}", "spp": spp, "seed": seed,
        "render_time": round(elapsed, 4), "scene": scene_path or "",
        "rows_done": done_rows, "step_limit_rays": stats.step_limit,
        "nan_rays": stats.nan_rays,
    }
    img = Image(beauty.reshape(height, width, 3).astype(np.float32),
                alpha.reshape(height, width).astype(np.float32),
                {"depth": depth.reshape(height, width).astype(np.float32),
                 "normal": normal.reshape(height, width, 3).astype(np.float32),
                 "albedo": albedo.reshape(height, width, 3).astype(np.float32),
                 "object_id": object_id.reshape(height, width).astype(np.float32)},
                meta)
    img.stats = stats
    if interrupted:
        raise RenderInterrupted(img)
    return img
