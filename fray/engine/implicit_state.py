"""numba: the interval marcher's state, and the one rule that moves a ray on.

A ray marches in pieces [t, t + h] (see `implicit_kernels`); this module holds what
every step of it shares: the state tuples, which side of the surface a value is on
(`_inside`), and `_accept`, which steps a ray over a piece proven to lie on one side.
The bracket and root steps (`implicit_roots`) and the enclosure steps
(`implicit_kernels`) both build on it.
"""

from collections import namedtuple

import numba
import numpy as np

__all__ = ["STATUS_ACTIVE", "STATUS_HIT", "STATUS_MISS", "STATUS_LIMIT", "FLAG_NAN", "Lanes",
           "Work", "Lists", "Tapes", "Rays", "Results", "Scratch", "new_scratch", "ROWS"]

STATUS_ACTIVE = 0
STATUS_HIT = 1
STATUS_MISS = 2
STATUS_LIMIT = 3
FLAG_NAN = 1

# The marcher's state, per chunk.  "Lane" r is ray s + r of the chunk starting at s;
# "slot" j is a position in the list being processed (slot j of the active list holds
# lane active[j]); the interpreters read and write by slot.

# Per lane, kept from step to step.
#   t        start of the ray's current piece (all of [t0, t] is proven free)
#   h        length of the next piece to try
#   t_end    end of the current piece: min(t + h, t1)
#   mvf_len  pieces no longer than this try the mean-value form (adapted per ray)
#   side     side of the last proven piece: +1 outside, -1 inside, 0 none yet
#   shrunk   1 if the last piece tried was undecided and h shrank: the next proven
#            piece keeps h instead of doubling it (the surface is near)
Lanes = namedtuple("Lanes", "t h t_end mvf_len side shrunk")

# Per slot, rewritten by every step (W: the chunk's width, `chunk_width`).
#   box_lo, box_hi (3, W)           bounding box of slot j's piece
#   f_lo, f_hi     (W,)             F's enclosure over box j (rows of the interval registers)
#   pts            (3, W)           points handed to the point interpreter
#   f_val          (W,)             F at pts[:, j] (a row of the point registers)
#   f_start        (W,)             F at the start of candidate j's piece
#   mvf_lo, mvf_hi (3, W)           boxes of the pieces under the mean-value test
#   glo, ghi       (gnregs, W)      gradient tape's interval registers over those boxes
#   freed          (W,)             the mean-value form proved slot q's piece free
Work = namedtuple("Work", "box_lo box_hi f_lo f_hi pts f_val f_start mvf_lo mvf_hi glo ghi "
                          "freed")

# Index lists, each a (W,) int64 array whose first n entries count.
#   active     lanes still marching
#   mvf        slots of `active` whose piece goes to the mean-value test
#   undecided  slots of `active` whose piece may hold a surface
#   cand       lanes whose undecided piece is no longer than eps; after
#              `_find_brackets`, its first entries are the lanes with a bracket
Lists = namedtuple("Lists", "active mvf undecided cand")

# The field's tapes, the rays and the results, as `march` hands them to the kernel.
#   code, consts, nregs, out      value tape, its register count, the register of F
#   gcode, gconsts, gnregs, gouts gradient tape; gouts: registers of dF/dx, dF/dy, dF/dz
#   origins, dirs (n, 3), t0, t1 (n,): rays and the segments searched
#   t_hit, status, flags (n,): the results
Tapes = namedtuple("Tapes", "code consts nregs out gcode gconsts gnregs gouts")
Rays = namedtuple("Rays", "origins dirs t0 t1")
Results = namedtuple("Results", "t_hit status flags")

# Every thread's state arrays, made by the caller (`new_scratch`), so that the kernels
# allocate nothing and run without numba's reference counting (`_step`): one block per
# thread w, sliced by `_march_chunk` (scratch[w] is W lanes wide).
#   regs  (nw, 3, nregs, W)   value tape: interval registers lo, hi; point registers
#   gregs (nw, 2, gnregs, W)  gradient tape: interval registers glo, ghi
#   rows  (nw, ROWS, W)       box_lo 0:3, box_hi 3:6, pts 6:9, mvf_lo 9:12, mvf_hi 12:15,
#                             f_start 15, Lanes t h t_end mvf_len 16:20,
#                             Brackets ta tb fa fb t_try 20:25
#   index (nw, 5, W) int64    Lists active mvf undecided cand, and rest (the group test's)
#   small (nw, 3, W) int8     Lanes side shrunk, Brackets kept
#   bits  (nw, 2, W) bool     Work freed, Brackets start_inside
Scratch = namedtuple("Scratch", "regs gregs rows index small bits")
ROWS = 25


def new_scratch(nregs, gnregs, width, nw):
    """Zeroed state arrays for nw threads marching chunks of `width` lanes."""
    return Scratch(np.zeros((nw, 3, nregs, width)), np.zeros((nw, 2, gnregs, width)),
                   np.zeros((nw, ROWS, width)), np.zeros((nw, 5, width), np.int64),
                   np.zeros((nw, 3, width), np.int8), np.zeros((nw, 2, width), np.bool_))


# All the marcher's functions are plain numba functions, which LLVM inlines.  The steps
# take the state tuples, unpack them before their loops and call no tape interpreter:
# those calls sit in `_march_chunk`, on views of its thread's scratch.  They allocate
# nothing and compile without numba's reference counting (`_nrt=False`, as the BVH
# kernels do: docs/architecture.md, "per-sample cost", round 2); with it, `_march_chunk`
# held 42 atomic increfs, per step and per interpreter call (not per lane: removing
# them left the render's CPU as it was, but no allocation means a cached load of the
# kernels no longer imports numba's array modules).
_step = numba.njit(cache=True, error_model="numpy", _nrt=False)


@_step
def _inside(f):
    return f <= 0.0  # NaN is outside


@_step
def _accept(t, t_end, h, side, shrunk, t1, t_hit, status, r, g, side_new, grow):
    """Step over a piece proven to lie on one side (+1 outside, -1 inside): t moves to
    its end and h scales by `grow` (by 1 right after h shrank); past t1 the ray misses.
    If the last proven piece lay on the other side, the crossing sits on the piece's
    start: a hit (rounding can put a root exactly between two proven pieces).  Arrays
    as in `Lanes`, `Rays` and `Results`; lane r is ray g."""
    if side[r] != 0 and side_new != side[r]:
        t_hit[g] = t[r]
        status[g] = STATUS_HIT
        return
    side[r] = side_new
    t[r] = t_end[r]
    h[r] *= 1.0 if shrunk[r] else grow  # a select, no branch: keeps `_accept` small
    shrunk[r] = 0  # enough for LLVM to inline it into its four callers
    if t[r] >= t1[g]:
        status[g] = STATUS_MISS
