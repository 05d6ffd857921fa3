"""numba kernels of the polygonizer: tetrahedra to triangles, key dedupe, edge roots.

Two passes over the cells (count, then fill at prefix-sum offsets) so the
cells run in parallel and the output is allocated once.
"""

import math

import numba
import numpy as np

from fray.expr.kernels import CHUNK, run_points

_GOLDEN = np.int64(-7046029254386353131)  # 0x9E3779B97F4A7C15 as a signed 64-bit int


@numba.njit(cache=True, inline="always")
def _tet_mask(inv, uin, tets, c, t):
    m = 0
    for v in range(4):
        if uin[inv[c, tets[t, v]]]:
            m |= 1 << v
    return m


@numba.njit(cache=True, parallel=True)
def count_triangles(inv, uin, tets, ntri):
    """Triangles per cell: `ntri[mask]` summed over the cell's six tetrahedra."""
    m = inv.shape[0]
    out = np.zeros(m, dtype=np.int64)
    for c in numba.prange(m):
        s = 0
        for t in range(6):
            s += ntri[_tet_mask(inv, uin, tets, c, t)]
        out[c] = s
    return out


@numba.njit(cache=True, parallel=True)
def fill_triangles(inv, uin, ukeys, upos, tets, edges, cases, offsets, ekey, ends):
    """Per triangle corner: the global edge key and the edge's (inside, outside) corner ids.

    Faces are oriented by the edge midpoints (a triangle that is never
    degenerate): their normal points from the inside corners to the outside ones.
    """
    m = inv.shape[0]
    for c in numba.prange(m):
        k = offsets[c]
        if offsets[c + 1] == k:
            continue
        cin = np.empty(3)
        cout = np.empty(3)
        mid = np.empty((3, 3))
        for t in range(6):
            mask = _tet_mask(inv, uin, tets, c, t)
            if mask == 0 or mask == 15:
                continue
            cin[:] = 0.0
            cout[:] = 0.0
            nin = 0
            for v in range(4):
                g = inv[c, tets[t, v]]
                if uin[g]:
                    nin += 1
                    for a in range(3):
                        cin[a] += upos[g, a]
                else:
                    for a in range(3):
                        cout[a] += upos[g, a]
            for a in range(3):
                cin[a] /= nin
                cout[a] /= 4 - nin
            for j in range(2):
                if cases[mask, j, 0] < 0:
                    break
                for q in range(3):
                    e = cases[mask, j, q]
                    la, lb = tets[t, edges[e, 0]], tets[t, edges[e, 1]]
                    ga, gb = inv[c, la], inv[c, lb]
                    ekey[k, q] = ukeys[ga] * 8 + (la ^ lb)
                    if uin[ga]:
                        ends[k, q, 0], ends[k, q, 1] = ga, gb
                    else:
                        ends[k, q, 0], ends[k, q, 1] = gb, ga
                    for a in range(3):
                        mid[q, a] = 0.5 * (upos[ga, a] + upos[gb, a])
                ux, uy, uz = mid[1, 0] - mid[0, 0], mid[1, 1] - mid[0, 1], mid[1, 2] - mid[0, 2]
                vx, vy, vz = mid[2, 0] - mid[0, 0], mid[2, 1] - mid[0, 1], mid[2, 2] - mid[0, 2]
                nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
                d = (nx * (cout[0] - cin[0]) + ny * (cout[1] - cin[1])
                     + nz * (cout[2] - cin[2]))
                if d < 0:  # swap corners 1 and 2
                    ekey[k, 1], ekey[k, 2] = ekey[k, 2], ekey[k, 1]
                    ends[k, 1, 0], ends[k, 2, 0] = ends[k, 2, 0], ends[k, 1, 0]
                    ends[k, 1, 1], ends[k, 2, 1] = ends[k, 2, 1], ends[k, 1, 1]
                k += 1


@numba.njit(cache=True, inline="always")
def _slot_of(slot, k):
    """The slot holding key k, or the empty one where it goes (linear probing)."""
    mask = slot.shape[0] - 1
    h = k * _GOLDEN  # wraps: a multiplicative hash
    h = (h ^ (h >> 29)) & mask
    while slot[h, 1] >= 0 and slot[h, 0] != k:
        h = (h + 1) & mask
    return h


