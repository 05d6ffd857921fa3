"""numba kernels of the path integrator: light hits, emission, next-event
estimation and BSDF-sampled continuation with Russian roulette.

Lights are sampled, and a BSDF ray's light found and weighed, by
`light_sampling_kernels`.

Every kernel is nogil over items a..b, writes only its items' own outputs (each path
has one ray: nothing is shared), and draws random numbers from the render's sampler
(`sampler.draw`, `draw2`: the scene's, Sobol by default) keyed by the image pixel, sample
and a per-bounce dimension from `layout` (DIM_PATH_*, 2D decisions on the sampler's pairs).
"""

import numba
import numpy as np

from ..envmap_kernels import env_pdf, env_radiance
from ..layout import (
    DIM_PATH_DIRECTION,
    DIM_PATH_LIGHT,
    DIM_PATH_LIGHT_POINT,
    DIM_PATH_LOBE,
    DIM_PATH_ROULETTE,
    DIM_STRIDE,
    LIGHT_KIND,
    LIGHT_MESH,
    LIGHT_OBJECT,
    LIGHT_PROXY,
    LIGHT_SHAPE_SPHERE,
    MAT_COLOR,
    MAT_EMISSION,
)
from ..sampler import draw, draw2
from ..vecmath import add, dot, face_forward, load3, neg, scale, store3
from .bsdf_kernels import evaluate, nondelta, sample
from .light_sampling_kernels import (
    _emitter_pdf,
    _intersect_light,
    _light_normal,
    _light_pdf,
    _pick_light,
    _radiance,
    _sample_light,
)

__all__ = ["hit_lights", "add_emission", "add_environment", "direct_light", "add_direct",
           "scatter", "compact", "record_aovs", "record_light_aovs", "power_heuristic",
           "ROULETTE_CAP", "SHADOW_EPSILON", "nearest_light", "emission", "environment",
           "direct", "scatter_one", "first_aov", "light_aov"]

ROULETTE_CAP = 0.95  # a path survives Russian roulette with at most this probability
# A shadow ray to a point on an emissive mesh stops this fraction of its length short, so
# that the mesh itself (in the accelerator, float32) does not occlude it (pbrt's value)
SHADOW_EPSILON = 1e-4
# The per-path kernels below run without numba's reference counting: they allocate
# nothing, and with it each path paid atomic increfs/decrefs of the shared tables at
# inlined calls (numba's pruning gives up on branchy code), which also made two threads
# contend for those counts' cache lines.
_KERNEL = dict(cache=True, nogil=True, _nrt=False)
# The two big per-ray steps (`direct`, `scatter_one`) are inlined into their callers:
# the fused route's kernel spends ~6 % less CPU per sample than calling one shared
# compiled copy (the call passes ~20 exploded arrays and hides the caller's constants),
# the wavefront ~5 % less; the price is ~13 s more CPU to compile the kernels cold.
_STEP = dict(cache=True, _nrt=False, inline="always")


@numba.njit(cache=True, inline="always")
def power_heuristic(fa, ga):
    """Veach's power heuristic (beta 2) weight of the strategy with density fa."""
    f2 = fa * fa
    g2 = ga * ga
    if f2 + g2 <= 0.0:
        return 0.0
    return f2 / (f2 + g2)


@numba.njit(cache=True, inline="always")
def nearest_light(lights, o, d, t_hit):
    """(index, distance) of the nearest area light on ray o + t d nearer than its closest
    hit t_hit; (-1, inf) for none."""
    best = t_hit
    k = -1
    for li in range(lights.shape[0]):
        t = _intersect_light(lights, li, o, d)
        if t < best:
            best = t
            k = li
    return k, (best if k >= 0 else np.inf)


@numba.njit(cache=True, inline="always")
def emission(li, light_t, m, t_hit, o, d, ng, lights, tris, pick, emitter_of, materials,
             prev_pdf, prev_delta):
    """(radiance, weight, any) emitted towards a ray o + t d that ends on area light li
    (>= 0, at light_t) or else on object m (>= 0, at t_hit, geometric normal ng: its
    MAT_EMISSION): weighted by the power heuristic against next-event estimation unless
    the previous vertex was a delta lobe or the camera (prev_delta), or the surface is
    not a light next-event estimation samples (emitter_of[m] < 0: emissive planes). any
    is False where it ends on neither."""
    if li >= 0:
        w = 1.0
        if not prev_delta:
            w = power_heuristic(prev_pdf, pick[li] * _light_pdf(lights, li, o, d, light_t))
        return _radiance(lights, li), w, True
    if m >= 0:
        w = 1.0
        le = emitter_of[m]
        if le >= 0 and not prev_delta:
            w = power_heuristic(prev_pdf,
                                pick[le] * _emitter_pdf(lights, le, tris, o, d, t_hit, ng))
        return load3(materials, m, MAT_EMISSION), w, True
    return (0.0, 0.0, 0.0), 0.0, False


