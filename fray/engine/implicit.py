"""Implicit objects at render time: a traced field, its tapes, its box, its tracer.

The scene hands over any field (a `Field` or a plain function of x, y, z) with
an optional box; here it becomes a value tape (for marching), a gradient tape
(exact normals) and a world-space box, with tolerances scaled to that box.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..expr import compile_tape, gradient
from ..expr.kernels import eval_points
from ..expr.node import nodes_in_order
from ..expr.ops import JUMPS as _JUMPS
from .clip_kernels import clip_and_gather
from .implicit_kernels import FLAG_NAN, STATUS_LIMIT, march

__all__ = ["ImplicitSurface", "TraceStats"]

_NO_ROWS = np.zeros(0, dtype=np.int64)  # `intersect` without rows


@dataclass
class TraceStats:
    """Counters a render reports: rays marched, rays that hit the step limit, NaN rays."""

    rays: int = 0
    step_limit: int = 0
    nan_rays: int = 0
    per_object: dict = field(default_factory=dict)

    def add(self, name, rays, limit, nan):
        self.rays += rays
        self.step_limit += limit
        self.nan_rays += nan
        o = self.per_object.setdefault(name, [0, 0, 0])
        o[0] += rays
        o[1] += limit
        o[2] += nan


class ImplicitSurface:
    """A field ready to trace: F < 0 inside, box `lo..hi` containing {F <= 0}."""

    MAX_STEPS = 4096
    # Illinois steps: the root to ~1e-9 of an eps bracket; for fields with jumps only
    # (continuous ones narrow every bracket to 1e-12 t instead: `implicit_monotone`)
    REFINE = 4
    GUESS_STEPS = True  # undecided pieces shrink by a guess from their enclosure, not half
    # rays that start inside the box (secondary rays leave a surface) take a first piece
    # of at most this many eps, not 1/16 of their span: from a surface such a piece is
    # undecided and only shrinks back (replayed field150 march calls: 0.85 of the CPU;
    # screw 1.01; 8 / 16 / 64 eps: 0.88 / 0.86 / 0.89, screw 1.05 / 1.04 / 0.97)
    FIRST_PIECE = 32.0
    # closest-hit rays of continuous fields try the monotone test (one root at most) on
    # undecided pieces at most this many eps long (`implicit_monotone`); 0: never
    MONOTONE_PIECE = 4096.0
    # `spawn_offsets` evaluates up to this many hits per side in one call, trying hits
    # still unplaced several sizes ahead (the screw: a handful per band fail the first
    # try; each try was a call of its own)
    SPAWN_BATCH = 1024

    def __init__(self, expr, lo, hi, name="implicit"):
        self.name = name
        self.lo = np.asarray(lo, dtype=np.float64)
        self.hi = np.asarray(hi, dtype=np.float64)
        if not (np.all(np.isfinite(self.lo)) and np.all(np.isfinite(self.hi))
                and np.all(self.hi > self.lo)):
            raise ValueError(f"{name}: invalid bounding box {self.lo}..{self.hi}")
        self.value_tape = compile_tape([expr])
        self.grad_tape = compile_tape(gradient(expr))
        # the mean-value bound needs a continuous field: no jumps from floor, select,
        # comparisons, sign or atan2's branch cut anywhere in the value
        self.continuous = not any(n.op in _JUMPS for n in nodes_in_order([expr]))
        diag = float(np.linalg.norm(self.hi - self.lo))
        # segments shorter than this are tested for a sign change; features thinner
        # than it may be missed, so it is small against the object
        self.eps = 2e-5 * diag
        # secondary rays start at least this far off the surface (`spawn_offsets`)
        self.offset = 4e-5 * diag

    def intersect(self, origins, dirs, tmax, stats: TraceStats | None = None, any_hit=False,
                  rows=None):
        """Distance to the first surface point along unit `dirs` before `tmax` (inf: none).
        `any_hit` (shadow rays): the first proven crossing is enough, so no false-position
        steps; the distance is then only a proven-free prefix, no later than the first
        crossing (the start of its bracket, or of a longer piece a point probe found
        crossed: `implicit_probe._probe_crossings`). With `rows` (indices) the rays are
        those rows of origins and dirs, read in place; tmax (a scalar or one per ray) and
        the distances returned are then per row. `origins` may be one origin broadcast
        to every ray (a view with stride 0: the camera's eye), never copied out."""
        n = len(origins) if rows is None else len(rows)
        t_hit = np.full(n, np.inf)
        if n == 0:
            return t_hit
        # one array type per argument (C-contiguous, writable): one compiled signature
        # of the kernel to load per process
        origins = np.asarray(origins, dtype=np.float64)
        if origins.ndim == 2 and origins.strides[0] == 0:
            origins = origins[:1].copy()  # one shared origin (`clip_and_gather`)
        origins = np.require(origins, np.float64, "CW")
        dirs = np.require(dirs, np.float64, "CW")
        use_rows = rows is not None
        rows = np.require(rows, np.int64, "CW") if use_rows else _NO_ROWS
        tmax = np.require(np.asarray(tmax, dtype=np.float64).reshape(-1), None, "CW")
        if len(tmax) not in (1, n):
            raise ValueError(f"tmax: one value or one per ray ({n}), got {len(tmax)}")
        t0, t1 = np.empty(n), np.empty(n)
        o, d = np.empty((n, 3)), np.empty((n, 3))
        ta, tb, ray = np.empty(n), np.empty(n), np.empty(n, dtype=np.int64)
        inside, crossing = clip_and_gather(origins, dirs, rows, use_rows, self.lo, self.hi,
                                           tmax, t0, t1, o, d, ta, tb, ray)
        if crossing == 0:
            return t_hit
        # the mean-value form pays off for rays that may start on a surface (shadow rays,
        # and rays whose origin is inside the box); rays entering the box from outside
        # (camera rays) reach the surface head on, where it costs more than it saves
        # (render CPU, 640x480: screw -13%, blend -17%, field150 -24% without it there)
        monotone = (self.MONOTONE_PIECE * self.eps
                    if self.continuous and not any_hit else 0.0)
        for use_mvf, first, a, b in ((True, self.FIRST_PIECE * self.eps, 0, inside),
                                     (any_hit, np.inf, inside, crossing)):
            if a == b:
                continue
            th, status, flags = march(self.value_tape, self.grad_tape,
                                      use_mvf and self.continuous, o[a:b], d[a:b], ta[a:b],
                                      tb[a:b], self.eps, 0 if any_hit else self.REFINE,
                                      self.MAX_STEPS, self.GUESS_STEPS, first, monotone)
            t_hit[ray[a:b]] = th
            if stats is not None:
                stats.add(self.name, b - a,
                          int(np.count_nonzero(status == STATUS_LIMIT)),
                          int(np.count_nonzero(flags & FLAG_NAN)))
        return t_hit

    def spawn_offsets(self, points, normals, tries=6):
        """Per hit, how far along its unit normal a secondary ray must start: `offset`,
        doubled until F > 0 at p + off n and F < 0 at p - off n, so a ray leaving either
        way starts at a point proven to be on its side (the root is only known to within
        `eps`, and at a grazing angle a ray started on its wrong side crosses again).
        Hits not placed after `tries` keep `offset` doubled `tries` times. Both sides, and
        for the few hits left after a try several tries ahead, go to one evaluation:
        each call of the interpreter costs ~20 us, as much as ~1,000 points."""
        off = np.full(len(points), self.offset)
        todo = np.arange(len(points))
        pt, nt = np.ascontiguousarray(points.T), np.ascontiguousarray(normals.T)
        size = self.offset  # the offset every hit still in todo has
        done = 0
        while done < tries and len(todo):
            k = min(tries - done, max(1, self.SPAWN_BATCH // len(todo)))
            sizes = np.empty(k)  # this call's tries: size doubled 0 .. k - 1 times
            sizes[0] = size
            for j in range(1, k):
                sizes[j] = sizes[j - 1] * 2.0
            p = pt if done == 0 else pt[:, todo]
            step = (nt if done == 0 else nt[:, todo])[:, None, :] * sizes[None, :, None]
            x = np.empty((3, 2, k, len(todo)))
            np.add(p[:, None, :], step, out=x[:, 0])
            np.subtract(p[:, None, :], step, out=x[:, 1])
            f = eval_points(self.value_tape, x.reshape(3, -1))[0].reshape(2, k, len(todo))
            good = (f[0] > 0.0) & (f[1] < 0.0)
            placed = good.any(axis=0)
            off[todo[placed]] = sizes[np.argmax(good[:, placed], axis=0)]
            todo = todo[~placed]
            size = sizes[-1] * 2.0
            done += k
        off[todo] = size
        return off

    def value(self, points):
        """F at (n, 3) points."""
        return eval_points(self.value_tape, np.ascontiguousarray(points.T))[0]

    def normals(self, points, fallback):
        """Unit gradients at (n, 3) points; `fallback` (n, 3) where the gradient vanishes."""
        if len(points) == 0:
            return np.zeros((0, 3))
        gt = eval_points(self.grad_tape, np.ascontiguousarray(points.T))
        g = gt.T
        norm = np.linalg.norm(g, axis=1)
        bad = ~(norm > 0) | ~np.isfinite(norm)
        if not bad.any():
            gt /= norm  # the same divisions as below, without the masks' copies
            return g
        g[~bad] /= norm[~bad, None]
        g[bad] = fallback[bad]
        return g
