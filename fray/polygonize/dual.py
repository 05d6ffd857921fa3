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
from .leaf_kernels import dual_faces, newton_project, solve_qef
from .octree import Level

__all__ = ["dual_contour", "REL_SINGULAR"]

REL_SINGULAR = 0.1  # singular values below this fraction of the largest count as zero


def _unit(g):
    n = np.linalg.norm(g, axis=1)
    return g / np.where(n > 0, n, 1.0)[:, None]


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
    newton_project(tape, gtape, verts, lo, leaves.h)

    tris = dual_faces(x.edge, x.cell, x.local, CUBE_EDGES, x.low_inside, len(x.first), verts)
    if (tris < 0).any():  # an edge at the root cube's rim: drop it and unused cells
        tris = tris[(tris >= 0).all(axis=1)]
        used = np.zeros(leaves.count, dtype=bool)
        used[tris.ravel()] = True
        return verts[used], (np.cumsum(used) - 1)[tris]
    return verts, tris
