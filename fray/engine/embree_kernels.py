"""numba kernels behind `embree.py`: float64 refinement of Embree's float32 hits,
interpolation of normals and uv, and the float32 ray conversion, per chunk of rays
(`nogil`, so the accelerator's threads run them side by side with Embree)."""

import numpy as np
from numba import njit

from .layout import VTX_NORMAL, VTX_POS, VTX_UV
from .vecmath import add, cross, dot, load3, normalize_or, scale, store3, sub

__all__ = ["refine", "surface_kernel", "distance_kernel", "local32_kernel",
           "store_hits_kernel", "hit_point", "ERROR_BOUND"]

# Relative float32 error bound of a point Embree reconstructs from a triangle in its
# local frame: pbrt-v4's gamma(7) for the barycentric sum, doubled for Embree's own
# rounding of the ray origin and of its edge tests (float32, u = 2^-24).
ERROR_BOUND = 2.0 * 7.0 * 2.0**-24 / (1.0 - 7.0 * 2.0**-24)


@njit(cache=True, inline="always")
def refine(v0, e1, e2, o, d, u, v):  # pragma: no cover
    """Barycentrics (bu, bv) of the ray o + t d's float64 hit on the triangle with corner
    v0 and edges e1, e2.

    Moller-Trumbore in float64 against the triangle Embree picked, falling back to
    Embree's float32 (u, v) when the ray is parallel to it; clamped onto the triangle
    (float32 hits at edges may land just outside).
    """
    p = cross(d, e2)
    det = dot(e1, p)
    bu = u
    bv = v
    if abs(det) > 1e-300:
        inv = 1.0 / det
        t = sub(o, v0)
        ru = dot(t, p) * inv
        rv = dot(d, cross(t, e1)) * inv
        if np.isfinite(ru) and np.isfinite(rv):
            bu, bv = ru, rv
    bu = max(bu, 0.0)
    bv = max(bv, 0.0)
    s = bu + bv
    if s > 1.0:
        bu /= s
        bv /= s
    return bu, bv


@njit(cache=True, inline="always")
def hit_point(i, geom, prim, u, v, origins, directions, vertices, faces, face_offset):
    """(t, hit point, bu, bv, e1, e2, i0, i1, i2) of hit i (geom[i] >= 0): float64 distance
    and point from the refined barycentrics, the triangle's edges and vertex indices.

    t is summed as (x dx + z dz) + y dy, the association np.einsum("ij,ij->i") used
    before this was fused, so it is unchanged to the last bit."""
    f = face_offset[geom[i]] + prim[i]
    i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
    v0 = load3(vertices, i0, VTX_POS)
    e1 = sub(load3(vertices, i1, VTX_POS), v0)
    e2 = sub(load3(vertices, i2, VTX_POS), v0)
    o = load3(origins, i, 0)
    d = load3(directions, i, 0)
    bu, bv = refine(v0, e1, e2, o, d, np.float64(u[i]), np.float64(v[i]))
    p = add(add(v0, scale(e1, bu)), scale(e2, bv))
    w = sub(p, o)
    t = (w[0] * d[0] + w[2] * d[2]) + w[1] * d[1]
    return t, p, bu, bv, e1, e2, i0, i1, i2


@njit(cache=True, inline="always")
def _interpolate(vertices, col, i0, i1, i2, bw, bu, bv):
    """Column col of the three vertices, weighted by the barycentrics."""
    return bw * vertices[i0, col] + bu * vertices[i1, col] + bv * vertices[i2, col]


@njit(cache=True, inline="always")
def _magnitude(vertices, center, i0, i1, i2, bw, bu, bv, e1, e2):
    """Largest local-frame coordinate that Embree's float32 test of this hit rounds: of the
    barycentric sum (pbrt's sum |b_i p_i|, per axis) plus of the triangle's edges, which
    its edge tests subtract from the ray origin. Every axis counts, not only the normal's:
    Embree's test mixes them, so a plane at z = 0 still has an error from x and y."""
    m = 0.0
    for k in range(3):
        c = (abs(bw * (vertices[i0, VTX_POS + k] - center[k]))
             + abs(bu * (vertices[i1, VTX_POS + k] - center[k]))
             + abs(bv * (vertices[i2, VTX_POS + k] - center[k])))
        m = max(m, c + max(abs(e1[k]), abs(e2[k])))
    return m


@njit(cache=True, inline="always")
def _terminator_lift(vertices, p, i0, i1, i2, bw, bu, bv):
    """Hanika's offset of p: minus the barycentric blend of p's depth below each vertex's
    tangent plane (zero above it), so convex smooth-shaded facets rise to the surface
    their vertex normals describe and concave ones stay flat."""
    out = (0.0, 0.0, 0.0)
    for j in range(3):
        vi = i0 if j == 0 else (i1 if j == 1 else i2)
        w = bw if j == 0 else (bu if j == 1 else bv)
        nv = load3(vertices, vi, VTX_NORMAL)
        below = min(0.0, dot(sub(p, load3(vertices, vi, VTX_POS)), nv))
        out = sub(out, scale(nv, w * below))
    return out


