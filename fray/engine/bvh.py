"""Exact quadrics behind a numba BVH: `QuadricAccelerator`.

The primitives are rows of `quadric_layout` (world-space parameters, optional affine
transforms). The constructor validates them, computes their boxes, builds a binned-SAH
BVH (`bvh_kernels.build_kernel`, iterative, flat arrays) and stores the rows in the
tree's leaf order, so a leaf's primitives are adjacent in memory. Unbounded
primitives (planes) are kept after the tree's and tested for every ray.

Queries run nogil kernels over contiguous chunks of rays through a ``map(work, n)``
function: by default `MeshAccelerator.map`'s thread pool (an accelerator with no
meshes), so quadrics and triangles share one threading pattern. Each ray is traced on
its own, so results do not depend on the chunking.
"""

from __future__ import annotations

import numpy as np

from . import quadric_layout as ql
from .bvh_kernels import (
    BINS,
    BOX,
    CHILD,
    COUNT,
    NODE,
    build_kernel,
    closest_kernel,
    occluded_kernel,
)
from .quadric_kernels import bounds_kernel

__all__ = ["BVH", "QuadricAccelerator"]

# Boxes grow by this much of their scene's extent, so a slab test's rounding never
# drops a hit that lies exactly on a primitive's box.
_BOX_PAD = 1e-12
_NO_ROWS = np.zeros(0, np.int64)


def _build(rec, order, nodes, all_axes: bool = False, pending: int = 64) -> tuple[int, int]:
    """`build_kernel` with its stack and scratch: (nodes made, depth). The stack of
    ``pending`` nodes doubles whenever the tree needs more (deep, lopsided trees)."""
    work, wbox = np.empty((pending, 4), np.int64), np.empty((pending, 12))
    scratch = (np.empty((BINS, 12)), np.empty((BINS, 12)), np.empty((1, 12)),
               np.empty((2, 12)), np.empty(BINS, np.int64), np.empty(BINS, np.int64))
    state = np.zeros(3, np.int64)
    while not build_kernel(rec, order, nodes, work, wbox, *scratch, state, all_axes):
        work = np.concatenate([work, np.empty_like(work)])
        wbox = np.concatenate([wbox, np.empty_like(wbox)])
    return int(state[1]), int(state[2])


class BVH:
    """A binned-SAH BVH over axis-aligned boxes (lo, hi), both (n, 3) finite.

    ``order`` lists the boxes in leaf order; ``nodes`` (m, NODE) the tree (see
    `bvh_kernels`), with `boxes`, `child` and `count` as views; ``depth`` the longest
    root-leaf path, which sizes the traversal stacks. ``all_axes`` splits each node on
    the best of the three axes, not only its longest (`bvh_kernels.build_kernel`): a
    better tree where large flat boxes overlap every plane of the longest axis, for
    ~1.8x the build (1M spheres 0.58 -> 1.02 s CPU, measured)."""

    def __init__(self, lo, hi, all_axes: bool = False) -> None:
        lo = np.ascontiguousarray(lo, dtype=np.float64)
        hi = np.ascontiguousarray(hi, dtype=np.float64)
        if lo.shape != hi.shape or lo.ndim != 2 or lo.shape[1] != 3:
            raise ValueError(f"lo and hi must both be (n, 3), got {lo.shape}, {hi.shape}")
        if not (np.isfinite(lo).all() and np.isfinite(hi).all()) or (lo > hi).any():
            raise ValueError("boxes must be finite with lo <= hi")
        n = lo.shape[0]
        self.order = np.arange(n, dtype=np.int64)
        slots = max(1, 2 * n - 1)
        nodes = np.empty((slots, NODE))
        m, self.depth = _build(np.concatenate([lo, hi], axis=1), self.order, nodes,
                               bool(all_axes))
        self.nodes = nodes[:m]

    def stacks(self) -> tuple[np.ndarray, np.ndarray]:
        """Fresh traversal stacks (node, entry distance) for one kernel call at a time."""
        return np.empty(self.depth + 1, np.int64), np.empty(self.depth + 1)

    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])

    @property
    def boxes(self) -> np.ndarray:
        return self.nodes[:, BOX:BOX + 6]

    @property
    def child(self) -> np.ndarray:
        return self.nodes[:, CHILD].astype(np.int64)

    @property
    def count(self) -> np.ndarray:
        return self.nodes[:, COUNT].astype(np.int64)


