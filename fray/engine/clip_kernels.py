"""numba kernel: where each ray is inside an implicit object's box (the slab test), so the
marcher only walks the segment that can hold its surface, and the rays that cross the
box gathered for it in the same pass (a NumPy gather of (n, 3) rows costs ~18 ns a row,
more than the slab test)."""

import math

import numba

__all__ = ["clip_and_gather"]


@numba.njit(cache=True, nogil=True, _nrt=False)
def clip_and_gather(origins, dirs, rows, use_rows, lo, hi, tmax, t0, t1, o_out, d_out,
                    t0_out, t1_out, ray_out):
    """Slab test of each ray j of the batch against the box, within [0, tmax]: its part
    [t0[j], t1[j]] inside (none unless t1 > t0). Ray j is ray rows[j] of dirs with
    `use_rows`, else ray j; its origin is that row of `origins`, or row 0 where
    `origins` has one row (camera rays share the eye); tmax has one value per ray of
    the batch, or one for all. The rays that cross the box are copied to o_out, d_out,
    t0_out, t1_out, their batch index to ray_out: first those that start inside it
    (t0 = 0), then those that enter it, each in batch order. Returns (number starting
    inside, number crossing)."""
    n = t0.shape[0]
    shared = origins.shape[0] == 1
    one_tmax = tmax.shape[0] == 1
    inside = 0
    crossing = 0
    for j in range(n):
        i = rows[j] if use_rows else j
        oi = 0 if shared else i
        a = 0.0
        b = tmax[0] if one_tmax else tmax[j]
        for k in range(3):
            d = dirs[i, k]
            o = origins[oi, k]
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
        t0[j] = a
        t1[j] = b
        if b > a:
            crossing += 1
            if a <= 0.0:
                inside += 1
    first = 0  # next slot of a ray starting inside; entering rays follow them
    later = inside
    for j in range(n):
        if t1[j] > t0[j]:
            if t0[j] <= 0.0:
                s = first
                first += 1
            else:
                s = later
                later += 1
            i = rows[j] if use_rows else j
            oi = 0 if shared else i
            for k in range(3):
                o_out[s, k] = origins[oi, k]
                d_out[s, k] = dirs[i, k]
            t0_out[s] = t0[j]
            t1_out[s] = t1[j]
            ray_out[s] = j
    return inside, crossing
