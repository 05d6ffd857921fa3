"""Shared by bench/tape_speed.py and bench/generated_tape.py: the marcher-like inputs of a
surface's tapes, loops that call the interpreters inside numba, and the time per call.

Import it after the checkout to time is first on sys.path: the loops call that
checkout's interpreters (they are compiled in each process, never cached, so that
two checkouts never share one).
"""

import statistics
import time

import numba
import numpy as np

from fray.expr.intervals import run_intervals
from fray.expr.kernels import run_points


def pieces(surface, width, rng):
    """(inlo, inhi, mid): `width` random boxes inside the surface's bounding box, 32 to
    4096 eps a side, as the marcher's ray pieces are, and their centres."""
    mid = rng.uniform(surface.lo[:, None], surface.hi[:, None], (3, width))
    half = 0.5 * surface.eps * 2.0 ** rng.uniform(5, 12, (3, width))
    return np.ascontiguousarray(mid - half), np.ascontiguousarray(mid + half), mid


@numba.njit(error_model="numpy", _nrt=False)
def boxes_loop(code, consts, lo, hi, inlo, inhi, n, reps):
    for _ in range(reps):
        run_intervals(code, consts, lo, hi, inlo, inhi, n)


@numba.njit(error_model="numpy", _nrt=False)
def points_loop(code, consts, regs, inp, n, reps):
    for _ in range(reps):
        run_points(code, consts, regs, inp, n)


def per_call(loop, args, n, runs=7):
    """Median over `runs` of the seconds per call of `loop(*args, n, reps)`'s body on n
    lanes (one untimed call first: the compile)."""
    reps = max(1, 100_000 // n)
    loop(*args, n, 1)
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        loop(*args, n, reps)
        times.append((time.perf_counter() - t) / reps)
    return statistics.median(times)
