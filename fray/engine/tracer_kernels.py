"""numba kernels behind `tracer.py`: merging the exact shapes' closest hits into the
meshes', chunk by chunk, on the thread that traced the chunk (`tracer.closest_hit`)."""

from numba import njit

__all__ = ["lower_kernel", "merge_quadrics_kernel"]


@njit(cache=True, nogil=True)
def lower_kernel(a, b, tmax, tq):  # pragma: no cover
    """tmax[i] = min(tmax[i], tq[i]) for rays a..b: meshes are traced only up to the
    nearest exact shape."""
    for i in range(a, b):
        if tq[i] < tmax[i]:
            tmax[i] = tq[i]


@njit(cache=True, nogil=True)
def merge_quadrics_kernel(a, b, geom, mesh_object, has_quadrics, tq, prim, nq,
                          quadric_object, origins, dirs, offset_scale, scale, t, obj,
                          offset, position, lift, normal, geo, uv):  # pragma: no cover
    """For rays a..b: the object of each mesh hit (-1: a miss), then where an exact shape
    is nearer (prim >= 0 and not t <= tq) its hit instead: t, object, position = lift =
    o + tq d, both normals, uv 0 and a spawn offset of offset_scale (max |p| + scale)."""
    for i in range(a, b):
        g = geom[i]
        obj[i] = mesh_object[g] if g >= 0 else -1
        if not has_quadrics:
            continue
        k = prim[i]
        if k < 0 or t[i] <= tq[i]:
            continue
        s = tq[i]
        t[i] = s
        obj[i] = quadric_object[k]
        m = 0.0
        for c in range(3):
            p = origins[i, c] + s * dirs[i, c]
            position[i, c] = p
            lift[i, c] = p
            m = max(m, abs(p))
            normal[i, c] = nq[i, c]
            geo[i, c] = nq[i, c]
        offset[i] = offset_scale * (m + scale)
        uv[i, 0] = 0.0
        uv[i, 1] = 0.0
