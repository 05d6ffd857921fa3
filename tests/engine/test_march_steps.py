"""The marcher's steps one by one, against closed forms (roots, exact ranges, rules)."""

import itertools

import numpy as np

from fray.engine import implicit_kernels as k
from fray.engine import implicit_roots as roots
from fray.engine import implicit_state as state
from fray.expr.kernels import CHUNK

DOTTIE = 0.7390851332151607  # cos(x) = x


def rays_along_x(n, t1=1.0):
    o = np.zeros((n, 3))
    d = np.zeros((n, 3))
    d[:, 0] = 1.0
    return state.Rays(o, d, np.zeros(n), np.full(n, t1))


def work():
    a2, a1 = np.zeros((3, CHUNK)), np.zeros(CHUNK)
    return state.Work(a2, a2.copy(), a1, a1.copy(), np.zeros((3, CHUNK)), np.zeros(CHUNK),
                  a1.copy(), a2.copy(), a2.copy(), np.zeros((4, CHUNK)), np.zeros((4, CHUNK)),
                  np.zeros(CHUNK, dtype=np.bool_))


def brackets(ta, tb, fa, fb):
    n = len(ta)
    b = roots.Brackets(np.zeros(CHUNK), np.zeros(CHUNK), np.zeros(CHUNK), np.zeros(CHUNK),
                   np.zeros(CHUNK, dtype=np.bool_), np.zeros(CHUNK),
                   np.zeros(CHUNK, dtype=np.int8))
    b.ta[:n], b.tb[:n], b.fa[:n], b.fb[:n] = ta, tb, fa, fb
    b.start_inside[:n] = np.asarray(fa) <= 0.0
    return b


def test_secant_or_mid():
    assert roots._secant_or_mid(0.0, 1.0, -1.0, 3.0) == 0.25  # a line's root, exactly
    assert roots._secant_or_mid(0.0, 1.0, np.nan, 3.0) == 0.5  # undefined end: bisect
    assert roots._secant_or_mid(0.0, 1.0, -1e-9, 1.0) == 1e-3  # secant hugs an end: beside it
    assert roots._secant_or_mid(0.0, 1.0, -1.0, 1e-9) == 1.0 - 1e-3
    assert roots._secant_or_mid(0.0, 1.0, 2.0, 2.0) == 0.5  # flat: bisect


def _false_position(fields, lo, hi, steps):
    n = len(fields)
    rays = rays_along_x(n)
    br = brackets(np.full(n, lo), np.full(n, hi), [f(lo) for f in fields],
                  [f(hi) for f in fields])
    w = work()
    cand = np.arange(CHUNK, dtype=np.int64)
    for _ in range(steps):
        roots._secant_points(rays, 0, n, br, w, cand)
        w.f_val[:n] = [f(x) for f, x in zip(fields, w.pts[0, :n], strict=True)]
        roots._update_brackets(n, br, w, cand)
    return br


def test_false_position_pins_known_roots():
    """8 Illinois steps on [0, 1] keep a bracket around the root, from either side, and
    converge superlinearly: ta within 1e-8 of the root (bisection would give 2^-8;
    halving the staying end at every step, the old rule, left a 1.5e-3 bracket for
    cos x = x)."""
    fields = [lambda x: np.cos(x) - x, lambda x: np.exp(x) - 2.0, lambda x: x**4 - 0.5]
    roots = [DOTTIE, np.log(2.0), 0.5**0.25]
    br = _false_position(fields, 0.0, 1.0, 8)
    for j, (f, root) in enumerate(zip(fields, roots, strict=True)):
        assert br.ta[j] <= root + 1e-12 and root - 1e-12 <= br.tb[j]  # still a bracket
        assert (f(br.ta[j]) <= 0.0) == br.start_inside[j]  # ta on the starting side
        assert abs(br.ta[j] - root) < 1e-8


def test_four_steps_pin_an_eps_bracket():
    """The marcher's brackets are at most eps long; there the REFINE = 4 steps put ta
    within 1e-6 eps of the root (the old 8 halving steps: ~eps / 300)."""
    from fray.engine.implicit import ImplicitSurface

    eps = 1e-4
    cases = [(lambda x: np.sin(40 * x) - 0.3, np.arcsin(0.3) / 40),
             (lambda x: np.exp(-((x - 0.5) ** 2) * 30) - 0.5, 0.5 + np.sqrt(np.log(2) / 30)),
             (lambda x: np.cos(x) - x, DOTTIE)]
    for f, root in cases:
        for frac in (0.01, 0.37, 0.93):
            lo = root - frac * eps
            br = _false_position([f], lo, lo + eps, ImplicitSurface.REFINE)
            assert br.ta[0] <= root + 1e-15 <= br.tb[0] + 2e-15
            assert abs(br.ta[0] - root) < 1e-6 * eps


