"""How the path integrator samples its lights and weighs a BSDF ray that finds one.

Light radiometry. Point lights (intensity I) and directional lights (irradiance E) are
delta lights, reached by next-event estimation only. Sphere and rect lights are area
lights of uniform radiance, chosen so that, seen from afar, they light a surface as the
Whitted integrator's point-sample average does: a sphere light of radius r has radiance
I / (pi r^2) (its irradiance at distance d outside it is exactly I / d^2), a rect light
of area A radiance I / A on both faces. Area lights are not in the accelerator: rays are
tested against them (`_intersect_light`, by `path_kernels.nearest_light`), so BSDF
samples find them and their emission is weighted against next-event estimation by the
power heuristic. Emissive meshes (LIGHT_MESH) are in the accelerator: one light per
mesh, sampled uniformly in area over its triangles (`_sample_mesh`), so a BSDF hit's pdf
needs only its distance and normal. So are emissive exact spheres (LIGHT_SHAPE_SPHERE):
sampled in the cone they subtend, as sphere lights are, so a BSDF hit's pdf needs only
the ray's origin (`_emitter_pdf`). Other emissive exact shapes and emissive implicit
surfaces (LIGHT_PROXY) are sampled by area on a proxy mesh that contains them, the
shadow ray shot at the true surface (`emitter_kernels`). The environment map (LIGHT_ENV)
is sampled by `envmap_kernels.env_sample`. One light is picked per next-event
estimation by power (`_pick_light` over the cdf of `path.light_power`).
"""

import math

import numba
import numpy as np

from ..emitter_kernels import area_point, proxy_pdf, sample_proxy
from ..envmap_kernels import env_radiance, env_sample
from ..layout import (
    LIGHT_AREA,
    LIGHT_COUNT,
    LIGHT_DIRECTIONAL,
    LIGHT_EDGE1,
    LIGHT_EDGE2,
    LIGHT_ENV,
    LIGHT_FIRST,
    LIGHT_KIND,
    LIGHT_MESH,
    LIGHT_POINT,
    LIGHT_POS,
    LIGHT_PROXY,
    LIGHT_RADIUS,
    LIGHT_RECT,
    LIGHT_RGB,
    LIGHT_SHAPE_SPHERE,
    LIGHT_SPHERE,
    LIGHT_SPOT,
    TRI_EDGE1,
    TRI_EDGE2,
)
from ..light_kernels import spot_profile
from ..vecmath import add, cross, div, dot, face_forward, length, load3, neg, scale, sub
from .bsdf_kernels import frame

__all__ = ["_radiance", "_intersect_light", "_light_normal", "_light_pdf", "_emitter_pdf",
           "_sample_light", "_pick_light"]


@numba.njit(cache=True)
def _radiance(lights, li):
    """Emitted radiance of area light li (see the module docstring)."""
    kind = int(lights[li, LIGHT_KIND])
    if kind == LIGHT_MESH or kind == LIGHT_SHAPE_SPHERE:
        return load3(lights, li, LIGHT_RGB)
    if kind == LIGHT_SPHERE:
        r = lights[li, LIGHT_RADIUS]
        k = 1.0 / (math.pi * r * r)
    else:
        k = 1.0 / length(cross(load3(lights, li, LIGHT_EDGE1), load3(lights, li, LIGHT_EDGE2)))
    return scale(load3(lights, li, LIGHT_RGB), k)


@numba.njit(cache=True, inline="always")
def _cone(lights, li, p):
    """(axis, 1 - cos theta_max) of the cone sphere light li subtends at p; 0 inside."""
    w = sub(load3(lights, li, LIGHT_POS), p)
    d2 = dot(w, w)
    r = lights[li, LIGHT_RADIUS]
    if d2 <= r * r:
        return w, 0.0
    sin2 = r * r / d2
    return div(w, math.sqrt(d2)), sin2 / (1.0 + math.sqrt(max(0.0, 1.0 - sin2)))