@numba.njit(cache=True)
def dedupe(keys, expect=0):
    """(unique keys in first-seen order, index of each key among them, first position of each):
    an open-addressing hash, O(n), where np.unique sorts.  `expect` (if > 0) guesses the
    number of unique keys: a table sized for it (grown by need) touches less memory."""
    n = keys.shape[0]
    size = 16
    while size < 2 * (expect if expect > 0 else n):
        size *= 2
    slot = np.full((size, 2), -1, dtype=np.int64)  # (key, id): one cache line per probe
    inv = np.empty(n, dtype=np.int64)
    first = np.empty(n, dtype=np.int64)
    m = 0
    for i in range(n):
        k = keys[i]
        h = _slot_of(slot, k)
        if slot[h, 1] >= 0:
            inv[i] = slot[h, 1]
            continue
        slot[h, 0] = k
        slot[h, 1] = m
        first[m] = i
        inv[i] = m
        m += 1
        if 2 * m > slot.shape[0]:  # half full: double the table
            slot = np.full((2 * slot.shape[0], 2), -1, dtype=np.int64)
            for j in range(m):
                g = _slot_of(slot, keys[first[j]])
                slot[g, 0] = keys[first[j]]
                slot[g, 1] = j
    first = first[:m].copy()
    return keys[first], inv, first


@numba.njit(cache=True, parallel=True, error_model="numpy")
def refine_roots(code, consts, nregs, out_reg, p0, p1, f0, f1, iters, tol, out):
    """Illinois false position on segments p0 (F < 0) -> p1, fused with the tape interpreter.

    A chunk of segments steps together, each step one run of the tape; a
    non-finite guess or value falls back to bisection for that segment.  With
    tol > 0 a chunk stops early once every |F| <= tol (|f0| + |f1|) (then the
    last guess is about tol of the segment from the root).
    """
    n = p0.shape[0]
    nchunks = (n + CHUNK - 1) // CHUNK
    for ci in numba.prange(nchunks):
        s = ci * CHUNK
        m = min(CHUNK, n - s)
        regs = np.empty((nregs, CHUNK))
        buf = np.empty((3, CHUNK))
        ta = np.zeros(CHUNK)
        tb = np.ones(CHUNK)
        fa = np.empty(CHUNK)
        fb = np.empty(CHUNK)
        tt = np.empty(CHUNK)
        last = np.zeros(CHUNK, dtype=np.int8)
        for k in range(m):
            fa[k] = f0[s + k]
            fb[k] = f1[s + k] if math.isfinite(f1[s + k]) else np.nan
        stop = iters
        for it in range(iters + 1):
            for k in range(m):
                t = (ta[k] * fb[k] - tb[k] * fa[k]) / (fb[k] - fa[k])
                if not (t >= ta[k] and t <= tb[k]):  # also NaN
                    t = 0.5 * (ta[k] + tb[k])
                tt[k] = t
                for a in range(3):
                    buf[a, k] = p0[s + k, a] + t * (p1[s + k, a] - p0[s + k, a])
            if it == stop:
                break
            run_points(code, consts, regs, buf, m)
            done = tol > 0
            for k in range(m):
                ft = regs[out_reg, k]
                if done and not abs(ft) <= tol * (abs(f0[s + k]) + abs(f1[s + k])):
                    done = False
                if ft < 0:  # the new point replaces a
                    ta[k] = tt[k]
                    fa[k] = ft
                    if last[k] == -1:
                        fb[k] *= 0.5  # b kept twice: Illinois
                    last[k] = -1
                else:
                    tb[k] = tt[k]
                    fb[k] = ft if math.isfinite(ft) else np.nan
                    if last[k] == 1:
                        fa[k] *= 0.5
                    last[k] = 1
            if done:  # one more guess from the brackets, as after the last step
                stop = it + 1
        for k in range(m):
            for a in range(3):
                out[s + k, a] = buf[a, k]
