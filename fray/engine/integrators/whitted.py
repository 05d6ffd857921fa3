"""The Whitted integrator: direct light from every light sample (Lambert + Blinn-Phong,
shadow rays filtered by transparent occluders), ambient and emission, and mirror and
Fresnel-refracted rays followed up to the scene's max_depth; the rays that would go on
past it take the environment's colour.

Python only orchestrates: light samples, shadow rays and scattered rays are each one
batched call into Embree or a nogil numba kernel (`whitted_kernels`), shared out in
chunks over the accelerator's threads, and the kernels read the batch's ray arrays in
place through index arrays (no per-hit copies).
"""

from __future__ import annotations

import numpy as np

from ..envmap import background
from ..layout import LIGHT_SAMPLES, MAT_REFLECTION, MAT_TRANSMISSION
from ..texturing import hit_materials
from ..tracer import clear_lifts, closest_hit, shadow_transmittance
from .whitted_kernels import add_hit_radiance, light_samples, scatter

__all__ = ["radiance", "MIN_WEIGHT"]

MIN_WEIGHT = 1e-3  # a scattered ray carrying less than this (every channel) is dropped


def _max3(w):
    """w.max(axis=1) of an (n, 3) array, NaN included, in two elementwise passes: 8x
    faster than the reduction over rows of three (measured, 100k rows)."""
    return np.maximum(np.maximum(w[:, 0], w[:, 1]), w[:, 2])


def _can_scatter(materials):
    """Whether any row of the material table reflects or refracts: where none does,
    `scatter` weighs each ray by 0 * (something), never above MIN_WEIGHT."""
    return bool(np.any(materials[:, MAT_REFLECTION] != 0)
                or np.any(materials[:, MAT_TRANSMISSION] > 0))


def radiance(band, origins, dirs, first):
    """Radiance (n, 3) of the band's n camera rays, whose closest hits are `first`.

    Sums are chunked on the first bounce only, which has one ray per sample; later
    bounces (a reflected and a refracted ray may share a sample) sum in one call, in
    ray order.
    """
    built, scene = band.built, band.scene
    pixels, spp, seed, stats = band.pixels, band.spp, band.seed, band.stats
    n = len(dirs)
    rad = np.zeros((n, 3))
    # w * x == x: the first bounce's weight; an array of the later bounces' type (a
    # broadcast view was a second compile of each kernel taking it, ~3 s each)
    weight = np.ones((n, 3))
    sample_id = np.arange(n)
    ambient = np.asarray(scene.ambient, dtype=np.float64)
    sky, sky_args = background(built, scene)  # the sky's colours or an environment map
    lights = built.lights
    total = int(lights[:, LIGHT_SAMPLES].sum()) if len(lights) else 0
    no_light = np.zeros((0, 3))
    h = first
    for depth in range(scene.max_depth + 1):
        if len(origins) == 0:
            break
        if depth > 0:
            h = closest_hit(built, origins, dirs, np.inf, stats)
        if total:
            h = clear_lifts(built, h, stats)
        sums = band.each if depth == 0 else band.in_order
        sums(sky, len(origins), rad, sample_id, weight, dirs, h.obj, *sky_args)
        idx = np.flatnonzero(h.obj >= 0)
        m = len(idx)
        if m == 0:
            break
        materials, mrow, normal = hit_materials(built, h, idx)  # per-hit where textured
        srgb = vis = no_light
        if total:
            so = np.empty((m * total, 3))
            sd = np.empty((m * total, 3))
            st = np.empty(m * total)
            srgb = np.empty((m * total, 3))
            band.each(light_samples, m, idx, mrow, h.position, h.lift, normal,
                      h.geo_normal, dirs, materials, h.offset, sample_id, pixels, spp, lights,
                      total, seed, depth, so, sd, st, srgb)
            vis = shadow_transmittance(built, so, sd, st, stats)
        sums(add_hit_radiance, m, rad, sample_id, weight, idx, mrow, materials, ambient,
             srgb, vis, total)
        if not _can_scatter(materials):
            break  # `scatter` would give every ray a weight of 0 (or NaN): all dropped
        ro, rd, rw = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
        to, td, tw = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
        band.each(scatter, m, idx, mrow, h.position, normal, h.geo_normal, dirs, materials,
                  weight, h.offset, ro, rd, rw, to, td, tw)
        keep_r = _max3(rw) > MIN_WEIGHT
        keep_t = _max3(tw) > MIN_WEIGHT
        sid = sample_id[idx]
        origins = np.concatenate([ro[keep_r], to[keep_t]])
        dirs = np.concatenate([rd[keep_r], td[keep_t]])
        weight = np.concatenate([rw[keep_r], tw[keep_t]])
        sample_id = np.concatenate([sid[keep_r], sid[keep_t]])
        if depth == scene.max_depth:
            # out of bounces: the rays a mirror or glass would follow see the environment
            # (what an open path would most likely reach), not black
            band.in_order(sky, len(origins), rad, sample_id, weight, dirs,
                          np.full(len(origins), -1, dtype=h.obj.dtype), *sky_args)
            break
    return rad
