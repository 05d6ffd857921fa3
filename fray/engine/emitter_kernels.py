"""numba helpers of the path integrator's proxy lights (LIGHT_PROXY, `proxies`): emissive
exact shapes other than plain spheres and emissive implicit surfaces, sampled by area
on a proxy mesh that contains them, with the shadow ray shot at the true surface.

A point q uniform in area on the proxy (total area A) gives the direction wi = (q - p) /
|q - p|; every proxy point on the ray (p, wi) could have given it, so its solid-angle
density is the sum over the ray's proxy crossings k of t_k^2 / (A |cos_k|)
(`proxy_pdf`): what next-event estimation divides by and what a BSDF hit on the emitter
is weighted with. The sample counts only where the shadow ray's closest hit is the
emitter itself (path.py's `_visible`), with the emitter's radiance. MIS is then
unbiased for any proxy: directions the proxy misses have density 0 and are BSDF
sampling's alone. The crossings are found through a BVH over the proxy's triangles
(`proxies.proxy_table`), walked by skip links, so no stack is needed.
"""

import math

import numba
import numpy as np

from .layout import (
    LIGHT_AREA,
    LIGHT_COUNT,
    LIGHT_FIRST,
    LIGHT_RGB,
    PROXY_COUNT,
    PROXY_FIRST,
    PROXY_HI,
    PROXY_LO,
    PROXY_SKIP,
    TRI_CDF,
    TRI_EDGE1,
    TRI_EDGE2,
    TRI_V0,
)
from .vecmath import add, cross, div, dot, length, load3, scale, sub

__all__ = ["area_point", "proxy_pdf", "sample_proxy"]


@numba.njit(cache=True, inline="always")
def area_point(tris, lo, count, u1, u2):
    """(point, triangle) uniform in area over triangles lo..lo+count of an area-cdf table
    (a triangle by its area share, u1 reused within its interval)."""
    k = lo
    hi = lo + count - 1
    while k < hi:  # binary search: the first triangle whose cdf passes u1
        mid = (k + hi) // 2
        if tris[mid, TRI_CDF] <= u1:
            k = mid + 1
        else:
            hi = mid
    c0 = tris[k - 1, TRI_CDF] if k > lo else 0.0
    u1 = min(max((u1 - c0) / max(tris[k, TRI_CDF] - c0, 1e-300), 0.0), 1.0)
    su = math.sqrt(u1)
    e1 = load3(tris, k, TRI_EDGE1)
    e2 = load3(tris, k, TRI_EDGE2)
    q = add(load3(tris, k, TRI_V0), add(scale(e1, su * (1.0 - u2)), scale(e2, su * u2)))
    return q, k


@numba.njit(cache=True, inline="always")
def _crossing(tris, k, o, d):
    """t^2 / |cos| of the ray o + t d (t > 0) through triangle k, 0 for no crossing
    (Moller-Trumbore, both faces)."""
    e1 = load3(tris, k, TRI_EDGE1)
    e2 = load3(tris, k, TRI_EDGE2)
    pv = cross(d, e2)
    det = dot(e1, pv)
    if det == 0.0:
        return 0.0
    inv = 1.0 / det
    s = sub(o, load3(tris, k, TRI_V0))
    u = dot(s, pv) * inv
    if u < 0.0 or u > 1.0:
        return 0.0
    qv = cross(s, e1)
    v = dot(d, qv) * inv
    if v < 0.0 or u + v > 1.0:
        return 0.0
    t = dot(e2, qv) * inv
    if not t > 0.0:
        return 0.0
    n = cross(e1, e2)
    return t * t * length(n) / abs(det)  # |cos| = |det| / |n| for a unit d


@numba.njit(cache=True, inline="always")
def _inverse(d):
    """1 / d, huge and finite for 0 (so 0 * it is 0), as `bvh_kernels` has it: not
    imported from there, which would load the quadric kernels for every path render."""
    return 1.0 / d if d != 0.0 else np.copysign(1e300, d)


@numba.njit(cache=True, inline="always")
def _enters(tris, k, o, inv):
    """Whether the ray o + t d, t >= 0, meets node k's box (inv = 1 / d)."""
    t0 = (tris[k, PROXY_LO] - o[0]) * inv[0]
    t1 = (tris[k, PROXY_HI] - o[0]) * inv[0]
    tn, tf = min(t0, t1), max(t0, t1)
    t0 = (tris[k, PROXY_LO + 1] - o[1]) * inv[1]
    t1 = (tris[k, PROXY_HI + 1] - o[1]) * inv[1]
    tn, tf = max(tn, min(t0, t1)), min(tf, max(t0, t1))
    t0 = (tris[k, PROXY_LO + 2] - o[2]) * inv[2]
    t1 = (tris[k, PROXY_HI + 2] - o[2]) * inv[2]
    return max(tn, min(t0, t1), 0.0) <= min(tf, max(t0, t1))


@numba.njit(cache=True)
def proxy_pdf(lights, li, tris, o, d, skip=-1):
    """Solid-angle density with which `sample_proxy` draws unit direction d from o towards
    proxy light li: the sum over the ray's crossings of its triangles (but `skip`), found
    by walking its BVH's skip links (no stack)."""
    k = int(lights[li, LIGHT_FIRST]) + int(lights[li, LIGHT_COUNT])  # the root
    end = int(tris[k, PROXY_SKIP])
    inv = (_inverse(d[0]), _inverse(d[1]), _inverse(d[2]))
    acc = 0.0
    while k < end:
        if not _enters(tris, k, o, inv):
            k = int(tris[k, PROXY_SKIP])
            continue
        m = int(tris[k, PROXY_COUNT])
        if m == 0:
            k += 1  # its first child
            continue
        lo = int(tris[k, PROXY_FIRST])
        for j in range(lo, lo + m):
            if j != skip:
                acc += _crossing(tris, j, o, d)
        k = int(tris[k, PROXY_SKIP])
    return acc / lights[li, LIGHT_AREA]


@numba.njit(cache=True)
def sample_proxy(lights, li, tris, p, u1, u2):
    """A point on proxy light li's mesh uniform in area: (wi, distance to it, radiance,
    solid-angle pdf of wi); pdf 0 where p is the point. The sampled triangle's term is
    computed at the point itself, not re-found by a ray test (which may miss at edges)."""
    q, k = area_point(tris, int(lights[li, LIGHT_FIRST]), int(lights[li, LIGHT_COUNT]), u1, u2)
    w = sub(q, p)
    dist = length(w)
    le = load3(lights, li, LIGHT_RGB)
    if not dist > 0.0:
        return w, 0.0, le, 0.0
    wi = div(w, dist)
    n = cross(load3(tris, k, TRI_EDGE1), load3(tris, k, TRI_EDGE2))
    cos_l = abs(dot(n, wi)) / length(n)
    if not cos_l > 0.0:
        return wi, dist, le, 0.0
    own = dist * dist / (cos_l * lights[li, LIGHT_AREA])
    return wi, dist, le, own + proxy_pdf(lights, li, tris, p, wi, k)