@numba.njit(cache=True)
def _intersect_light(lights, li, o, d):
    """Distance along o + t d to area light li or an emissive exact sphere (inf for a
    miss, a delta light, or a sphere seen from inside)."""
    kind = int(lights[li, LIGHT_KIND])
    c = load3(lights, li, LIGHT_POS)
    if kind == LIGHT_SPHERE or kind == LIGHT_SHAPE_SPHERE:
        oc = sub(o, c)
        r = lights[li, LIGHT_RADIUS]
        bq = dot(oc, d)
        cq = dot(oc, oc) - r * r
        disc = bq * bq - cq
        if cq <= 0.0 or disc < 0.0:
            return np.inf
        t = -bq - math.sqrt(disc)
        return t if t > 0.0 else np.inf
    if kind == LIGHT_RECT:
        e1 = load3(lights, li, LIGHT_EDGE1)
        e2 = load3(lights, li, LIGHT_EDGE2)
        nl = cross(e1, e2)
        denom = dot(nl, d)
        if denom == 0.0:
            return np.inf
        t = dot(nl, sub(c, o)) / denom
        if not t > 0.0:
            return np.inf
        q = sub(add(o, scale(d, t)), c)
        nn = dot(nl, nl)
        u = dot(cross(q, e2), nl) / nn
        v = dot(cross(e1, q), nl) / nn
        if u < 0.0 or u > 1.0 or v < 0.0 or v > 1.0:
            return np.inf
        return t
    return np.inf


@numba.njit(cache=True, inline="always")
def _light_normal(lights, li, o, d, t):
    """Unit normal of area light li (a sphere or rect light) where ray o + t d meets it:
    a sphere's outward normal, a rect's e1 x e2, either turned against d."""
    if int(lights[li, LIGHT_KIND]) == LIGHT_SPHERE:
        n = div(sub(add(o, scale(d, t)), load3(lights, li, LIGHT_POS)), lights[li, LIGHT_RADIUS])
    else:
        nl = cross(load3(lights, li, LIGHT_EDGE1), load3(lights, li, LIGHT_EDGE2))
        n = div(nl, length(nl))
    return face_forward(n, d)


@numba.njit(cache=True)
def _light_pdf(lights, li, p, d, t):
    """Solid-angle density with which `_sample_light` draws direction d from p, whose ray
    meets area light li (or an emissive exact sphere) at distance t."""
    kind = int(lights[li, LIGHT_KIND])
    if kind == LIGHT_SPHERE or kind == LIGHT_SHAPE_SPHERE:
        _, one_minus = _cone(lights, li, p)
        return 1.0 / (2.0 * math.pi * one_minus) if one_minus > 0.0 else 0.0
    nl = cross(load3(lights, li, LIGHT_EDGE1), load3(lights, li, LIGHT_EDGE2))
    area = length(nl)
    cos_l = abs(dot(nl, d)) / area
    return t * t / (area * cos_l) if cos_l > 0.0 else 0.0


@numba.njit(cache=True, inline="always")
def _mesh_pdf(lights, li, d, t, ng):
    """Solid-angle density with which `_sample_mesh` draws direction d, whose ray meets
    mesh light li at distance t where its geometric normal is ng."""
    cos_l = abs(dot(ng, d))
    return t * t / (lights[li, LIGHT_AREA] * cos_l) if cos_l > 0.0 else 0.0


@numba.njit(cache=True)
def _emitter_pdf(lights, li, tris, o, d, t, ng):
    """Solid-angle density with which `_sample_light` draws direction d from o towards
    emitter li (an emissive mesh, exact sphere or proxy light), whose surface the ray
    meets at distance t with geometric normal ng."""
    kind = int(lights[li, LIGHT_KIND])
    if kind == LIGHT_MESH:
        return _mesh_pdf(lights, li, d, t, ng)
    if kind == LIGHT_PROXY:
        return proxy_pdf(lights, li, tris, o, d)
    return _light_pdf(lights, li, o, d, t)


