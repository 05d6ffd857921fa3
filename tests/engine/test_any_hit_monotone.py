"""Any-hit (shadow) rays leaving a surface: every piece they step over must be proven
free (enclosures, the mean-value form, or any later short cut such as a monotone
proof), so they block exactly what plain interval bisection hits.  On balls (F rises
off the surface and may fall into another ball) and on valleys where d.grad F changes
sign inside a piece.  Session 8 tried monotone proofs for any-hit pieces (dropped:
docs/architecture.md, "Session 8: monotone shadow pieces"); these tests failed on two
wrong versions of them (F(mid) alone taken as a proof; a monotone piece accepted
whichever way F ran)."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_any_hit_probe import BOX, balls, segments

from fray.engine.implicit import ImplicitSurface
from fray.engine.implicit_kernels import STATUS_HIT, march
from fray.expr import trace_scalar


def leaving_rays(rng, surf, n):
    """Rays that leave the field's surface as shadow rays do: from points on it (found
    by bisection along random chords), `offset` out along the normal, in random
    directions on the outer side, mostly across the box."""
    o, d = [], []
    while len(o) < n:
        a = rng.uniform(-1.2, 1.2, (4 * n, 3))
        b = rng.uniform(-1.2, 1.2, (4 * n, 3))
        fa, fb = surf.value(a), surf.value(b)
        cross = (fa > 0) != (fb > 0)
        a, b, fa = a[cross], b[cross], fa[cross]
        for _ in range(60):
            m = 0.5 * (a + b)
            fm = surf.value(m)
            same = ((fm > 0) == (fa > 0))[:, None]
            a, b = np.where(same, m, a), np.where(same, b, m)
        p = 0.5 * (a + b)
        nrm = surf.normals(p, np.tile([0.0, 0.0, 1.0], (len(p), 1)))
        v = rng.normal(size=p.shape) - 2.0 * p  # mostly across the box: other balls
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        v *= np.sign(np.sum(v * nrm, axis=1))[:, None]
        o.extend(p + 2.0 * surf.offset * nrm)
        d.extend(v)
    return np.ascontiguousarray(o[:n]), np.ascontiguousarray(d[:n])


def plain_surface(expr):
    """The tests' reference path (test_fast_path): plain interval bisection, no
    mean-value form, no probes, no monotone pieces."""
    plain = ImplicitSurface(expr, *BOX)
    plain.continuous, plain.REFINE, plain.GUESS_STEPS, plain.FIRST_PIECE = (
        False, 40, False, np.inf)
    return plain


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_rays_leaving_balls_block_what_plain_intervals_block(seed):
    """Rays leaving a union of balls (F rises off the surface, then may fall into
    another ball): the production any-hit query blocks exactly the rays plain interval
    bisection hits, each no later than its root."""
    rng = np.random.default_rng(seed)
    expr = trace_scalar(balls(rng))
    fast = ImplicitSurface(expr, *BOX)
    o, d = leaving_rays(rng, fast, 512)
    t_any = fast.intersect(o, d, np.inf, any_hit=True)
    t_plain = plain_surface(expr).intersect(o, d, np.inf)
    hit = np.isfinite(t_plain)
    assert 5 <= hit.sum() <= len(o) - 5  # both kinds of ray are there
    assert np.array_equal(np.isfinite(t_any), hit)
    assert np.all(t_any[hit] <= t_plain[hit] + 1e-9)


def valley(c, a2):
    """F = (x - c)^2 + a2: along +x, F falls, turns at x = c and rises, so d.grad F
    changes sign inside any piece across x = c; a2 < 0 puts a slab 2 sqrt(-a2) thick
    around it, a2 > 0 none."""
    return trace_scalar(lambda x, y, z: (x - c) ** 2 + a2 + 0.0 * (y + z))


def test_a_turn_of_the_slope_inside_a_piece_is_no_proof():
    """Rays along +x from x = -1 across the valley's turn: with a chord 4-40 eps long
    every ray is blocked, no later than its entry; without one none is.  Marched as
    shadow rays leaving a surface (first piece FIRST_PIECE eps) and from afar."""
    rng = np.random.default_rng(5)
    n = 600
    o = np.column_stack([np.full(n, -1.0), rng.uniform(-0.3, 0.3, (n, 2))])
    d = np.column_stack([np.ones(n), rng.uniform(-0.05, 0.05, (n, 2))])
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    for c in (0.05, 0.3, 0.77):
        for chord_eps in (4.0, 40.0, None):
            probe_eps = ImplicitSurface(valley(c, 1.0), *BOX).eps
            a2 = 1e-4 if chord_eps is None else -(0.5 * chord_eps * probe_eps) ** 2
            surf = ImplicitSurface(valley(c, a2), *BOX)
            t0, t1 = segments(surf, o, d)
            for first in (surf.FIRST_PIECE * surf.eps, np.inf):
                r = march(surf.value_tape, surf.grad_tape, True, o, d, t0, t1, surf.eps,
                          0, surf.MAX_STEPS, True, first)
                blocked = r.status == STATUS_HIT
                if chord_eps is None:
                    assert not blocked.any()
                    continue
                assert blocked.all()
                # F > 0 on [t0, t_hit]: F's minimum along the ray there is at its end
                # (or at the turn, if before it): both outside
                p = o + r.t_hit[:, None] * d
                assert np.all(surf.value(p) > 0.0)
                assert np.all(p[:, 0] <= c)