@numba.njit(cache=True, inline="always")
def environment(env, env_light, pick, d, prev_pdf, prev_delta):
    """(map radiance, weight) seen along d by a ray that leaves the scene, weighted by the
    power heuristic against next-event estimation of the map (light env_light) unless the
    previous vertex was a delta lobe or the camera."""
    le = env_radiance(env, d)
    w = 1.0
    if not prev_delta:
        w = power_heuristic(prev_pdf, pick[env_light] * env_pdf(env, d))
    return le, w


@numba.njit(**_KERNEL)
def hit_lights(a, b, origins, dirs, t_hit, lights, light, light_t):
    """For rays a..b: the nearest area light nearer than the ray's closest hit (light[i],
    -1 for none) and its distance (`nearest_light`)."""
    for i in range(a, b):
        light[i], light_t[i] = nearest_light(lights, load3(origins, i, 0), load3(dirs, i, 0),
                                             t_hit[i])


@numba.njit(**_KERNEL)
def add_emission(a, b, radiance, sample_id, beta, origins, dirs, obj, t_hit, geo_normal,
                 light, light_t, lights, tris, pick, emitter_of, materials, prev_pdf,
                 prev_delta):
    """radiance[sample_id] += beta * emitted radiance (`emission`) where rays a..b end on an
    area light or a surface."""
    for i in range(a, b):
        le, w, emits = emission(light[i], light_t[i], obj[i], t_hit[i], load3(origins, i, 0),
                                load3(dirs, i, 0), load3(geo_normal, i, 0), lights, tris,
                                pick, emitter_of, materials, prev_pdf[i], prev_delta[i])
        if emits:
            s = sample_id[i]
            for c in range(3):
                radiance[s, c] += beta[i, c] * le[c] * w


@numba.njit(**_KERNEL)
def add_environment(a, b, radiance, sample_id, beta, dirs, ends, env, env_light, pick,
                    prev_pdf, prev_delta):
    """radiance[sample_id] += beta * map radiance (`environment`) for rays a..b that leave
    the scene (ends < 0)."""
    for i in range(a, b):
        if ends[i] >= 0:
            continue
        le, w = environment(env, env_light, pick, load3(dirs, i, 0), prev_pdf[i],
                            prev_delta[i])
        s = sample_id[i]
        for c in range(3):
            radiance[s, c] += beta[i, c] * le[c] * w


@numba.njit(**_STEP)
def direct(m, p, normal, g, d, offset, materials, lights, tris, env, cdf, pick, pixel, smp,
           seed, sampler, bounce, beta):
    """Next-event estimation at a hit p of ray direction d on material row m (shading
    normal, geometric normal g, spawn offset): one light chosen by power (cdf, pick), one
    point on it: (shadow-ray origin, direction, tmax, unshadowed contribution beta * f cos
    L / p, power-heuristic weighted for area lights, the object the shadow ray must hit
    first or -1); tmax 0 where there is nothing to trace. A proxy light's shadow ray has
    tmax inf and must hit its emitter (LIGHT_OBJECT) first: the proxy's point is not on
    the emitter."""
    none = (0.0, 0.0, 1.0)
    black = (0.0, 0.0, 0.0)
    if not nondelta(materials, m):
        return p, none, 0.0, black, -1  # only delta lobes: no light sample can be reflected
    n = face_forward(normal, d)
    ng = face_forward(g, d)
    dim = bounce * DIM_STRIDE
    li = _pick_light(cdf, draw(sampler, seed, pixel, smp, dim + DIM_PATH_LIGHT))
    u1, u2 = draw2(sampler, seed, pixel, smp, dim + DIM_PATH_LIGHT_POINT)
    wi, dist, le, pdf_l, delta = _sample_light(lights, li, tris, env, p, u1, u2)
    if pdf_l <= 0.0:
        return p, none, 0.0, black, -1
    f, pdf_b = evaluate(materials, m, n, ng, neg(d), wi, dot(g, d) < 0.0)
    if pdf_b <= 0.0:
        return p, none, 0.0, black, -1
    pl = pick[li] * pdf_l
    w = 1.0 / pick[li] if delta else power_heuristic(pl, pdf_b) / pl
    e = abs(dot(n, wi)) * w
    rgb = (beta[0] * f[0] * le[0] * e, beta[1] * f[1] * le[1] * e, beta[2] * f[2] * le[2] * e)
    if not (rgb[0] > 0.0 or rgb[1] > 0.0 or rgb[2] > 0.0):
        return p, none, 0.0, rgb, -1
    side = offset if dot(ng, wi) > 0.0 else -offset
    so = add(p, scale(ng, side))
    kind = int(lights[li, LIGHT_KIND])
    if kind == LIGHT_PROXY:
        return so, wi, np.inf, rgb, int(lights[li, LIGHT_OBJECT])
    if kind == LIGHT_SHAPE_SPHERE:  # in the accelerator: stop short of where the shadow
        # ray itself meets it (near its silhouette, the offset origin's ray can enter the
        # sphere well before the sampled point)
        t = _intersect_light(lights, li, so, wi)
        if t < np.inf:
            return so, wi, t * (1.0 - SHADOW_EPSILON), rgb, -1
        dist *= 1.0 - SHADOW_EPSILON
    if kind == LIGHT_MESH:  # in the accelerator
        dist *= 1.0 - SHADOW_EPSILON
    return so, wi, (max(dist - offset, 0.0) if dist < np.inf else dist), rgb, -1