@njit(cache=True, nogil=True)
def surface_kernel(geom, prim, u, v, origins, directions, vertices, faces, face_offset,
                    a, b, pos, ns, ng, tex, t, center, lift, err):  # pragma: no cover
    """Float64 hit point, normals, uv and distance t = (P - o) . d of rays a..b, one pass,
    with the two things a secondary ray needs to leave the surface cleanly:

    - ``err``: how far off the float32 triangle Embree sees the point may lie (pbrt-v4's
      bound, from the local-frame coordinates about ``center``), so a ray started that
      far off it along the geometric normal cannot hit it again;
    - ``lift``: the hit moved onto the smooth surface the vertex normals imply (Hanika,
      "Hacking the shadow terminator", Ray Tracing Gems II), where shadow rays start so
      that a coarse smooth-shaded mesh does not shadow itself facet by facet.

    ``vertices`` rows are laid out as `layout.VTX_*` (x, y, z, nx, ny, nz, u, v): one
    64-byte line per vertex, as nearly every ray hits a different triangle. nogil: the
    pool runs it chunk by chunk, right after Embree has answered for the chunk.
    """
    for i in range(a, b):
        g = geom[i]
        if g < 0:
            for k in range(3):
                pos[i, k] = np.nan
                ns[i, k] = 0.0
                ng[i, k] = 0.0
            tex[i, 0] = 0.0
            tex[i, 1] = 0.0
            t[i] = np.inf
            err[i] = 0.0
            for k in range(3):
                lift[i, k] = np.nan
            continue
        t[i], p, bu, bv, e1, e2, i0, i1, i2 = hit_point(
            i, geom, prim, u, v, origins, directions, vertices, faces, face_offset)
        bw = 1.0 - bu - bv
        store3(pos, i, 0, p)
        gn = cross(e1, e2)
        gn = normalize_or(gn, gn, 0.0)
        sn = (_interpolate(vertices, VTX_NORMAL, i0, i1, i2, bw, bu, bv),
              _interpolate(vertices, VTX_NORMAL + 1, i0, i1, i2, bw, bu, bv),
              _interpolate(vertices, VTX_NORMAL + 2, i0, i1, i2, bw, bu, bv))
        # opposing vertex normals cancel: fall back to the face
        store3(ng, i, 0, gn)
        store3(ns, i, 0, normalize_or(sn, gn, 1e-12))
        tex[i, 0] = _interpolate(vertices, VTX_UV, i0, i1, i2, bw, bu, bv)
        tex[i, 1] = _interpolate(vertices, VTX_UV + 1, i0, i1, i2, bw, bu, bv)
        err[i] = ERROR_BOUND * _magnitude(vertices, center, i0, i1, i2, bw, bu, bv, e1, e2)
        store3(lift, i, 0, add(p, _terminator_lift(vertices, p, i0, i1, i2, bw, bu, bv)))


@njit(cache=True, nogil=True)
def distance_kernel(geom, prim, u, v, origins, directions, vertices, faces, face_offset,
                     a, b, t):  # pragma: no cover - compiled
    """Only the float64 distance of `surface_kernel` (bit-identical), for shadow rays."""
    for i in range(a, b):
        g = geom[i]
        if g < 0:
            t[i] = np.inf
            continue
        t[i] = hit_point(i, geom, prim, u, v, origins, directions, vertices, faces,
                         face_offset)[0]


@njit(cache=True, nogil=True)
def local32_kernel(o, d, tm, center, rows, a, b, o32, d32, t32):  # pragma: no cover
    """Rays a..b (rays rows[a..b] when rows is not empty) as Embree wants them, in one
    pass: float32, origins in the local frame, tmax rounded down so Embree never
    reports a hit beyond the float64 tmax.

    nogil: it runs in the pool's threads, next to Embree.
    """
    gather = rows.shape[0] > 0
    for j in range(b - a):
        i = rows[a + j] if gather else a + j
        for k in range(3):
            o32[j, k] = np.float32(o[i, k] - center[k])
            d32[j, k] = np.float32(d[i, k])
        t = np.float32(tm[i])
        if t > tm[i]:
            t = np.nextafter(t, np.float32(0.0))
        t32[j] = t


@njit(cache=True, nogil=True)
def store_hits_kernel(geom_id, prim_id, tfar, hu, hv, a, face_offset, geom, prim, t, u,
                      v):  # pragma: no cover
    """Embree's float32 answers for rays a.. into the batch's arrays: the one geometry's
    primID split into (mesh, face within it) by the meshes' first faces ``face_offset``
    (the last one at or below it); misses get geom = prim = -1, t inf, u = v = 0
    (Embree leaves tfar at tmax and u, v undefined)."""
    last = face_offset.shape[0] - 1
    for j in range(geom_id.shape[0]):
        i = a + j
        if geom_id[j] >= 0:
            f = prim_id[j]
            lo, hi = 0, last
            while lo < hi:  # the last mesh whose first face is <= f
                mid = (lo + hi + 1) // 2
                if face_offset[mid] <= f:
                    lo = mid
                else:
                    hi = mid - 1
            geom[i] = lo
            prim[i] = f - face_offset[lo]
            t[i] = tfar[j]
            u[i] = hu[j]
            v[i] = hv[j]
        else:
            geom[i] = -1
            prim[i] = -1
            t[i] = np.inf
            u[i] = 0.0
            v[i] = 0.0
