"""The paper's lazy octree (section 3.5): an infinite tree, developed by need and memoised.

`mkocct` is a generator that never terminates: each `next()` develops one more
level, keeping only the cells whose interval enclosure of F contains 0, so a
thin plate between a cell's corners is still found.  `branch(oc, n)` is the
paper's memoising accessor (a level, once developed, is kept), and
`consume(oc, depth)` takes the cells at the depth limit, where the caller
splits them into tetrahedra.  The paper recurses per cube; here a level is
developed as one batch (one call of the numba interval interpreter for all of
its cells), which is the same tree, consumed breadth first.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fray.expr.kernels import eval_intervals, eval_points

from .octree_kernels import children_may_cross

__all__ = ["Level", "Octree", "mkocct", "branch", "consume", "PolygonizeError",
           "MAX_DEPTH", "BYTES_PER_LEAF"]

# Corner keys (2^D + 1)^3 * 8 must fit an int64.
MAX_DEPTH = 19
# Measured peak bytes of the leaf stage (corners, six tetrahedra, edges) per leaf cell.
BYTES_PER_LEAF = 3000
_OFFSETS = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=np.int64)


class PolygonizeError(ValueError):
    """A polygonization the user asked for cannot be done (too deep, no field)."""


@dataclass(frozen=True)
class Level:
    """The cells of one depth that may hold the surface: integer indices on a 2^n grid."""

    n: int
    idx: np.ndarray  # (m, 3) int64
    origin: np.ndarray  # (3,) the root cube's low corner
    h: float  # the cell side at this depth

    @property
    def count(self) -> int:
        return len(self.idx)

    def corners(self) -> np.ndarray:
        """Low corners of the cells, (m, 3)."""
        return self.origin + self.idx * self.h


def _may_cross(tape, level_lo, h, prune) -> np.ndarray:
    """Which cells may hold F = 0: by interval enclosure, or (to compare) by corner signs."""
    if len(level_lo) == 0:
        return np.zeros(0, dtype=bool)
    if prune == "intervals":
        lo, hi = eval_intervals(tape, level_lo.T, (level_lo + h).T)
        lo, hi = lo[0], hi[0]
        # NaN bounds: undefined somewhere in the cell, keep it (the leaves decide)
        return ~((lo > 0) | (hi < 0))
    if prune == "corners":
        pts = (level_lo[:, None, :] + h * _OFFSETS[None, :, :]).reshape(-1, 3)
        inside = (eval_points(tape, pts.T)[0] < 0).reshape(-1, 8)
        return inside.any(axis=1) & ~inside.all(axis=1)
    raise ValueError(f"prune must be 'intervals' or 'corners', got {prune!r}")


def mkocct(tape, origin, side, prune="intervals", start=0):
    """The infinite octree over the cube [origin, origin + side]: yields Level 0, 1, 2, ...

    Level `start` is the full 2^start grid (the paper's "few initial subdivisions");
    every later level holds the 8 children of each surviving cell of the one before.
    """
    origin = np.asarray(origin, dtype=np.float64)
    g = np.arange(2 ** start)
    idx = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3).astype(np.int64)
    n = start
    h = side / 2 ** n
    idx = idx[_may_cross(tape, origin + idx * h, h, prune)]
    while True:
        yield Level(n, idx, origin, h)
        n += 1
        h = side / 2 ** n
        if prune == "intervals":  # the same test, fused with making the children
            idx = children_may_cross(tape, origin, h, idx)
        else:
            idx = (2 * idx[:, None, :] + _OFFSETS[None, :, :]).reshape(-1, 3)
            idx = idx[_may_cross(tape, origin + idx * h, h, prune)]


class Octree:
    """A lazily developed octree: the generator and the levels it has produced so far."""

    def __init__(self, tape, origin, side, prune="intervals", start=0):
        self.tape = tape
        self.origin = np.asarray(origin, dtype=np.float64)
        self.side = float(side)
        self.start = start
        self._gen = mkocct(tape, origin, side, prune, start)
        self.levels: list[Level] = []

    def developed(self) -> int:
        """The deepest level developed so far (start - 1 if none)."""
        return self.start + len(self.levels) - 1


def branch(oc: Octree, n: int) -> Level:
    """Level `n` of the tree, developing the levels up to it on first use (memoised)."""
    if n < oc.start:
        raise ValueError(f"the octree starts at depth {oc.start}, asked for {n}")
    while oc.developed() < n:
        oc.levels.append(next(oc._gen))
    return oc.levels[n - oc.start]


def estimate_bytes(level: Level, depth: int) -> int:
    """Memory of the leaf stage at `depth`, from a level's count: a surface's cells grow 4x."""
    return int(level.count * 4.0 ** (depth - level.n) * BYTES_PER_LEAF)


def consume(oc: Octree, depth: int, max_bytes: float | None = None, progress=None,
            leaf_depth: int | None = None) -> Level:
    """The cells at the depth limit, developing by need; refuses a depth that would not fit.

    `progress(level)` is called after each level is developed.  `leaf_depth`
    (default `depth`) is where the leaf stage will work, for the estimate: the
    cubes and dual methods consume one level less and split those cells themselves.
    """
    if not 0 <= depth <= MAX_DEPTH:
        raise PolygonizeError(f"depth must be in 0..{MAX_DEPTH}, got {depth}")
    depth = max(depth, oc.start)
    leaf_depth = depth if leaf_depth is None else leaf_depth
    for n in range(oc.start, depth + 1):
        level = branch(oc, n)
        if progress is not None:
            progress(level)
        if max_bytes is not None and n < leaf_depth:
            # the next level's interval pass holds 8 children per cell; the leaves much more
            need = max(estimate_bytes(level, leaf_depth), level.count * 8 * 200)
            if need > max_bytes:
                raise PolygonizeError(
                    f"depth {leaf_depth} would need about {need / 2**30:.1f} GiB (level {n} has "
                    f"{level.count} cells near the surface, ~4x more per level, "
                    f"~{BYTES_PER_LEAF} bytes per leaf) and the limit is "
                    f"{max_bytes / 2**30:.1f} GiB; use a smaller depth")
        if level.count == 0:  # no surface: every deeper level is empty too
            return Level(depth, level.idx, level.origin, oc.side / 2 ** depth)
    return branch(oc, depth)