@numba.njit(**_KERNEL)
def direct_light(a, b, idx, obj, pos, normal, geo_normal, dirs, offset, materials, lights,
                 tris, env, cdf, pick, sample_id, pixels, spp, seed, sampler, bounce, beta,
                 s_orig, s_dir, s_tmax, s_rgb, s_target):
    """Next-event estimation (`direct`) for hit rays idx[i], i in a..b: the shadow ray, the
    unshadowed contribution and the object it must hit first (s_target), written at i."""
    for i in range(a, b):
        r = idx[i]
        so, sd, st, rgb, target = direct(
            obj[r], load3(pos, r, 0), load3(normal, r, 0), load3(geo_normal, r, 0),
            load3(dirs, r, 0), offset[r], materials, lights, tris, env, cdf, pick,
            pixels[sample_id[r] // spp], sample_id[r] % spp, seed, sampler, bounce,
            load3(beta, r, 0))
        store3(s_orig, i, 0, so)
        store3(s_dir, i, 0, sd)
        s_tmax[i] = st
        store3(s_rgb, i, 0, rgb)
        s_target[i] = target


@numba.njit(**_KERNEL)
def add_direct(a, b, radiance, sample_id, idx, s_rgb, visible):
    """radiance[sample_id[idx[i]]] += s_rgb[i] where shadow ray i reached its light."""
    for i in range(a, b):
        if visible[i]:
            s = sample_id[idx[i]]
            for c in range(3):
                radiance[s, c] += s_rgb[i, c]


@numba.njit(**_STEP)
def scatter_one(m, p, normal, g, d, offset, materials, beta, eta_scale, pixel, smp, seed,
                sampler, bounce, roulette_depth):
    """The BSDF-sampled continuation of a ray of direction d hitting p on material row m:
    (origin offset to the side wi leaves by, wi, throughput, eta scale, pdf, delta,
    alive); alive False where the path ends (absorbed, or lost at Russian roulette,
    played from bounce `roulette_depth` on with survival min(max beta * eta scale,
    ROULETTE_CAP), as Mitsuba 3 does)."""
    entering = dot(g, d) < 0.0
    n = face_forward(normal, d)
    ng = face_forward(g, d)
    dim = bounce * DIM_STRIDE
    u_lobe, u_fresnel = draw2(sampler, seed, pixel, smp, dim + DIM_PATH_LOBE)
    u1, u2 = draw2(sampler, seed, pixel, smp, dim + DIM_PATH_DIRECTION)
    wi, wgt, pdf, delta, eta2 = sample(materials, m, d, n, ng, entering, u_lobe, u_fresnel,
                                       u1, u2)
    nb = (beta[0] * wgt[0], beta[1] * wgt[1], beta[2] * wgt[2])
    ne = eta_scale * eta2
    top = max(nb[0], max(nb[1], nb[2]))
    live = top > 0.0
    if live and bounce >= roulette_depth:
        q = min(top * ne, ROULETTE_CAP)
        if draw(sampler, seed, pixel, smp, dim + DIM_PATH_ROULETTE) >= q:
            live = False
        else:
            nb = scale(nb, 1.0 / q)
    side = offset if dot(ng, wi) > 0.0 else -offset
    return add(p, scale(ng, side)), wi, nb, ne, pdf, delta, live


@numba.njit(**_KERNEL)
def scatter(a, b, idx, obj, pos, normal, geo_normal, dirs, offset, materials, beta,
            eta_scale, sample_id, pixels, spp, seed, sampler, bounce, roulette_depth, o_orig,
            o_dir, o_beta, o_eta, o_pdf, o_delta, alive):
    """The continuation (`scatter_one`) of hit rays idx[i], i in a..b, written at i:
    origin, direction, throughput, eta scale, pdf, delta flag and alive."""
    for i in range(a, b):
        r = idx[i]
        no, wi, nb, ne, pdf, delta, live = scatter_one(
            obj[r], load3(pos, r, 0), load3(normal, r, 0), load3(geo_normal, r, 0),
            load3(dirs, r, 0), offset[r], materials, load3(beta, r, 0), eta_scale[r],
            pixels[sample_id[r] // spp], sample_id[r] % spp, seed, sampler, bounce,
            roulette_depth)
        alive[i] = live
        store3(o_orig, i, 0, no)
        store3(o_dir, i, 0, wi)
        store3(o_beta, i, 0, nb)
        o_eta[i] = ne
        o_pdf[i] = pdf
        o_delta[i] = delta


@numba.njit(**_KERNEL)
def compact(alive, idx, sample_id, live_id, orig, dirs, beta, eta, pdf, delta):
    """Move the live paths' rows (alive[i]) of scatter's outputs to the front, in order and
    in place (row i goes to its rank among the live ones, never after i), and their
    sample ids sample_id[idx[i]] to live_id: one pass instead of a boolean gather per
    array. Returns the number of live paths."""
    k = 0
    for i in range(alive.shape[0]):
        if not alive[i]:
            continue
        for c in range(3):
            orig[k, c] = orig[i, c]
            dirs[k, c] = dirs[i, c]
            beta[k, c] = beta[i, c]
        eta[k] = eta[i]
        pdf[k] = pdf[i]
        delta[k] = delta[i]
        live_id[k] = sample_id[idx[i]]
        k += 1
    return k


@numba.njit(cache=True, inline="always")
def _glow(a, e):
    """An albedo channel a of a surface that also emits e: the emission added, capped at 1
    (`light_aov`); a itself where it does not emit."""
    return a if not e > 0.0 else min(a + e, 1.0)


@numba.njit(cache=True, inline="always")
def first_aov(materials, m, normal, d, beta):
    """(albedo, normal) AOVs of a vertex with a non-delta lobe (what a denoiser is guided
    by: through mirrors and glass, the surface seen in them): beta * MAT_COLOR (the
    specular chain's throughput tints it), plus beta * MAT_EMISSION capped at 1 where the
    surface emits (`light_aov`), and the shading normal facing the ray."""
    b0, b1, b2 = beta[0], beta[1], beta[2]
    return (_glow(b0 * materials[m, MAT_COLOR], b0 * materials[m, MAT_EMISSION]),
            _glow(b1 * materials[m, MAT_COLOR + 1], b1 * materials[m, MAT_EMISSION + 1]),
            _glow(b2 * materials[m, MAT_COLOR + 2], b2 * materials[m, MAT_EMISSION + 2])), \
        face_forward(normal, d)


@numba.njit(cache=True, inline="always")
def light_aov(lights, li, o, d, t, beta):
    """(albedo, normal) AOVs of area light li met by ray o + t d before any non-delta
    vertex (seen from the camera, or through mirrors and glass): its radiance times beta,
    capped at 1, and its normal facing the ray. As Cycles' denoising albedo of emission:
    the light stands out of a black background for the denoiser, which otherwise sees two
    regions of albedo and normal 0 and blurs one into the other."""
    le = _radiance(lights, li)
    return (min(beta[0] * le[0], 1.0), min(beta[1] * le[1], 1.0), min(beta[2] * le[2], 1.0)), \
        _light_normal(lights, li, o, d, t)


@numba.njit(**_KERNEL)
def record_aovs(a, b, idx, obj, normal, dirs, materials, beta, sample_id, found, albedo,
                normal_out):
    """Albedo and normal AOVs (`first_aov`) of the first vertex with a non-delta lobe on
    each path: for hits idx[i], i in a..b, whose sample has none yet."""
    for i in range(a, b):
        r = idx[i]
        s = sample_id[r]
        m = obj[r]
        if found[s] or not nondelta(materials, m):
            continue
        found[s] = True
        alb, n = first_aov(materials, m, load3(normal, r, 0), load3(dirs, r, 0),
                           load3(beta, r, 0))
        store3(albedo, s, 0, alb)
        store3(normal_out, s, 0, n)


@numba.njit(**_KERNEL)
def record_light_aovs(a, b, light, light_t, origins, dirs, lights, beta, sample_id, found,
                      albedo, normal_out):
    """Albedo and normal AOVs (`light_aov`) of rays a..b that end on an area light
    (light[i] >= 0) before their path found a non-delta vertex."""
    for i in range(a, b):
        li = light[i]
        s = sample_id[i]
        if li < 0 or found[s]:
            continue
        found[s] = True
        alb, n = light_aov(lights, li, load3(origins, i, 0), load3(dirs, i, 0), light_t[i],
                           load3(beta, i, 0))
        store3(albedo, s, 0, alb)
        store3(normal_out, s, 0, n)
