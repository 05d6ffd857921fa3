"""The path integrator: unidirectional path tracing with next-event estimation and BSDF
sampling combined by the power heuristic, as pbrt-v4's PathIntegrator.

At each bounce, rays that end on a light add its radiance, weighted against next-event
estimation (unweighted after a delta lobe or from the camera): area lights, emissive
meshes, exact shapes and implicit surfaces (lights of `built.emitters`) and, for rays
that leave the scene, the environment map. Emission of planes and the plain sky are
added unweighted: next-event estimation does not sample them.
A path that ends on an area light before any non-delta vertex records that light's AOVs
(`path_kernels.light_aov`). Then each surface hit records the AOVs of its path's first
non-delta vertex, samples one light of `light_table`, chosen by power, with a shadow ray
(opaque occlusion: glass blocks it, caustics come from BSDF sampling) and continues by
sampling its BSDF (`bsdf_kernels`), with Russian roulette from bounce ROULETTE_DEPTH.

max_depth has pbrt's meaning: the number of scattering events a path may have. 0 shows
only what the camera sees emit, 1 adds direct lighting; Mitsuba 3's max_depth is pbrt's
+ 1. The scene's `max_depth` sets it. Ambient light is a Whitted device and is ignored.

The wavefront is one ray per sample, so every kernel runs chunked on the accelerator's
threads and the image is bit-identical for any thread count.
"""

from __future__ import annotations

import numpy as np

from ..envmap import NO_ENV, background
from ..layout import (
    LIGHT_AREA,
    LIGHT_DIRECTIONAL,
    LIGHT_ENV,
    LIGHT_KIND,
    LIGHT_MESH,
    LIGHT_PROXY,
    LIGHT_RADIUS,
    LIGHT_RECT,
    LIGHT_RGB,
    LIGHT_SHAPE_SPHERE,
    LIGHT_SOLID_ANGLE,
    LIGHT_SPOT,
    TRI_WIDTH,
)
from ..sampler import code
from ..texturing import hit_materials
from ..tracer import closest_hit
from . import fused
from .path_kernels import (
    add_direct,
    add_emission,
    add_environment,
    compact,
    direct_light,
    hit_lights,
    record_aovs,
    record_light_aovs,
    scatter,
)

__all__ = ["radiance", "radiance_and_hits", "light_table", "light_power", "ROULETTE_DEPTH"]

ROULETTE_DEPTH = 3  # bounces 0, 1, 2 (0: the camera ray's hit) are never rouletted


def light_table(built):
    """The lights next-event estimation picks from: the scene's lights, then the emitters
    (emissive meshes, the environment map) only this integrator samples."""
    if built.emitters is None or not len(built.emitters):
        return built.lights
    return np.ascontiguousarray(np.concatenate([built.lights, built.emitters]))


def light_power(built, lights=None):
    """Emitted power of each light of `light_table` (mean over rgb), by which next-event
    estimation picks: 4 pi I for point and sphere lights, 2 pi I for a two-sided rect
    light, 2 pi L A for a (two-sided) emissive mesh of radiance L and area A, 4 pi^2 r^2 L
    for an emissive exact sphere (a sphere light's 4 pi I at I = pi r^2 L), L times pi A
    for a proxy light of a closed emitter (one face of area A shows: 2 pi A if open,
    a disc's or an open cone's; A is the proxy's, ~ the surface's), I times its
    profile's solid angle for a spot (2 pi I (1 - (cos radius + cos falloff) / 2) at
    tightness 0, pbrt-v4's SpotLight::Phi), and for a directional light E, for the
    environment map pi L (both over the area of the scene's bounding disc, as pbrt-v4's
    power light sampler; for the map also 4 pi steradians)."""
    lights = light_table(built) if lights is None else lights
    rgb = lights[:, LIGHT_RGB:LIGHT_RGB + 3].mean(axis=1)
    kind = lights[:, LIGHT_KIND]
    disc = np.pi * (built.scale / 2) ** 2
    factor = np.where(kind == LIGHT_RECT, 2 * np.pi, 4 * np.pi)
    factor = np.where(kind == LIGHT_DIRECTIONAL, disc, factor)
    factor = np.where(kind == LIGHT_MESH, 2 * np.pi * lights[:, LIGHT_AREA], factor)
    factor = np.where(kind == LIGHT_ENV, 4 * np.pi * disc, factor)
    factor = np.where((kind == LIGHT_SPOT) | (kind == LIGHT_PROXY), lights[:, LIGHT_SOLID_ANGLE],
                      factor)
    factor = np.where(kind == LIGHT_SHAPE_SPHERE, 4 * np.pi**2 * lights[:, LIGHT_RADIUS]**2,
                      factor)
    return rgb * factor


