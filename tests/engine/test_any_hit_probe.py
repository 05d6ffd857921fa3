"""The any-hit point probes (`implicit_probe._probe_crossings`): a shadow ray stops at
the first undecided piece whose end lies past a crossing.  Against the same march
without them (refine 1: the same pieces, so the same hits and misses, and no probe),
against plain interval bisection, against a dense sample of a chord thinner than eps,
and on a discontinuous field, which must keep today's eps brackets."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_fast_path import random_field, rays

import fray
from fray.engine.implicit import ImplicitSurface
from fray.engine.implicit_kernels import STATUS_HIT, march
from fray.expr import trace_scalar

BOX = ([-1.5] * 3, [1.5] * 3)


def mixed_rays(rng, n):
    """Half from a sphere around the box (enter from outside), half from inside it in
    random directions (as shadow rays leave surfaces)."""
    o, d = rays(rng, n // 2)
    oi = rng.uniform(-0.8, 0.8, (n - n // 2, 3))
    di = rng.normal(size=oi.shape)
    return np.concatenate([o, oi]), np.concatenate([d, di / np.linalg.norm(di, axis=1,
                                                                            keepdims=True)])


def segments(surf, o, d):
    """Each ray's part inside the box, [t0, t1], as `intersect` clips it (a ray that
    misses the box gets an empty one)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        a = (surf.lo - o) / d
        b = (surf.hi - o) / d
    t0 = np.maximum(np.nanmax(np.minimum(a, b), axis=1), 0.0)
    t1 = np.nanmin(np.maximum(a, b), axis=1)
    return t0, np.maximum(t1, t0)


def any_hit_and_without_probe(surf, o, d, first):
    """The march of an any-hit query (refine 0: the probes on), and the same march with
    refine 1: its pieces, so its hits and misses, are those of today's any-hit path,
    which has no probe; its t is one Illinois step past the bracket start."""
    t0, t1 = segments(surf, o, d)
    args = (surf.value_tape, surf.grad_tape, True, o, d, t0, t1, surf.eps)
    probe = march(*args, 0, surf.MAX_STEPS, True, first)
    plain = march(*args, 1, surf.MAX_STEPS, True, first)
    return probe, plain


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1), st.booleans())
def test_probes_only_add_hits_and_stop_no_later(seed, from_surface):
    """Up to a probe's hit the march is today's, so every ray today's any-hit path blocks
    is blocked, no later than today's bracket; on the rippled random fields (creases,
    several roots) the probe may block more (chords thinner than eps), never fewer."""
    rng = np.random.default_rng(seed)
    surf = ImplicitSurface(trace_scalar(random_field(rng)), *BOX)
    o, d = mixed_rays(rng, 512)
    first = surf.FIRST_PIECE * surf.eps if from_surface else np.inf
    probe, plain = any_hit_and_without_probe(surf, o, d, first)
    blocked = probe.status == STATUS_HIT
    assert np.all(blocked[plain.status == STATUS_HIT])
    both = blocked & (plain.status == STATUS_HIT)
    assert np.all(probe.t_hit[both] <= plain.t_hit[both])


def balls(rng):
    """A union of 2-4 balls: smooth, no chord thinner than eps for any but a vanishing
    share of rays (a ray would have to pass within ~1e-8 of a ball's rim)."""
    centres = rng.uniform(-0.6, 0.6, (rng.integers(2, 5), 3))
    radii = rng.uniform(0.2, 0.5, len(centres))

    def f(x, y, z):
        d = None
        for (cx, cy, cz), r in zip(centres, radii, strict=True):
            b = fray.sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2) - r
            d = b if d is None else fray.min(d, b)
        return d
    return f


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_probes_block_what_plain_intervals_block_without_thin_features(seed):
    """On balls the production any-hit query (probes on) blocks exactly the rays that
    plain interval bisection with 40 refinement steps hits, each no later than its
    root."""
    rng = np.random.default_rng(seed)
    expr = trace_scalar(balls(rng))
    fast = ImplicitSurface(expr, *BOX)
    plain = ImplicitSurface(expr, *BOX)  # as test_fast_path's plain path
    plain.continuous, plain.REFINE, plain.GUESS_STEPS, plain.FIRST_PIECE = (
        False, 40, False, np.inf)
    o, d = mixed_rays(rng, 512)
    t_any = fast.intersect(o, d, np.inf, any_hit=True)
    t_plain = plain.intersect(o, d, np.inf)
    assert np.array_equal(np.isfinite(t_any), np.isfinite(t_plain))
    hit = np.isfinite(t_plain)
    assert np.all(t_any[hit] <= t_plain[hit] + 1e-9)


def test_probe_catches_a_chord_thinner_than_eps():
    """A slab 0.4 eps thick (a chord of 0.4-0.6 eps along the rays): eps pieces mostly
    step over it, a probe that lands in it is a hit.  Every ray the probes add is checked
    on a dense sample along it: F <= 0 at some sample after the reported t, F > 0 at
    every sample before it."""
    surf0 = ImplicitSurface(trace_scalar(lambda x, y, z: x), *BOX)
    w = 0.4 * surf0.eps
    surf = ImplicitSurface(trace_scalar(lambda x, y, z: fray.abs(x - 0.1) - 0.5 * w), *BOX)
    assert surf.continuous and surf.eps == surf0.eps
    rng = np.random.default_rng(7)
    n = 4000
    o = np.column_stack([rng.uniform(-1.2, -0.6, n), rng.uniform(-0.5, 0.5, (n, 2))])
    d = np.column_stack([np.ones(n), rng.uniform(-0.6, 0.6, (n, 2))])
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    probe, plain = any_hit_and_without_probe(surf, o, d, surf.FIRST_PIECE * surf.eps)
    blocked = probe.status == STATUS_HIT
    assert np.all(blocked[plain.status == STATUS_HIT])
    added = np.flatnonzero(blocked & (plain.status != STATUS_HIT))
    assert len(added) >= 5  # the probe is what catches them
    t0, t1 = segments(surf, o, d)
    for i in added[:20]:
        dt = 0.2 * w  # a fifth of the slab's thickness, under its chord
        ts = np.arange(t0[i], t1[i], dt)
        f = surf.value(o[i] + ts[:, None] * d[i])
        before = ts < probe.t_hit[i]
        assert np.all(f[before] > 0.0)
        assert np.any(f[~before] <= 0.0)


def test_discontinuous_fields_keep_eps_brackets():
    """A field with jumps (floor) takes no probe (its proof needs the continuity that the
    mean-value form needs too): any-hit t stays within eps of the closest hit, as
    before.  The same tape marked continuous does take them (t moves back by more
    than eps), so this would see a probe that ran."""
    rng = np.random.default_rng(3)
    ripple = random_field(rng)
    expr = trace_scalar(lambda x, y, z: ripple(x, y, z) + 1e-3 * fray.floor(4.0 * x))
    surf = ImplicitSurface(expr, *BOX)
    assert not surf.continuous
    o, d = mixed_rays(rng, 512)
    t_hit = surf.intersect(o, d, np.inf)
    t_any = surf.intersect(o, d, np.inf, any_hit=True)
    hit = np.isfinite(t_hit)
    assert hit.sum() > 50
    assert np.array_equal(hit, np.isfinite(t_any))
    assert np.all((t_any[hit] <= t_hit[hit]) & (t_hit[hit] - t_any[hit] <= surf.eps))
    surf.continuous = True
    t_probe = surf.intersect(o, d, np.inf, any_hit=True)
    assert np.any(t_hit[hit] - t_probe[hit] > surf.eps)