@numba.njit(cache=True)
def _sample_mesh(lights, li, tris, p, u1, u2):
    """A point on mesh light li uniform in area (a triangle by its area share, u1 reused
    within its interval): (wi, distance, radiance, solid-angle pdf)."""
    q, k = area_point(tris, int(lights[li, LIGHT_FIRST]), int(lights[li, LIGHT_COUNT]), u1, u2)
    e1 = load3(tris, k, TRI_EDGE1)
    e2 = load3(tris, k, TRI_EDGE2)
    w = sub(q, p)
    dist = length(w)
    if not dist > 0.0:
        return w, 0.0, load3(lights, li, LIGHT_RGB), 0.0
    wi = div(w, dist)
    ng = cross(e1, e2)
    ng = div(ng, length(ng))
    return wi, dist, load3(lights, li, LIGHT_RGB), _mesh_pdf(lights, li, wi, dist, ng)


@numba.njit(cache=True)
def _sample_light(lights, li, tris, env, p, u1, u2):
    """A direction from p towards light li: (wi, distance, incident radiance, solid-angle
    pdf, delta). Delta lights give their irradiance-per-cosine and pdf 1; pdf 0 means no
    sample (p inside a sphere light, or edge-on to a rect). The environment map's
    distance is inf."""
    kind = int(lights[li, LIGHT_KIND])
    rgb = load3(lights, li, LIGHT_RGB)
    c = load3(lights, li, LIGHT_POS)
    if kind == LIGHT_ENV:
        wi, pdf = env_sample(env, u1, u2)
        return wi, np.inf, env_radiance(env, wi), pdf, False
    if kind == LIGHT_MESH:
        wi, dist, le, pdf = _sample_mesh(lights, li, tris, p, u1, u2)
        return wi, dist, le, pdf, False
    if kind == LIGHT_PROXY:
        wi, dist, le, pdf = sample_proxy(lights, li, tris, p, u1, u2)
        return wi, dist, le, pdf, False
    if kind == LIGHT_DIRECTIONAL:  # travels along its direction
        w = neg(c)
        return div(w, length(w)), np.inf, rgb, 1.0, True
    if kind == LIGHT_POINT or kind == LIGHT_SPOT:  # a spot: a point light within its cone
        w = sub(c, p)
        d2 = dot(w, w)
        dist = math.sqrt(d2)
        wi = div(w, dist)
        k = 1.0 / d2 if kind == LIGHT_POINT else spot_profile(lights, li, wi) / d2
        return wi, dist, scale(rgb, k), 1.0, True
    if kind == LIGHT_SPHERE or kind == LIGHT_SHAPE_SPHERE:  # uniform in the subtended cone
        # (pbrt's Sphere::Sample)
        axis, one_minus = _cone(lights, li, p)
        if one_minus <= 0.0:
            return axis, 0.0, rgb, 0.0, False
        cos_t = 1.0 - u1 * one_minus
        sin_t = math.sqrt(max(0.0, 1.0 - cos_t * cos_t))
        phi = 2.0 * math.pi * u2
        t, b = frame(axis)
        wi = add(add(scale(t, sin_t * math.cos(phi)), scale(b, sin_t * math.sin(phi))),
                 scale(axis, cos_t))
        w = sub(c, p)
        bq = dot(w, wi)
        r = lights[li, LIGHT_RADIUS]
        disc = max(0.0, r * r - (dot(w, w) - bq * bq))
        return wi, bq - math.sqrt(disc), _radiance(lights, li), \
            1.0 / (2.0 * math.pi * one_minus), False
    # rect: uniform in area, converted to solid angle
    q = add(add(c, scale(load3(lights, li, LIGHT_EDGE1), u1)),
            scale(load3(lights, li, LIGHT_EDGE2), u2))
    w = sub(q, p)
    dist = length(w)
    wi = div(w, dist)
    return wi, dist, _radiance(lights, li), _light_pdf(lights, li, p, wi, dist), False


@numba.njit(cache=True, inline="always")
def _pick_light(cdf, u):
    """Index of the light whose cumulative-probability interval holds u: the first k
    with u < cdf[k], else the last (a binary search: scenes of many emissive spheres)."""
    lo = 0
    hi = cdf.shape[0] - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if u < cdf[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo
