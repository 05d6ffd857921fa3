"""The marcher's group test (one enclosure over 16 rays' pieces) and the mean-value form
for rays that start inside an object's box, against independent paths on random fields:
each ray marched alone (no group to share) gives the same hit, bit for bit; the
mean-value path agrees with plain interval bisection on hit/miss and depth (to eps)."""

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from test_fast_path import fast_and_plain, random_field

from fray.engine import implicit_kernels as k
from fray.engine.implicit import ImplicitSurface
from fray.engine.implicit_kernels import march
from fray.expr import trace_scalar


def camera_rays(rng, n):
    """Rays from one eye through a small grid of neighbouring pixels, as a chunk of camera
    rays is (so whole groups of them can be proven free together)."""
    eye = rng.normal(size=3)
    eye *= 3 / np.linalg.norm(eye)
    side = int(np.sqrt(n))
    u, v = np.meshgrid(np.linspace(-0.7, 0.7, side), np.linspace(-0.7, 0.7, side))
    target = rng.uniform(-0.3, 0.3, 3) + np.stack([u.ravel(), v.ravel(), 0 * u.ravel()], 1)
    d = target - eye
    return np.broadcast_to(eye, d.shape).copy(), d / np.linalg.norm(d, axis=1, keepdims=True)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1), st.booleans())
def test_rays_in_groups_hit_as_rays_alone(seed, use_mvf):
    rng = np.random.default_rng(seed)
    surf = ImplicitSurface(trace_scalar(random_field(rng)), [-1.5] * 3, [1.5] * 3)
    o, d = camera_rays(rng, 144)
    t0 = np.full(len(o), 1.0)
    t1 = np.full(len(o), 5.0)
    args = (surf.eps, surf.REFINE, surf.MAX_STEPS)
    together = march(surf.value_tape, surf.grad_tape, use_mvf, o, d, t0, t1, *args)
    # a field that all rays hit or all miss proves nothing about groups: draw another
    assume(np.any(together.t_hit < np.inf) and np.any(together.t_hit == np.inf))
    for i in range(len(o)):
        alone = march(surf.value_tape, surf.grad_tape, use_mvf, o[i:i + 1], d[i:i + 1],
                      t0[i:i + 1], t1[i:i + 1], *args)
        assert alone.t_hit[0] == together.t_hit[i]
        assert alone.status[0] == together.status[i]


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_rays_from_inside_the_box_agree_with_plain_intervals(seed):
    """Origins inside the box take the mean-value form (secondary rays do)."""
    rng = np.random.default_rng(seed)
    fast, plain = fast_and_plain(rng)
    o = rng.uniform(-0.8, 0.8, (256, 3))
    d = rng.normal(size=(256, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    t_fast = fast.intersect(o, d, np.inf)
    t_plain = plain.intersect(o, d, np.inf)
    assert np.array_equal(np.isinf(t_fast), np.isinf(t_plain))
    hit = np.isfinite(t_fast)
    assert hit.sum() > 10
    assert np.all(np.abs(t_fast[hit] - t_plain[hit]) <= fast.eps)


def test_chunk_width_and_threads_do_not_change_a_hit():
    """Chunks of any width, dealt to any number of threads, give every ray the same hit,
    bit for bit (a ray's march depends only on its own pieces)."""
    rng = np.random.default_rng(5)
    surf = ImplicitSurface(trace_scalar(random_field(rng)), [-1.5] * 3, [1.5] * 3)
    o, d = camera_rays(rng, 2500)
    t0, t1 = np.full(len(o), 1.0), np.full(len(o), 5.0)
    vt, gt = surf.value_tape, surf.grad_tape
    tapes = k.Tapes(vt.code, vt.consts, vt.nregs, int(vt.outs[0]), gt.code, gt.consts,
                    gt.nregs, gt.outs)
    ref = march(vt, gt, True, o, d, t0, t1, surf.eps, surf.REFINE, surf.MAX_STEPS)
    assert 0 < np.count_nonzero(ref.t_hit < np.inf) < len(o)
    for width, threads in ((k.CHUNK, 1), (1024, 3), (300, 2)):
        res = k.Results(np.empty(len(o)), np.empty(len(o), np.int8), np.empty(len(o), np.int8))
        scratch = k.new_scratch(vt.nregs, gt.nregs, width, threads)
        k._march(tapes, k.Rays(o, d, t0, t1), res, scratch, True, True, surf.eps, np.inf,
                 surf.REFINE, surf.MAX_STEPS, 0.0)
        assert np.array_equal(res.t_hit, ref.t_hit)
        assert np.array_equal(res.status, ref.status)
