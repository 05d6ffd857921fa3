"""The marcher's fast path (mean-value steps, pieces shrunk by the enclosure's guess,
short first pieces from inside the box, 4 Illinois steps, any-hit shadow queries and
their point probes) against the plain interval path (interval bisection only, 40
refinement steps) on random fields and rays: the same hits and misses, the same depth
to the root tolerance."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fray
from fray.engine.implicit import ImplicitSurface
from fray.expr import trace_scalar


def random_field(rng):
    """A union of 2-4 balls, one maybe cut by a slab, rippled by a sine: smooth pieces,
    creases where min/max switch, several roots along a ray."""
    balls = [(rng.uniform(-0.6, 0.6, 3), rng.uniform(0.2, 0.5)) for _ in range(rng.integers(2, 5))]
    freq, amp = rng.uniform(2, 12), rng.uniform(0, 0.05)
    cut = rng.uniform(-0.3, 0.3)

    def f(x, y, z):
        d = None
        for (cx, cy, cz), r in balls:
            b = fray.sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2) - r
            d = b if d is None else fray.min(d, b)
        return fray.max(d, y - cut - 0.5) + amp * fray.sin(freq * x) * fray.cos(freq * z)
    return f


def fast_and_plain(rng):
    """The same random field as the tracer builds it, and as plain interval bisection
    (no mean-value form, halving, first pieces of 1/16 of the span, 40 refinement
    steps): the independent path to compare with."""
    expr = trace_scalar(random_field(rng))
    fast = ImplicitSurface(expr, [-1.5] * 3, [1.5] * 3)
    plain = ImplicitSurface(expr, [-1.5] * 3, [1.5] * 3)
    plain.continuous = False
    plain.REFINE = 40
    plain.GUESS_STEPS = False
    plain.FIRST_PIECE = np.inf
    return fast, plain


def rays(rng, n):
    """Rays from a sphere of radius 3 towards random points of the field's region."""
    o = rng.normal(size=(n, 3))
    o *= 3 / np.linalg.norm(o, axis=1, keepdims=True)
    d = rng.uniform(-0.8, 0.8, (n, 3)) - o
    return o, d / np.linalg.norm(d, axis=1, keepdims=True)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_fast_path_agrees_with_plain_intervals(seed):
    rng = np.random.default_rng(seed)
    fast, plain = fast_and_plain(rng)
    o, d = rays(rng, 256)
    t_fast = fast.intersect(o, d, np.inf)
    t_plain = plain.intersect(o, d, np.inf)
    t_any = fast.intersect(o, d, np.inf, any_hit=True)
    assert np.array_equal(np.isinf(t_fast), np.isinf(t_plain))
    assert np.array_equal(np.isinf(t_fast), np.isinf(t_any))
    hit = np.isfinite(t_fast)
    assert np.all(np.abs(t_fast[hit] - t_plain[hit]) <= fast.eps)
    # any-hit reports a t with [t0, t] proven free: no later than the first root (the
    # start of its bracket, or of a longer piece a point probe found crossed), to
    # rounding: closest-hit rays take monotone pieces, another partition, and where a
    # flip between proven pieces gives any-hit its hit the two may differ by ~1e-14
    assert np.all(t_any[hit] <= t_fast[hit] * (1.0 + 1e-12))