def _rays(origins, directions, tmax):
    o = np.ascontiguousarray(origins, dtype=np.float64)
    d = np.ascontiguousarray(directions, dtype=np.float64)
    if o.ndim == 1:
        o = o[None, :]
    if d.ndim == 1:
        d = d[None, :]
    n = max(o.shape[0], d.shape[0])
    if o.shape[1:] != (3,) or d.shape[1:] != (3,) or {o.shape[0], d.shape[0]} - {1, n}:
        raise ValueError(f"origins and directions must be (n, 3), got {o.shape}, {d.shape}")
    o = np.ascontiguousarray(np.broadcast_to(o, (n, 3)))
    d = np.ascontiguousarray(np.broadcast_to(d, (n, 3)))
    tm = np.asarray(tmax, dtype=np.float64)
    if np.isnan(tm).any() or (tm < 0).any():
        raise ValueError("tmax must be >= 0 (and not NaN)")
    tm = np.ascontiguousarray(np.broadcast_to(tm, (n,)))
    return _read_only(o), _read_only(d), _read_only(tm)


def _read_only(a):
    """A read-only view of ``a``: the kernels then see one type whether ``_rays`` copied
    an input (writable) or kept a broadcast view of it (read-only); each mix of the two
    was a compile of its own (the test suite made three of `closest_kernel`, ~40 s each)."""
    if a.flags.writeable:
        a = a.view()
        a.flags.writeable = False
    return a