def _light_choice(built, lights):
    """(cdf, probability) of picking each light; None where no light emits."""
    power = light_power(built, lights)
    total = power.sum()
    if not total > 0:
        return None
    pick = power / total
    return np.cumsum(pick), pick


def _visible(built, origins, dirs, tmax, stats, target=None):
    """True where shadow ray i (tmax > 0) reaches tmax unblocked by any object, or, where
    target[i] >= 0 (a proxy light's), where its closest hit is object target[i]."""
    out = np.zeros(len(tmax), dtype=bool)
    if target is not None and (target >= 0).any():
        aim = np.flatnonzero((target >= 0) & (tmax > 0))
        if len(aim):
            out[aim] = closest_hit(built, origins[aim], dirs[aim], tmax[aim], stats).obj \
                == target[aim]
        tmax = np.where(target >= 0, 0.0, tmax)
    todo = np.flatnonzero(tmax > 0)
    if len(todo) == 0:
        return out
    if not built.implicits:  # any-hit queries: exact shapes first, then Embree
        if built.quadrics is not None:
            todo = todo[~built.quadrics.occluded(origins, dirs, tmax, rows=todo)]
        if len(todo):
            out[todo] = ~built.accelerator.occluded(origins, dirs, tmax, rows=todo)
        return out
    h = closest_hit(built, origins[todo], dirs[todo], tmax[todo], stats)
    out[todo] = h.obj < 0
    return out


def _emitter_tables(built, n_lights):
    """(emitter_of as rows of the light table, triangles, env tables, env light row)."""
    n_obj = len(built.materials)
    if built.emitter_of is None:
        return np.full(max(n_obj, 1), -1, np.int64), np.zeros((0, TRI_WIDTH)), NO_ENV, -1
    of = np.where(built.emitter_of >= 0, built.emitter_of + len(built.lights), -1)
    env = built.environment
    return (np.append(of, -1).astype(np.int64), built.emitter_tris,
            NO_ENV if env is None else env, n_lights - 1 if env is not None else -1)


class _Shared:
    """What both routes read of a band's scene: materials, the light table and its
    power cdf, the emitter tables, the background, the sampler, and the AOV arrays
    (in band.aovs)."""

    def __init__(self, band, n):
        built, scene = band.built, band.scene
        self.sampler = code(scene.sampler)  # the driver jittered the camera rays with it too
        self.materials, self.lights = built.materials, light_table(built)
        # hit_lights tests these; emitters are traced
        self.area_lights = self.lights[:len(built.lights)]
        self.emitter_of, self.tris, self.env, self.env_light = _emitter_tables(
            built, len(self.lights))
        self.sky, self.sky_args = background(built, scene)
        self.horizon = self.zenith = np.zeros(3)
        if self.env_light < 0:
            self.horizon, self.zenith = self.sky_args
        choice = _light_choice(built, self.lights)
        self.nee = choice is not None
        self.cdf, self.pick = choice if choice is not None else (
            np.ones(1), np.zeros(max(1, len(self.lights))))
        self.roulette_depth = ROULETTE_DEPTH
        self.albedo, self.normal = band.buffer("albedo", (n, 3)), band.buffer("normal", (n, 3))
        self.albedo.fill(0.0)  # zero where a path has no non-delta vertex
        self.normal.fill(0.0)
        band.aovs.update(albedo=self.albedo, normal=self.normal)


def radiance(band, origins, dirs, first):
    """Radiance (n, 3) of the band's n camera rays, whose closest hits are `first`; the
    albedo and normal of each path's first non-delta vertex go to band.aovs. Scenes the
    numba BVH traces alone take the fused route (`fused`), the others the wavefront."""
    shared = _Shared(band, len(dirs))
    if fused.eligible(band.built):
        return fused.radiance(band, origins, dirs, first, shared)[0]
    return _wavefront(band, origins, dirs, first, shared)


