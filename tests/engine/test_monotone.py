"""Monotone pieces (closest-hit rays: a piece where ∇F·d keeps one sign holds one root at
most, decided by F's end signs, its bracket narrowed to eps) against the plain interval
path (bisection, 40 refinement steps, no gradient): the same hits and misses, the same
depth to the root tolerance; and two roots closer than a piece: the first is reported."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_fast_path import fast_and_plain, rays

from fray.engine.implicit import ImplicitSurface
from fray.expr import trace_scalar

W = 4 * 2e-5 * np.sqrt(12.0)  # slab half-width: 4 eps of a [-1, 1]^3 box (eps = 2e-5 diag)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1), st.sampled_from([4096.0, np.inf]))
def test_monotone_pieces_agree_with_plain_intervals(seed, longest):
    rng = np.random.default_rng(seed)
    fast, plain = fast_and_plain(rng)
    fast.MONOTONE_PIECE = longest  # inf: every undecided piece tries the test
    o, d = rays(rng, 256)
    t_mono = fast.intersect(o, d, np.inf)
    t_plain = plain.intersect(o, d, np.inf)
    fast.MONOTONE_PIECE = 0.0
    t_without = fast.intersect(o, d, np.inf)
    assert np.array_equal(np.isinf(t_mono), np.isinf(t_plain))
    hit = np.isfinite(t_mono)
    assert hit.sum() > 10
    assert np.all(np.abs(t_mono[hit] - t_plain[hit]) <= fast.eps)
    # the reported point is still on the ray's starting side (outside: rays come from
    # outside the box)
    assert np.all(fast.value(o[hit] + t_mono[hit, None] * d[hit]) >= 0.0)
    # the test ran: some hits moved (within the tolerance) against the march without it
    assert np.any(t_mono[hit] != t_without[hit])


def test_two_close_roots_report_the_first():
    """A slab (x - c)^2 < w^2 of a few eps, met head on and obliquely: ∇F·d changes sign
    between its two roots, so no piece holding both is monotone; the hit is the front
    face, never the back one, with or without the monotone test."""
    c = 0.3
    surf = ImplicitSurface(trace_scalar(lambda x, y, z: (x - c) ** 2 - W ** 2),
                           [-1.0] * 3, [1.0] * 3)
    n = 64
    o = np.zeros((n, 3))
    o[:, 0] = -2.0
    o[:, 1] = np.linspace(-0.5, 0.5, n)
    d = np.zeros((n, 3))
    d[:, 0] = 1.0
    d[:, 2] = np.linspace(0.0, 0.3, n)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    front = (c - W - o[:, 0]) / d[:, 0]
    for longest in (surf.MONOTONE_PIECE, np.inf, 0.0):
        surf.MONOTONE_PIECE = longest
        t = surf.intersect(o, d, np.inf)
        assert np.all(np.abs(t - front) <= surf.eps)
        assert np.all(t <= front)


def test_monotone_field_decided_by_end_signs():
    """A plane F = x - c met by rays through the box: ∇F·d = d_x excludes 0, so every
    undecided piece is monotone; hits at the plane to eps, misses where d_x < 0."""
    c = 0.1234
    surf = ImplicitSurface(trace_scalar(lambda x, y, z: x - c),
                           [-1.0] * 3, [1.0] * 3)
    rng = np.random.default_rng(3)
    o = rng.uniform(-0.9, 0.9, (200, 3)) + np.array([-3.0, 0.0, 0.0])
    d = rng.normal(size=(200, 3))
    d[:, 0] = np.abs(d[:, 0]) + 0.05
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    t = surf.intersect(o, d, np.inf)
    exact = (c - o[:, 0]) / d[:, 0]
    p = o + exact[:, None] * d
    inside_box = np.all(np.abs(p) <= 1.0, axis=1)
    assert np.array_equal(np.isfinite(t), inside_box)
    assert np.all(np.abs(t[inside_box] - exact[inside_box]) <= surf.eps)
    # plain false position on the one root: far tighter than eps
    assert np.all(np.abs(t[inside_box] - exact[inside_box]) <= 1e-9)


def test_narrowing_moves_a_bracket_a_few_floats_wide():
    """Where the secant hugs an end of a bracket a few floats wide, its 1e-3 margin
    rounds onto that end; the narrowing's try is then the midpoint, strictly inside, so
    every narrowing step moves an end."""
    from test_march_steps import brackets, rays_along_x, work

    from fray.engine import implicit_monotone as mono
    from fray.expr.kernels import CHUNK

    ta = 1.0
    tb = ta + 8 * np.spacing(ta)
    br = brackets([ta], [tb], [1e-300], [-1.0])
    assert _secant_or_mid_onto_end(ta, tb)
    lanes = np.arange(CHUNK, dtype=np.int64)
    mono._narrow_points(rays_along_x(1, 2.0), 0, 1, br, work(), lanes)
    assert ta < br.t_try[0] < tb
    wide = np.zeros(CHUNK, dtype=np.int64)
    assert mono._wide_brackets(1, br, lanes, wide) == 0  # 8 floats: below CLOSE already


def _secant_or_mid_onto_end(ta, tb):
    from fray.engine.implicit_roots import _secant_or_mid

    t = _secant_or_mid(ta, tb, 1e-300, -1.0)
    return t == ta or t == tb
