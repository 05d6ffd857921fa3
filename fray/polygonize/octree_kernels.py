"""numba kernel of the octree's development: one level's children, interval-tested in place.

The children's boxes are made inside the kernel from their parents' indices
(no (8m, 3) arrays of corners), CHUNK // 8 parents per run of the interval
interpreter, and the kept children written parent by parent in child order:
the same cells, in the same order, as testing the children's array with
`eval_intervals`.
"""

import numba
import numpy as np

from fray.expr.kernels import CHUNK, run_intervals

_PER = CHUNK // 8


@numba.njit(cache=True, parallel=True, error_model="numpy")
def _test_children(code, consts, nregs, out_reg, origin, h, pidx, keep, count):
    p = pidx.shape[0]
    nchunks = (p + _PER - 1) // _PER
    for ci in numba.prange(nchunks):
        s = ci * _PER
        n = min(_PER, p - s)
        lo = np.zeros((nregs, CHUNK))
        hi = np.zeros((nregs, CHUNK))
        blo = np.empty((3, CHUNK))
        bhi = np.empty((3, CHUNK))
        for j in range(n):
            for o in range(8):
                k = 8 * j + o
                for a in range(3):
                    x = origin[a] + (2 * pidx[s + j, a] + (o >> a & 1)) * h
                    blo[a, k] = x
                    bhi[a, k] = x + h
        run_intervals(code, consts, lo, hi, blo, bhi, 8 * n)
        for j in range(n):
            c = 0
            for o in range(8):
                k = 8 * j + o
                # NaN bounds: undefined somewhere in the cell, keep it (the leaves decide)
                kk = not (lo[out_reg, k] > 0 or hi[out_reg, k] < 0)
                keep[s + j, o] = kk
                c += kk
            count[s + j] = c


@numba.njit(cache=True, parallel=True)
def _fill_children(pidx, keep, offsets, out):
    for j in numba.prange(pidx.shape[0]):
        k = offsets[j]
        for o in range(8):
            if keep[j, o]:
                for a in range(3):
                    out[k, a] = 2 * pidx[j, a] + (o >> a & 1)
                k += 1


def children_may_cross(tape, origin, h, pidx) -> np.ndarray:
    """The children (side h) of the cells `pidx` (m, 3) whose interval enclosure of F
    contains 0 (or is NaN), as lattice indices (k, 3), parent by parent in child order."""
    pidx = np.ascontiguousarray(pidx, dtype=np.int64)
    keep = np.empty((len(pidx), 8), dtype=np.bool_)
    count = np.empty(len(pidx), dtype=np.int64)
    _test_children(tape.code, tape.consts, tape.nregs, int(tape.outs[0]),
                   np.asarray(origin, dtype=np.float64), float(h), pidx, keep, count)
    offsets = np.zeros(len(pidx) + 1, dtype=np.int64)
    np.cumsum(count, out=offsets[1:])
    out = np.empty((int(offsets[-1]), 3), dtype=np.int64)
    _fill_children(pidx, keep, offsets, out)
    return out