def radiance_and_hits(band, origins, dirs):
    """(radiance, closest hits) of the camera rays where the fused route traces them
    itself, None where the driver must (`renderer.render_band` asks this first)."""
    if not fused.eligible(band.built):
        return None
    return fused.radiance(band, origins, dirs, None, _Shared(band, len(dirs)))


radiance.with_hits = radiance_and_hits


def _wavefront(band, origins, dirs, first, shared):
    """`radiance` one bounce at a time: each kernel over all live paths, then the next."""
    built, scene = band.built, band.scene
    pixels, spp, seed, stats = band.pixels, band.spp, band.seed, band.stats
    sampler = shared.sampler
    n = len(dirs)
    origins = np.ascontiguousarray(origins)  # one array type for every bounce: one compile
    rad = np.zeros((n, 3))
    beta = np.ones((n, 3))
    eta = np.ones(n)
    sample_id = np.arange(n)
    prev_pdf = np.zeros(n)
    prev_delta = np.ones(n, dtype=bool)  # the camera: emission seen from it is unweighted
    materials, lights, area_lights = shared.materials, shared.lights, shared.area_lights
    emitter_of, tris, env, env_light = shared.emitter_of, shared.tris, shared.env, \
        shared.env_light
    sky, sky_args = shared.sky, shared.sky_args
    cdf, pick = shared.cdf, shared.pick
    found = np.zeros(n, dtype=bool)
    albedo, normal = shared.albedo, shared.normal
    h = first
    for depth in range(scene.max_depth + 1):
        k = len(dirs)
        if k == 0:
            break
        if depth > 0:
            h = closest_hit(built, origins, dirs, np.inf, stats)
        light, light_t = np.empty(k, dtype=np.int64), np.empty(k)
        band.each(hit_lights, k, origins, dirs, h.t, area_lights, light, light_t)
        band.each(add_emission, k, rad, sample_id, beta, origins, dirs, h.obj, h.t,
                  h.geo_normal, light, light_t, lights, tris, pick, emitter_of, materials,
                  prev_pdf, prev_delta)
        if len(area_lights):
            band.each(record_light_aovs, k, light, light_t, origins, dirs, lights, beta,
                      sample_id, found, albedo, normal)
        ends = h.obj.copy()
        ends[light >= 0] = 0  # a light hit is not a miss
        if env_light >= 0:
            band.each(add_environment, k, rad, sample_id, beta, dirs, ends, env, env_light,
                      pick, prev_pdf, prev_delta)
        else:
            band.each(sky, k, rad, sample_id, beta, dirs, ends, *sky_args)
        idx = np.flatnonzero((h.obj >= 0) & (light < 0))
        m = len(idx)
        if m == 0:
            break
        table, row, shading = hit_materials(built, h, idx)  # per-hit where textured
        band.each(record_aovs, m, idx, row, shading, dirs, table, beta, sample_id, found,
                  albedo, normal)
        if depth == scene.max_depth:
            break
        if shared.nee:
            so, sd, st, srgb = np.empty((m, 3)), np.empty((m, 3)), np.empty(m), np.empty((m, 3))
            target = np.empty(m, dtype=np.int64)
            band.each(direct_light, m, idx, row, h.position, shading, h.geo_normal, dirs,
                      h.offset, table, lights, tris, env, cdf, pick, sample_id, pixels,
                      spp, seed, sampler, depth, beta, so, sd, st, srgb, target)
            vis = _visible(built, so, sd, st, stats, target)
            band.each(add_direct, m, rad, sample_id, idx, srgb, vis)
        no, nd, nb = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
        ne, npdf = np.empty(m), np.empty(m)
        ndelta, alive = np.empty(m, dtype=bool), np.empty(m, dtype=bool)
        band.each(scatter, m, idx, row, h.position, shading, h.geo_normal, dirs, h.offset,
                  table, beta, eta, sample_id, pixels, spp, seed, sampler, depth, ROULETTE_DEPTH,
                  no, nd, nb, ne, npdf, ndelta, alive)
        live_id = np.empty(m, dtype=np.int64)
        k = compact(alive, idx, sample_id, live_id, no, nd, nb, ne, npdf, ndelta)
        origins, dirs, beta, eta = no[:k], nd[:k], nb[:k], ne[:k]
        prev_pdf, prev_delta, sample_id = npdf[:k], ndelta[:k], live_id[:k]
    return rad
