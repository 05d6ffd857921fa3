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

from .kernels import count_triangles, dedupe, fill_triangles
from .kernels import refine_roots as _refine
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


def refine_roots(tape, p0, p1, f0, f1, iters=8, tol=0.0):
    """Points on segments p0 (F < 0) -> p1 (F >= 0) where F = 0 (Illinois false position);
    `tol` > 0 lets a batch stop before `iters` steps (see kernels.refine_roots)."""
    out = np.empty_like(p0)
    _refine(tape.code, tape.consts, tape.nregs, int(tape.outs[0]),
            np.ascontiguousarray(p0), np.ascontiguousarray(p1), f0, f1, iters, float(tol), out)
    return out


def march(tape, leaves: Level, iters=8):
    """Triangles of F = 0 in the leaf cubes: (vertices (n, 3), faces (m, 3) int64).

    Faces wind counter-clockwise seen from outside (F > 0).
    """
    if leaves.count == 0:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    side = 2 ** leaves.n + 1  # lattice corners per axis
    corner_idx = (leaves.idx[:, None, :] + _OFFSETS[None, :, :])  # (m, 8, 3)
    ckey = (corner_idx[..., 0] * side + corner_idx[..., 1]) * side + corner_idx[..., 2]
    ukeys, inv, _ = dedupe(ckey.ravel())
    inv = inv.reshape(-1, 8)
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
    _, vid, first = dedupe(ekey.ravel())
    a, b = ends.reshape(-1, 2)[first].T
    verts = refine_roots(tape, upos[a], upos[b], uval[a], uval[b], iters)
    return verts, vid.reshape(-1, 3)
