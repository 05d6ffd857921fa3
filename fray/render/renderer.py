"""`render(scene, ...)`: the Whitted integrator, driven pass by pass over batches of rays.

Python only orchestrates: camera rays, closest hits, light samples, shadow rays
and scattered rays are each one batched call into Embree or a numba kernel.
The image is rendered in bands of rows so progress can be shown and an
interrupted render still has its finished bands.
"""

from __future__ import annotations

import time

import numba
import numpy as np

from .. import __version__
from .build import build
from .image import Image
from .implicit import TraceStats
from .shading_kernels import camera_rays, light_samples, scatter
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


def _sky(bg, dirs):
    t = np.clip(dirs[:, 1], 0.0, 1.0)[:, None]
    return (1 - t) * np.asarray(bg.horizon) + t * np.asarray(bg.zenith)


def _shade_band(built, scene, pixels, width, height, spp, seed, stats):
    """Radiance of each sample of `pixels` (n*spp, 3) and the first-hit AOVs."""
    eye, right, up, fwd = scene.camera.basis()
    tan_half = np.tan(np.radians(scene.camera.fov) / 2)
    n = len(pixels) * spp
    origins = np.empty((n, 3))
    dirs = np.empty((n, 3))
    camera_rays(eye, right, up, fwd, tan_half, width, height, pixels, spp, seed, origins, dirs)
    radiance = np.zeros((n, 3))
    weight = np.ones((n, 3))
    sample_id = np.arange(n)
    ambient = np.asarray(scene.ambient)
    lights = built.lights
    total = int(lights[:, 15].sum()) if len(lights) else 0
    first = None
    for depth in range(scene.max_depth + 1):
        if len(origins) == 0:
            break
        h = closest_hit(built, origins, dirs, np.inf, stats)
        if depth == 0:
            first = h
        miss = ~h.hit
        np.add.at(radiance, sample_id[miss], weight[miss] * _sky(scene.background, dirs[miss]))
        idx = np.nonzero(h.hit)[0]
        if len(idx) == 0:
            break
        mat = built.materials[h.obj[idx]]
        pos = h.position[idx]
        nrm = h.normal[idx]
        view = dirs[idx]
        w = weight[idx]
        sid = sample_id[idx]
        off = h.offset[idx]
        color = mat[:, 11:14] + ambient * mat[:, 0:3] * mat[:, 3:4] * mat[:, 10:11]
        if total:
            m = len(idx)
            so = np.empty((m * total, 3))
            sd = np.empty((m * total, 3))
            st = np.empty(m * total)
            srgb = np.empty((m * total, 3))
            light_samples(pos, nrm, view, mat, off, lights, total, seed, sid // spp, sid % spp,
                          depth, so, sd, st, srgb)
            st[~np.any(srgb > 0, axis=1)] = 0.0
            vis = shadow_transmittance(built, so, sd, st, stats)
            color = color + (srgb * vis).reshape(m, total, 3).sum(axis=1)
        np.add.at(radiance, sid, w * color)
        if depth == scene.max_depth:
            break
        m = len(idx)
        ro, rd, rw = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
        to, td, tw = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
        scatter(pos, nrm, h.geo_normal[idx], view, mat, w, off, ro, rd, rw, to, td, tw)
        keep_r = rw.max(axis=1) > MIN_WEIGHT
        keep_t = tw.max(axis=1) > MIN_WEIGHT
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
            beauty[pixels] = rad.reshape(-1, spp, 3).mean(axis=1)
            alpha[pixels] = first.hit.reshape(-1, spp).mean(axis=1)
            s0 = np.arange(len(pixels)) * spp  # AOVs from each pixel's first sample
            hit0 = first.obj[s0] >= 0
            px = pixels[hit0]
            depth[px] = first.t[s0][hit0]
            nv = first.normal[s0][hit0]
            object_id[px] = first.obj[s0][hit0]
            albedo[px] = built.materials[first.obj[s0][hit0]][:, 0:3]
            normal[px] = nv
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
