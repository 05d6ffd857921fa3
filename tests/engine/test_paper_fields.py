"""The paper's screw (Fig. 4) and blend (Fig. 5) against a brute-force reference march.

The reference walks every ray in tiny fixed steps (no intervals, no step control),
brackets the first sign change and bisects it; where it disagrees with the tracer on
hit/miss it is rerun ten times finer on those rays, then ten times finer again, so
thin grazing hits (a chord of 3e-5 on the screw, below the tracer's eps, which some
partitions of the ray catch) are judged by a denser reference, never by the tracer
itself.
"""

import numpy as np
import pytest

from fray.engine.implicit import ImplicitSurface, TraceStats
from fray.expr import trace_scalar
from fray.expr.kernels import eval_points
from fray.scene.loader import load_scene

W, H = 320, 240


def _primary_rays(scene):
    return scene.camera.pixel_rays(W, H)


def _brute(surface, o, d, step):
    """First root along each ray by fixed steps of `step`, then 60 bisections."""
    from fray.engine.clip_kernels import clip_and_gather

    n = len(o)
    t0, t1 = np.empty(n), np.empty(n)  # each ray's part inside the box (the slab test)
    gathered = (np.empty((n, 3)), np.empty((n, 3)), np.empty(n), np.empty(n),
                np.empty(n, dtype=np.int64))
    clip_and_gather(np.ascontiguousarray(o), np.ascontiguousarray(d), np.zeros(0, np.int64),
                    False, surface.lo, surface.hi, np.array([np.inf]), t0, t1, *gathered)
    lo, hi = np.full(n, np.nan), np.full(n, np.nan)  # bracket of the first sign change
    live = np.nonzero(t1 > t0)[0]
    ta = t0[live].copy()
    fa = surface.value(o[live] + ta[:, None] * d[live])
    while len(live):
        tb = np.minimum(ta + step, t1[live])
        fb = surface.value(o[live] + tb[:, None] * d[live])
        cross = ((fa <= 0) != (fb <= 0)) & np.isfinite(fa) & np.isfinite(fb)
        lo[live[cross]], hi[live[cross]] = ta[cross], tb[cross]
        keep = ~cross & (tb < t1[live])
        live, ta, fa = live[keep], tb[keep], fb[keep]
    k = np.nonzero(np.isfinite(lo))[0]
    a, b = lo[k], hi[k]
    inside_a = surface.value(o[k] + a[:, None] * d[k]) <= 0
    for _ in range(60):  # all bracketed rays at once
        m = 0.5 * (a + b)
        same = (surface.value(o[k] + m[:, None] * d[k]) <= 0) == inside_a
        a, b = np.where(same, m, a), np.where(same, b, m)
    t_hit = np.full(n, np.inf)
    t_hit[k] = a
    return t_hit


@pytest.mark.parametrize("name", ["screw", "blend"])
def test_paper_field_matches_brute_force(name):
    scene, _ = load_scene(name)
    field = scene.objects[0].shape.field
    surf = ImplicitSurface(trace_scalar(field), (-3.0, -3.0, -3.0), (3.0, 3.0, 3.0), name)
    o, d = _primary_rays(scene)
    stats = TraceStats()
    t = surf.intersect(o, d, np.inf, stats)
    ref = _brute(surf, o, d, step=4e-3)
    for step in (4e-4, 4e-5):  # judge disagreements by a reference ten times denser
        with np.errstate(invalid="ignore"):  # inf - inf where both miss
            differ = (np.isfinite(t) != np.isfinite(ref)) | (np.abs(t - ref) > 1e-3)
        if differ.any():
            ref[differ] = _brute(surf, o[differ], d[differ], step=step)
    assert stats.step_limit == 0
    assert np.array_equal(np.isfinite(t), np.isfinite(ref)), \
        f"{np.count_nonzero(np.isfinite(t) != np.isfinite(ref))} pixels disagree on hit/miss"
    both = np.isfinite(t)
    assert both.mean() > 0.1  # the object covers the frame
    assert np.max(np.abs(t[both] - ref[both])) < 1e-3
    # the depth is a root: |F| tiny at the reported points
    p = o[both] + t[both, None] * d[both]
    assert np.max(np.abs(eval_points(surf.value_tape, p.T)[0])) < 1e-3