def test_slope_bound_is_the_exact_range_of_the_directional_derivative():
    """For a box of gradients, max |g . d| sits on a corner: enumerate the 8 corners."""
    rng = np.random.default_rng(3)
    gouts = np.array([2, 0, 1], dtype=np.int32)
    for _ in range(50):
        d = rng.normal(size=(1, 3))
        lo = rng.normal(size=(4, 1))
        hi = lo + rng.uniform(0, 2, size=(4, 1))
        got = k._slope_bound(d, lo, hi, gouts, 0, 0)
        box = [(lo[gouts[a], 0], hi[gouts[a], 0]) for a in range(3)]
        best = max(abs(float(np.dot(d[0], c))) for c in itertools.product(*box))
        assert abs(got - best) <= 1e-12 * (1 + best)


def test_accept_steps_on_or_reports_a_flip_between_proven_pieces():
    t, t_end, h = np.array([0.2, 0.2, 0.9, 0.2]), np.array([0.4, 0.4, 1.0, 0.4]), np.full(4, 0.2)
    side = np.array([1, -1, 1, 1], dtype=np.int8)
    shrunk = np.array([0, 0, 0, 1], dtype=np.int8)
    t1 = np.ones(4)
    t_hit, status = np.full(4, np.inf), np.zeros(4, dtype=np.int8)
    for r in range(4):
        state._accept(t, t_end, h, side, shrunk, t1, t_hit, status, r, r, 1, 2.0)
    # same side: steps on, h doubles; other side: the crossing is at the piece's start;
    # reaching t1: a miss; right after h shrank: steps on, h kept (once)
    assert t[0] == 0.4 and h[0] == 0.4 and status[0] == state.STATUS_ACTIVE
    assert t_hit[1] == 0.2 and status[1] == state.STATUS_HIT
    assert t[2] == 1.0 and status[2] == state.STATUS_MISS
    assert t[3] == 0.4 and h[3] == 0.2 and shrunk[3] == 0 and status[3] == state.STATUS_ACTIVE


def test_shrink_share_guesses_the_provable_share_within_bounds():
    """From outside, the share of the enclosure above 0 (scaled), from inside the share
    below; bisection where the enclosure or the side gives no guess; always in
    [1/8, 1/2], so a piece shrinks at least by half and at most eightfold."""
    s = k.GUESS_SCALE
    assert k._shrink_share(-1.0, 3.0, 1) == min(max(s * 0.75, 0.125), 0.5)
    assert k._shrink_share(-3.0, 1.0, -1) == min(max(s * 0.75, 0.125), 0.5)
    assert k._shrink_share(-1.0, 1e-9, 1) == 0.125
    for fl, fh, side in ((-1.0, 3.0, 0), (-np.inf, 1.0, 1), (-1.0, np.inf, -1), (0.0, 0.0, 1)):
        assert k._shrink_share(fl, fh, side) == 0.5
    rng = np.random.default_rng(5)
    for fl, fh in zip(-rng.exponential(size=40), rng.exponential(size=40), strict=True):
        for side in (-1, 1):
            assert 0.125 <= k._shrink_share(fl, fh, side) <= 0.5


def test_piece_boxes_hold_the_piece():
    rng = np.random.default_rng(4)
    n = 20
    d = rng.normal(size=(n, 3))
    rays = state.Rays(rng.normal(size=(n, 3)), d, np.zeros(n), np.full(n, 2.0))
    lanes = state.Lanes(rng.uniform(0, 1.5, CHUNK), rng.uniform(0, 1, CHUNK), np.zeros(CHUNK),
                        np.zeros(CHUNK), np.zeros(CHUNK, dtype=np.int8),
                        np.zeros(CHUNK, dtype=np.int8))
    w = work()
    active = np.arange(CHUNK, dtype=np.int64)
    k._piece_boxes(rays, 0, n, lanes, w, active)
    assert np.array_equal(lanes.t_end[:n], np.minimum(lanes.t[:n] + lanes.h[:n], 2.0))
    for tau in np.linspace(0, 1, 7):
        tt = lanes.t[:n] + tau * (lanes.t_end[:n] - lanes.t[:n])
        p = (rays.origins + tt[:, None] * d).T
        assert np.all(w.box_lo[:, :n] <= p + 1e-12) and np.all(p <= w.box_hi[:, :n] + 1e-12)