class QuadricAccelerator:
    """Closest-hit and occlusion queries against exact quadrics.

    ``prims`` is a float64 (n, ROW) array of `quadric_layout` rows; ``xforms`` an
    optional (m, 12) table of local -> world affine maps (row-major 3x4) that rows
    refer to by their XF column. ``map(work, n)`` runs ``work(a, b)`` over chunks
    covering range(n); by default an empty `MeshAccelerator`'s pool with ``threads``.
    Bad rows raise ValueError naming the primitive's index. ``all_axes``: see `BVH`.
    """

    def __init__(self, prims, xforms=None, threads: int | None = None, map=None,
                 all_axes: bool = False) -> None:
        prims = np.ascontiguousarray(prims, dtype=np.float64)
        if prims.ndim == 1 and prims.shape[0] == 0:
            prims = prims.reshape(0, ql.ROW)
        fwd = np.zeros((0, ql.XF_WIDTH)) if xforms is None else \
            np.ascontiguousarray(xforms, dtype=np.float64).reshape(-1, ql.XF_WIDTH)
        ql.validate(prims, fwd.shape[0])
        if not np.isfinite(fwd).all():
            raise ValueError("transforms must be finite")
        inv = np.zeros_like(fwd)
        if fwd.shape[0]:
            mats = np.zeros((fwd.shape[0], 4, 4))
            mats[:, :3, :] = fwd.reshape(-1, 3, 4)
            mats[:, 3, 3] = 1.0
            det = np.linalg.det(mats[:, :3, :3])
            bad = ~(np.abs(det) > 1e-300)
            if bad.any():
                raise ValueError(f"transform {int(np.argmax(bad))} is singular")
            inv = np.ascontiguousarray(np.linalg.inv(mats)[:, :3, :].reshape(-1, ql.XF_WIDTH))
        n = prims.shape[0]
        lo, hi = np.empty((n, 3)), np.empty((n, 3))
        if n:
            bounds_kernel(prims, fwd, lo, hi)
        bounded = np.isfinite(lo).all(axis=1) & np.isfinite(hi).all(axis=1)
        idx_b = np.flatnonzero(bounded)
        idx_u = np.flatnonzero(~bounded)
        if len(idx_b):
            self._lo, self._hi = lo[idx_b].min(axis=0), hi[idx_b].max(axis=0)
        else:
            self._lo = self._hi = np.zeros(3)
        pad = _BOX_PAD * (float(np.abs(self._hi - self._lo).max()) + float(
            np.abs(np.concatenate([self._lo, self._hi])).max()))
        if len(idx_u):
            lo, hi = lo[idx_b], hi[idx_b]
        lo -= pad
        hi += pad
        self._bvh = BVH(lo, hi, all_axes)
        del lo, hi
        order = self._bvh.order if not len(idx_u) else \
            np.concatenate([idx_b[self._bvh.order], idx_u])
        self._order = np.ascontiguousarray(order)
        self._prims = np.take(prims, self._order, axis=0)
        self._inv = inv
        self._fwd = fwd
        self._n_bvh = len(idx_b)
        if map is None:
            from .embree import MeshAccelerator  # its pool, without any meshes

            self._pool_owner = MeshAccelerator([], threads=threads)
            map = self._pool_owner.map
        self._map = map

    @property
    def n_prims(self) -> int:
        return int(self._prims.shape[0])

    @property
    def bvh(self) -> BVH:
        return self._bvh

    @property
    def tables(self) -> tuple:
        """(nodes, rows in leaf order, inverse affine table, n_bvh, leaf order): what a
        kernel tracing with `bvh_kernels.trace` itself needs (row i of the sorted rows
        is constructor row order[i]; rows from n_bvh on are unbounded)."""
        return self._bvh.nodes, self._prims, self._inv, self._n_bvh, self._order

    @property
    def xforms(self) -> np.ndarray:
        """The local -> world affine table the rows refer to (m, 12)."""
        return self._fwd

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) of the bounded primitives (planes excluded); zeros when none."""
        return self._lo.copy(), self._hi.copy()

    def intersect(self, origins, directions, tmax=np.inf):
        """Closest hits in (0, tmax]: (t (n,) inf on a miss, prim (n,) int64 index into
        the constructor's rows or -1, normal (n, 3) unit outward, zeros on a miss).

        ``t`` is in units of each direction's length; directions need not be unit."""
        t, prim, normal, work = self.closest_work(origins, directions, tmax)
        self._map(work, len(t))
        return t, prim, normal

    def closest_work(self, origins, directions, tmax=np.inf):
        """`intersect` as (t, prim, normal, work), where work(a, b) fills the entries of
        rays a..b: for a caller that runs it inside its own chunked pass
        (`tracer.closest_hit`, next to the mesh query of the same chunk)."""
        o, d, tm = _rays(origins, directions, tmax)
        n = o.shape[0]
        t = np.empty(n)
        prim = np.empty(n, np.int64)
        normal = np.empty((n, 3))
        b = self._bvh

        def work(a, e):
            closest_kernel(a, e, o, d, tm, b.nodes, self._prims, self._inv, self._order,
                           self._n_bvh, *b.stacks(), t, prim, normal)
        return t, prim, normal, work

    def occluded(self, origins, directions, tmax=np.inf, rows=None) -> np.ndarray:
        """True where any primitive lies on the ray within (0, tmax]. With ``rows``
        (indices into the rays and tmax), only those rays are traced; one answer per row."""
        o, d, tm = _rays(origins, directions, tmax)
        if rows is not None:
            rows = np.ascontiguousarray(rows, dtype=np.int64)
            if len(rows) == 0:
                return np.zeros(0, dtype=bool)
            if rows.min() < 0 or rows.max() >= o.shape[0]:
                raise ValueError(f"rows must be indices of the {o.shape[0]} rays")
        rows = _NO_ROWS if rows is None else rows
        n = len(rows) if len(rows) else o.shape[0]
        out = np.empty(n, dtype=bool)
        b = self._bvh
        self._map(lambda a, e: occluded_kernel(a, e, o, d, tm, rows, b.nodes, self._prims,
                                               self._inv, self._n_bvh, *b.stacks(), out), n)
        return out
