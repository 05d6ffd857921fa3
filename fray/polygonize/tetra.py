"""Marching tetrahedra on the octree's leaf cubes: the paper's 6 simplexes per cube.

Every cube is split along its diagonal from corner 0 to corner 7 (the Kuhn
split), so two neighbouring cubes cut their shared face along the same
diagonal and the surface has no cracks.  Every tetrahedron edge joins two
lattice corners a <= b with b - a in {0, 1}^3, so `key(a) * 8 + code(b - a)`
names the edge globally: a surface vertex is made once per edge, however many
cells share it.  All the work is NumPy over arrays of cells plus batched calls
of the numba point interpreter (corner values, root refinement, gradients).
"""

from __future__ import annotations

from itertools import permutations

import numpy as np

from fray.expr.kernels import eval_points

from .kernels import count_triangles, fill_triangles
from .octree import _OFFSETS, Level

__all__ = ["TETRAHEDRA", "march", "refine_roots"]

# The six tetrahedra (corner codes, bit 0 = x, 1 = y, 2 = z), monotone paths 0 -> 7.
TETRAHEDRA = np.array([(0, 1 << a, (1 << a) | (1 << b), 7)
                       for a, b, _ in permutations(range(3))], dtype=np.int64)
_TET_EDGES = np.array([(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)], dtype=np.int64)


def _case_table():
    """For each inside-mask of a tetrahedron's 4 corners: up to 2 triangles of edge numbers."""
    edge_of = {tuple(e): i for i, e in enumerate(_TET_EDGES.tolist())}

    def e(a, b):
        return edge_of[(min(a, b), max(a, b))]

    table = np.full((16, 2, 3), -1, dtype=np.int64)
    for mask in range(1, 15):
        ins = [v for v in range(4) if mask >> v & 1]
        out = [v for v in range(4) if not mask >> v & 1]
        if len(ins) in (1, 3):
            lone, rest = (ins[0], out) if len(ins) == 1 else (out[0], ins)
            table[mask, 0] = [e(lone, r) for r in rest]
        else:  # a quad around the 4 crossing edges, in cyclic order
            (s0, s1), (t0, t1) = ins, out
            q = [e(s0, t0), e(s0, t1), e(s1, t1), e(s1, t0)]
            table[mask, 0] = [q[0], q[1], q[2]]
            table[mask, 1] = [q[0], q[2], q[3]]
    return table


_CASES = _case_table()


def refine_roots(tape, p0, p1, f0, f1, iters=8):
    """Points on segments p0 (F < 0) -> p1 (F >= 0) where F = 0: Illinois false position.

    Every step is one batched evaluation of all segments; a non-finite value
    falls back to bisection for that segment.
    """
    ta = np.zeros(len(p0))
    tb = np.ones(len(p0))
    fa, fb = f0.astype(np.float64).copy(), f1.astype(np.float64).copy()
    fb = np.where(np.isfinite(fb), fb, np.nan)
    last = np.zeros(len(p0), dtype=np.int8)  # which end was kept last step (+1 a, -1 b)
    d = p1 - p0

    def guess():
        with np.errstate(invalid="ignore", divide="ignore"):
            t = (ta * fb - tb * fa) / (fb - fa)
        ok = np.isfinite(t) & (t >= ta) & (t <= tb)
        return np.where(ok, t, 0.5 * (ta + tb))

    for _ in range(iters):
        t = guess()
        ft = eval_points(tape, (p0 + t[:, None] * d).T)[0]
        inside = ft < 0
        keep_a = ~inside  # the new point replaces b, a is kept
        ta = np.where(inside, t, ta)
        fa = np.where(inside, ft, fa)
        tb = np.where(inside, tb, t)
        fb = np.where(inside, fb, np.where(np.isfinite(ft), ft, np.nan))
        # Illinois: an end kept twice in a row has its value halved, so the bracket shrinks
        fa = np.where(keep_a & (last == 1), 0.5 * fa, fa)
        fb = np.where(inside & (last == -1), 0.5 * fb, fb)
        last = np.where(keep_a, 1, -1).astype(np.int8)
    return p0 + guess()[:, None] * d


def march(tape, leaves: Level, iters=8):
    """Triangles of F = 0 in the leaf cubes: (vertices (n, 3), faces (m, 3) int64).

    Faces wind counter-clockwise seen from outside (F > 0).
    """
    if leaves.count == 0:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    side = 2 ** leaves.n + 1  # lattice corners per axis
    corner_idx = (leaves.idx[:, None, :] + _OFFSETS[None, :, :])  # (m, 8, 3)
    ckey = (corner_idx[..., 0] * side + corner_idx[..., 1]) * side + corner_idx[..., 2]
    ukeys, inv = np.unique(ckey.ravel(), return_inverse=True)
    inv = inv.reshape(-1, 8).astype(np.int64)
    ucorner = np.stack([ukeys // (side * side), (ukeys // side) % side, ukeys % side], -1)
    upos = leaves.origin + ucorner * leaves.h
    uval = eval_points(tape, upos.T)[0]
    uin = uval < 0  # NaN counts as outside

    ntri = (_CASES[:, :, 0] >= 0).sum(axis=1)
    per_cell = count_triangles(inv, uin, TETRAHEDRA, ntri)
    offsets = np.concatenate([[0], np.cumsum(per_cell)])
    nf = int(offsets[-1])
    if nf == 0:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    ekey = np.empty((nf, 3), dtype=np.int64)
    ends = np.empty((nf, 3, 2), dtype=np.int64)
    fill_triangles(inv, uin, ukeys, upos, TETRAHEDRA, _TET_EDGES, _CASES, offsets, ekey, ends)
    uedge, first, vid = np.unique(ekey.ravel(), return_index=True, return_inverse=True)
    a, b = ends.reshape(-1, 2)[first].T
    verts = refine_roots(tape, upos[a], upos[b], uval[a], uval[b], iters)
    return verts, vid.reshape(-1, 3)
