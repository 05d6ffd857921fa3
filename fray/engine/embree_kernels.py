"""numba kernels behind `embree.py`: float64 refinement of Embree's float32 hits,
interpolation of normals and uv, and the float32 ray conversion, per chunk of rays
(`nogil`, so the accelerator's threads run them side by side with Embree)."""

import numpy as np
from numba import njit

__all__ = ["refine", "surface_kernel", "distance_kernel", "local32_kernel",
           "store_hits_kernel", "hit_point"]


@njit(cache=True, inline="always")
def refine(i0, i1, i2, vertices, ox, oy, oz, dx, dy, dz, u, v):  # pragma: no cover
    """Barycentrics (bu, bv) of the ray's float64 hit on triangle (i0, i1, i2).

    Moller-Trumbore in float64 against the triangle Embree picked, falling back to
    Embree's float32 (u, v) when the ray is parallel to it; clamped onto the triangle
    (float32 hits at edges may land just outside).
    """
    e1x = vertices[i1, 0] - vertices[i0, 0]
    e1y = vertices[i1, 1] - vertices[i0, 1]
    e1z = vertices[i1, 2] - vertices[i0, 2]
    e2x = vertices[i2, 0] - vertices[i0, 0]
    e2y = vertices[i2, 1] - vertices[i0, 1]
    e2z = vertices[i2, 2] - vertices[i0, 2]
    px = dy * e2z - dz * e2y
    py = dz * e2x - dx * e2z
    pz = dx * e2y - dy * e2x
    det = e1x * px + e1y * py + e1z * pz
    bu = u
    bv = v
    if abs(det) > 1e-300:
        inv = 1.0 / det
        tx = ox - vertices[i0, 0]
        ty = oy - vertices[i0, 1]
        tz = oz - vertices[i0, 2]
        ru = (tx * px + ty * py + tz * pz) * inv
        qx = ty * e1z - tz * e1y
        qy = tz * e1x - tx * e1z
        qz = tx * e1y - ty * e1x
        rv = (dx * qx + dy * qy + dz * qz) * inv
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
    """Triangle, refined barycentrics, float64 hit point and t of hit i (geom[i] >= 0).

    t is summed as (x dx + z dz) + y dy, the association np.einsum("ij,ij->i") used
    before this was fused, so it is unchanged to the last bit."""
    f = face_offset[geom[i]] + prim[i]
    i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
    ox, oy, oz = origins[i, 0], origins[i, 1], origins[i, 2]
    dx, dy, dz = directions[i, 0], directions[i, 1], directions[i, 2]
    bu, bv = refine(i0, i1, i2, vertices, ox, oy, oz, dx, dy, dz,
                    np.float64(u[i]), np.float64(v[i]))
    px = vertices[i0, 0] + bu * (vertices[i1, 0] - vertices[i0, 0]) \
        + bv * (vertices[i2, 0] - vertices[i0, 0])
    py = vertices[i0, 1] + bu * (vertices[i1, 1] - vertices[i0, 1]) \
        + bv * (vertices[i2, 1] - vertices[i0, 1])
    pz = vertices[i0, 2] + bu * (vertices[i1, 2] - vertices[i0, 2]) \
        + bv * (vertices[i2, 2] - vertices[i0, 2])
    t = ((px - ox) * dx + (pz - oz) * dz) + (py - oy) * dy
    return i0, i1, i2, bu, bv, px, py, pz, t


@njit(cache=True, nogil=True)
def surface_kernel(geom, prim, u, v, origins, directions, vertices, faces, face_offset,
                    a, b, pos, ns, ng, tex, t):  # pragma: no cover - compiled
    """Float64 hit point, normals, uv and distance t = (P - o) . d of rays a..b, one pass.

    ``vertices`` rows are (x, y, z, nx, ny, nz, u, v): one 64-byte line per vertex, as
    nearly every ray hits a different triangle. nogil: the pool runs it chunk by chunk,
    right after Embree has answered for the chunk.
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
            continue
        i0, i1, i2, bu, bv, px, py, pz, t[i] = hit_point(
            i, geom, prim, u, v, origins, directions, vertices, faces, face_offset)
        bw = 1.0 - bu - bv
        e1x = vertices[i1, 0] - vertices[i0, 0]
        e1y = vertices[i1, 1] - vertices[i0, 1]
        e1z = vertices[i1, 2] - vertices[i0, 2]
        e2x = vertices[i2, 0] - vertices[i0, 0]
        e2y = vertices[i2, 1] - vertices[i0, 1]
        e2z = vertices[i2, 2] - vertices[i0, 2]
        pos[i, 0] = px
        pos[i, 1] = py
        pos[i, 2] = pz
        gx = e1y * e2z - e1z * e2y
        gy = e1z * e2x - e1x * e2z
        gz = e1x * e2y - e1y * e2x
        gl = np.sqrt(gx * gx + gy * gy + gz * gz)
        if gl > 0.0:
            gx, gy, gz = gx / gl, gy / gl, gz / gl
        sx = bw * vertices[i0, 3] + bu * vertices[i1, 3] + bv * vertices[i2, 3]
        sy = bw * vertices[i0, 4] + bu * vertices[i1, 4] + bv * vertices[i2, 4]
        sz = bw * vertices[i0, 5] + bu * vertices[i1, 5] + bv * vertices[i2, 5]
        sl = np.sqrt(sx * sx + sy * sy + sz * sz)
        if sl > 1e-12:
            sx, sy, sz = sx / sl, sy / sl, sz / sl
        else:  # opposing vertex normals cancel: fall back to the face
            sx, sy, sz = gx, gy, gz
        ng[i, 0], ng[i, 1], ng[i, 2] = gx, gy, gz
        ns[i, 0], ns[i, 1], ns[i, 2] = sx, sy, sz
        tex[i, 0] = bw * vertices[i0, 6] + bu * vertices[i1, 6] + bv * vertices[i2, 6]
        tex[i, 1] = bw * vertices[i0, 7] + bu * vertices[i1, 7] + bv * vertices[i2, 7]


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
                         face_offset)[8]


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
def store_hits_kernel(g, p, tfar, hu, hv, a, geom, prim, t, u, v):  # pragma: no cover
    """Embree's float32 answers for rays a.. into the batch's arrays; misses get
    prim -1, t inf, u = v = 0 (Embree leaves tfar at tmax and u, v undefined)."""
    for j in range(g.shape[0]):
        i = a + j
        geom[i] = g[j]
        if g[j] >= 0:
            prim[i] = p[j]
            t[i] = tfar[j]
            u[i] = hu[j]
            v[i] = hv[j]
        else:
            prim[i] = -1
            t[i] = np.inf
            u[i] = 0.0
            v[i] = 0.0
