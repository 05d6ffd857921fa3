"""numba kernel: where each ray is inside an implicit object's box (the slab test), so the
marcher only walks the segment that can hold its surface."""

import math

import numba

__all__ = ["clip_to_box"]


@numba.njit(cache=True, parallel=True)
def clip_to_box(origins, dirs, lo, hi, tmin, tmax, t0, t1):
    """Slab test: the part [t0, t1] of each ray inside the box, within [tmin, tmax]."""
    n = origins.shape[0]
    for i in numba.prange(n):
        a = tmin[i]
        b = tmax[i]
        for k in range(3):
            d = dirs[i, k]
            o = origins[i, k]
            if d != 0.0:
                inv = 1.0 / d
                ta = (lo[k] - o) * inv
                tb = (hi[k] - o) * inv
                if ta > tb:
                    ta, tb = tb, ta
                a = max(a, ta)
                b = min(b, tb)
            elif o < lo[k] or o > hi[k]:
                b = -math.inf
        t0[i] = a
        t1[i] = b
