"""Polygons and particles from implicit fields: the paper's lazy octree and its plans (3.5).

`polygonize(field, depth)` develops the lazy octree (`octree`), pruned by
interval arithmetic, to the depth limit and polygonizes the leaf cubes: the
paper's six tetrahedra each (`tetra`, the default), marching cubes with a
derived, face-consistent case table (`cubes`: a third of the triangles, the
fastest), or dual contouring (`dual`: one QEF vertex per cell, sharp CSG
edges kept).  Vertex normals are the field's exact gradient.  `particles`
spreads points evenly over F = 0 (Witkin and Heckbert).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fray.expr import Expr, compile_tape, gradient
from fray.expr.kernels import eval_points

from .cubes import march_cubes
from .dual import dual_contour
from .octree import MAX_DEPTH, Level, Octree, PolygonizeError, branch, consume, mkocct
from .tetra import march

__all__ = ["Polygons", "polygonize", "polygonize_tapes", "field_expr", "root_cube", "depth_for",
           "PolygonizeError", "Octree", "Level", "mkocct", "branch", "consume", "MAX_DEPTH",
           "DEFAULT_MAX_BYTES"]

DEFAULT_MAX_BYTES = 8 * 2**30
METHODS = ("tetra", "cubes", "dual")


@dataclass(frozen=True, eq=False)
class Polygons:
    """A triangle mesh that may be empty (a field with no surface in its box).

    `cells` counts the interval-evaluated cells of every level.
    """

    vertices: np.ndarray  # (n, 3)
    faces: np.ndarray  # (m, 3) int64, counter-clockwise seen from outside
    normals: np.ndarray  # (n, 3) unit
    depth: int
    cells: int
    message: str = ""

    @property
    def is_empty(self) -> bool:
        return len(self.faces) == 0

    def mesh(self, name=None):
        """As a fray.Mesh (which cannot be empty)."""
        from fray.geometry.mesh import Mesh

        if self.is_empty:
            raise PolygonizeError(self.message or "the mesh is empty")
        return Mesh(self.vertices, self.faces.astype(np.int32), self.normals, name=name)


def field_expr(field):
    """(traced expression, bounds or None, name) of a Field, a function or an Expr."""
    if isinstance(field, Expr):
        return field, None, "F"
    from fray.fields import as_field

    f = as_field(field)
    return f.expr, f.bounds, f.name


def root_cube(bounds, depth):
    """A cube around `bounds` with two leaf cells of margin, so closed surfaces stay closed."""
    lo, hi = (np.asarray(b, dtype=np.float64) for b in bounds)
    ext = float((hi - lo).max())
    side = ext * (1.0 + 4.0 / 2 ** depth) + 1e-12 * (1.0 + np.abs(lo).max())
    return 0.5 * (lo + hi) - 0.5 * side, side


def depth_for(resolution: int) -> int:
    """The depth whose leaf grid has at least `resolution` cells along the cube's side."""
    return max(0, math.ceil(math.log2(max(1, resolution))))


def _normals(gtape, verts, faces):
    g = eval_points(gtape, verts.T).T
    length = np.linalg.norm(g, axis=1)
    bad = ~(length > 1e-300) | ~np.isfinite(length)
    if bad.any():  # a singular gradient (a CSG crease's corner): area-weighted face normals
        v = verts[faces]
        fn = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
        acc = np.zeros_like(verts)
        for k in range(3):
            np.add.at(acc, faces[:, k], fn)
        g[bad] = acc[bad]
        g[bad & ~(np.linalg.norm(g, axis=1) > 0)] = (0.0, 0.0, 1.0)
        length = np.linalg.norm(g, axis=1)
    return g / length[:, None]


def polygonize(field, depth=None, resolution=None, bounds=None, method="tetra",
               prune="intervals", start=2, max_bytes=DEFAULT_MAX_BYTES, iters=8,
               progress=None) -> Polygons:
    """Triangles of F = 0 from the lazy octree at `depth` (or the depth giving `resolution`).

    `method` is "tetra", "cubes" or "dual" (see the module).  `bounds`
    defaults to the field's own, else one derived by interval arithmetic.
    `prune="corners"` prunes by corner signs instead of intervals (loses
    features between corners; for comparison).  `iters` root-finding steps
    per edge (cubes and dual stop a batch early once it has converged).
    `progress(level)` is called per developed level.
    """
    if (depth is None) == (resolution is None):
        raise PolygonizeError("give exactly one of depth and resolution")
    if depth is None:
        depth = depth_for(resolution)
    if not 0 <= depth <= MAX_DEPTH:
        raise PolygonizeError(f"depth must be in 0..{MAX_DEPTH}, got {depth}")
    expr, own_bounds, name = field_expr(field)
    if bounds is None:
        bounds = own_bounds
    if bounds is None:
        from fray.fields import derive_bounds

        bounds = derive_bounds(expr, name=name)
    return polygonize_tapes(compile_tape([expr]), compile_tape(gradient(expr)), bounds, depth,
                            method, prune, start, max_bytes, iters, progress, name)


def polygonize_tapes(tape, gtape, bounds, depth, method="tetra", prune="intervals", start=2,
                     max_bytes=DEFAULT_MAX_BYTES, iters=8, progress=None, name="F") -> Polygons:
    """`polygonize` of compiled value and gradient tapes (what a built scene holds)."""
    if method not in METHODS:
        raise PolygonizeError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    origin, side = root_cube(bounds, depth)
    if method == "tetra":
        oc = Octree(tape, origin, side, prune, min(start, depth))
        leaves = consume(oc, depth, max_bytes, progress)
        cells = 8 ** oc.start + 8 * sum(lv.count for lv in oc.levels[:-1])
        verts, faces = march(tape, leaves, iters)
    else:  # the last level is split by corner signs, in the leaf stage
        if depth < 1:
            raise PolygonizeError(f"method {method!r} needs depth >= 1, got {depth}")
        oc = Octree(tape, origin, side, prune, min(start, depth - 1))
        parents = consume(oc, depth - 1, max_bytes, progress, leaf_depth=depth)
        cells = 8 ** oc.start + 8 * sum(lv.count for lv in oc.levels)
        if method == "cubes":
            verts, faces = march_cubes(tape, parents, iters)
        else:
            verts, faces = dual_contour(tape, gtape, parents, iters)
        if progress is not None:
            progress(Level(depth, np.zeros((0, 3), np.int64), origin, side / 2**depth))
    if len(faces) == 0:
        lo, hi = origin, origin + side
        return Polygons(np.zeros((0, 3)), np.zeros((0, 3), np.int64), np.zeros((0, 3)),
                        depth, cells, f"field {name} has no surface F = 0 in the box "
                        f"[{lo.round(6).tolist()}, {hi.round(6).tolist()}] at depth {depth}")
    return Polygons(verts, faces, _normals(gtape, verts, faces), depth, cells)
