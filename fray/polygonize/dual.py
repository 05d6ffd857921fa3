"""Dual contouring (Ju et al. 2002) on the octree's leaves: one vertex per cell, sharp CSG edges.

The leaves are all at the depth limit (the uniform grid restricted to the
surface band), so the dual mesh needs no octree stitching: every crossing
edge has its four cells among the leaves (each of them holds a sign change,
so interval pruning never drops it) and gives a quad of their vertices.  A
cell's vertex minimises the squared distances to the tangent planes at its
crossings (roots refined on the field, exact gradients), solved from the
mass point with truncated singular values and clamped to the cell; then it
takes two Newton steps onto F = 0 along the gradient (within the cell), so
smooth parts are as exact as marching cubes, also where a coarse cell's
planes disagree enough to count as an edge, while a true edge or corner
vertex, where F is already 0, does not move.

Guarantees: the mesh is closed (every edge is in an even number of faces)
and consistently oriented; it is manifold except where a cell face has all
four of its edges crossing (two sheets through one cell: the shared edge of
the two cells is then in four faces), which standard dual contouring cannot
avoid.  Faces may fold where a clamped vertex sits outside its planes.
"""

from __future__ import annotations

import numpy as np

from fray.expr.kernels import eval_points

from .cubes import CUBE_EDGES, crossings
from .leaf_kernels import solve_qef
from .octree import Level

__all__ = ["dual_contour", "REL_SINGULAR"]

REL_SINGULAR = 0.1  # singular values below this fraction of the largest count as zero
_EDGE_AXIS = np.repeat(np.arange(3), 4)  # CUBE_EDGES: 4 x edges, 4 y, 4 z


def _unit(g):
    n = np.linalg.norm(g, axis=1)
    return g / np.where(n > 0, n, 1.0)[:, None]


def _project(tape, gtape, p, lo, h, steps=2):
    """Newton steps p -= F grad / |grad|^2, kept inside their cells."""
    for _ in range(steps):
        f = eval_points(tape, p.T)[0]
        g = eval_points(gtape, p.T).T
        g2 = (g * g).sum(axis=1)
        ok = np.isfinite(f) & (g2 > 1e-300)
        p = p - np.where(ok, f / np.where(ok, g2, 1.0), 0.0)[:, None] * g
        p = np.clip(p, lo, lo + h)
    return p


def dual_contour(tape, gtape, parents: Level, iters=8):
    """(vertices (n, 3), faces (m, 3) int64) of F = 0 in the children of `parents`, wound
    counter-clockwise seen from outside: a vertex per leaf (a child whose corners change
    sign), two triangles per crossing edge."""
    x = crossings(tape, parents, iters)
    leaves = x.leaves
    if len(x.first) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    normals = _unit(eval_points(gtape, x.roots.T).T)
    lo = leaves.origin + leaves.idx * leaves.h
    verts = np.empty((leaves.count, 3))
    solve_qef(x.offsets, x.edge, x.roots, normals, lo, leaves.h, REL_SINGULAR, verts)
    verts = _project(tape, gtape, verts, lo, leaves.h)

    # the 4 cells around each crossing edge, counter-clockwise about its axis
    low = CUBE_EDGES[x.local, 0]
    ax = _EDGE_AXIS[x.local]
    u = (low >> (ax + 1) % 3) & 1
    v = (low >> (ax + 2) % 3) & 1
    slot = np.array([[0, 3], [1, 2]])[u, v]  # (0,0) (1,0) (1,1) (0,1) around +axis
    q = np.full((len(x.first), 4), -1, dtype=np.int64)
    q[x.edge, slot] = x.cell
    complete = (q >= 0).all(axis=1)  # all of them but at the root cube's rim
    q = q[complete]
    out = ~x.low_inside[complete]  # the normal points down the axis: reverse the quad
    q[out] = q[out][:, ::-1]
    # split each quad along its shorter diagonal
    d02 = np.linalg.norm(verts[q[:, 0]] - verts[q[:, 2]], axis=1)
    d13 = np.linalg.norm(verts[q[:, 1]] - verts[q[:, 3]], axis=1)
    a = d02 <= d13
    tris = np.concatenate([
        np.where(a[:, None], q[:, [0, 1, 2]], q[:, [1, 2, 3]]),
        np.where(a[:, None], q[:, [0, 2, 3]], q[:, [1, 3, 0]])])
    # keep the cells the quads use (all of them but at the rim), renumbered
    used = np.zeros(leaves.count, dtype=bool)
    used[tris.ravel()] = True
    renum = np.cumsum(used) - 1
    return verts[used], renum[tris]
