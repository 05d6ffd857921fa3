"""The slope bound (`implicit_monotone._slope_free`): a piece the monotone test left is
proven free when F's end values and the ∇F·d enclosure keep F off 0 over it.  Rays that
graze a sphere's silhouette by a known margin, inside or outside, against the analytic
answer (a bound that called a dipping piece free would miss the shallow chords), and
`_slope_floor` itself against F sampled densely on random pieces."""

import numpy as np

import fray
from fray.engine.implicit import ImplicitSurface
from fray.engine.implicit_monotone import _slope_floor
from fray.expr import trace_scalar

R = 0.5  # the spheres' radius


def grazing_rays(rng, centre, gaps):
    """A ray per gap g: random direction, passing the centre at distance R + g (g < 0:
    a chord of depth -g) at t = 3.  Returns origins, directions, closest distances."""
    n = len(gaps)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    u = rng.normal(size=(n, 3))
    u -= np.sum(u * d, axis=1, keepdims=True) * d
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    b = R + gaps
    return centre + b[:, None] * u - 3.0 * d, d, b


def test_grazing_rays_hit_shallow_chords_and_miss_near_passes():
    rng = np.random.default_rng(7)
    eps_gap = np.geomspace(1e-7, 3e-3, 200)
    gaps = np.concatenate([-eps_gap, eps_gap])
    centre = np.array([0.1, -0.2, 0.15])
    c2 = centre + [0.6, 0.0, 0.0]
    ball = lambda x, y, z, c, r: fray.sqrt(  # noqa: E731
        (x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2) - r
    # a ball, and the ball with a second one bulging from its side (min: a crease, where
    # the gradient tape's enclosure is the hull of both gradients)
    for second, field in ((False, lambda x, y, z: ball(x, y, z, centre, R)),
                          (True, lambda x, y, z: fray.min(ball(x, y, z, centre, R),
                                                          ball(x, y, z, c2, 0.2)))):
        surf = ImplicitSurface(trace_scalar(field), [-1.0] * 3, [1.0] * 3)
        o, d, b = grazing_rays(rng, centre, gaps)
        t = surf.intersect(o, d, np.inf)
        entry = 3.0 - np.sqrt(np.maximum(R * R - b * b, 0.0))
        # rays that pass the second ball (or its crease with the first) are not checked
        v = c2 - o
        off = np.linalg.norm(v - np.sum(v * d, axis=1, keepdims=True) * d, axis=1)
        keep = off > 0.25 if second else np.ones(len(o), dtype=bool)
        assert keep.sum() > 100
        chord = (gaps < 0) & keep
        # every chord is longer than eps (depth >= 1e-7: 2 sqrt(2 R 1e-7) ~ 9 eps), so a
        # march that proves what it skips cannot step over it
        assert np.all(np.isfinite(t[chord]))
        assert np.all(np.abs(t[chord] - entry[chord]) <= surf.eps)
        assert np.all(np.isinf(t[(gaps > 0) & keep]))
        assert np.all(surf.value(o[chord] + t[chord, None] * d[chord]) >= 0.0)


def test_slope_floor_is_below_the_sampled_minimum():
    """Random smooth F on [0, w] (a quadratic plus a sine): with [dl, dh] the sampled
    range of F' (which holds 0), the floor is never above F's sampled minimum; and it
    is not vacuous: it proves some pieces free."""
    rng = np.random.default_rng(11)
    proved = 0
    for _ in range(2000):
        w = 10.0 ** rng.uniform(-4, 0)
        tau = np.linspace(0.0, w, 2001)
        a, c = rng.uniform(-1, 1), rng.uniform(0, 4)
        amp, k = rng.uniform(0, 0.1), rng.uniform(1, 30)
        m = rng.uniform(0, w)
        f = 1e-3 * rng.uniform(-1, 3) + c * (tau - m) ** 2 + a * 1e-3 * (tau - m) \
            + amp * w * np.sin(k * tau / w)
        df = 2 * c * (tau - m) + a * 1e-3 + amp * k * np.cos(k * tau / w)
        dl, dh = min(df.min(), 0.0), max(df.max(), 0.0)
        # the sampled range only nearly encloses F' between samples: widen it
        pad = 1e-3 * (dh - dl) + 1e-12
        floor = _slope_floor(f[0], f[-1], dl - pad, dh + pad, w)
        assert floor <= f.min() + 1e-15
        proved += floor > 0.0
    assert proved > 50
