"""Deformations: contravariant substitution, the paper's torsion, Newton inversion."""

import math

import numpy as np
import pytest

import fray.fields as ff
from fray import expr as fe
from fray.expr import compile_tape
from fray.expr.kernels import eval_points

RNG = np.random.default_rng(3)
P = RNG.uniform(-2.5, 2.5, size=(3, 5000))


def traced(f, P):
    return eval_points(compile_tape([f.expr]), P)[0]


def assert_contains(f, n=60000, margin=1.0):
    lo, hi = (np.array(c)[:, None] for c in f.bounds)
    Q = RNG.uniform(lo - margin, hi + margin, size=(3, n))
    inside = f(Q) <= 0
    assert inside.any()
    assert np.all((Q[:, inside] >= lo - 1e-9) & (Q[:, inside] <= hi + 1e-9))


def test_torsion_is_the_papers_formula():
    bbox = lambda x, y, z: fe.max(fe.abs(x) - 1, fe.abs(z) - 1)  # noqa: E731
    p = 1.4
    x, y, z = P
    ref = np.maximum(np.abs(x * np.cos(p * y) + z * np.sin(p * y)) - 1,
                     np.abs(-x * np.sin(p * y) + z * np.cos(p * y)) - 1)
    screw = ff.torsion(p, bbox)
    np.testing.assert_array_equal(screw(P), ref)
    np.testing.assert_array_equal(ff.torsion(p, ff.extruded_square())(P), ref)
    np.testing.assert_allclose(traced(screw, P), ref, rtol=1e-13, atol=1e-13)
    assert screw.bounds is None


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_twist_turns_cross_sections(axis):
    i = "xyz".index(axis)
    b = ff.box((-1, -1, -1), (1, 1, 1)).scale([0.3 if j != i else 2.0 for j in range(3)])
    tw = ff.twist(b, 0.7, axis)
    # the cross-section at height t is the solid turned by -0.7 t about the axis
    # (right-handed angles; the paper's Torsion turns clockwise seen from +axis)
    t = 1.3
    q = np.array([0.2, 0.1, -0.25])
    q[i] = t
    turned = ff.rotate(b, axis, -math.degrees(0.7 * t))
    assert tw(*q) == pytest.approx(turned(*q), abs=1e-12)
    assert_contains(tw)


def test_translate_rotate_scale():
    s = ff.sphere(radius=1.0)
    t = s.translate((1, 2, 3))
    assert t(1, 2, 3) == -1.0 and t.bounds == ((0.0, 1.0, 2.0), (2.0, 3.0, 4.0))
    r = ff.sphere((1, 0, 0), 0.5).rotate("z", 90)
    assert r(0, 1, 0) == pytest.approx(-0.5)  # right-handed: +x goes to +y
    lo, hi = r.bounds
    np.testing.assert_allclose(lo, (-0.5, 0.5, -0.5), atol=1e-12)
    np.testing.assert_allclose(hi, (0.5, 1.5, 0.5), atol=1e-12)
    b = ff.box((0, 0, 0), (2, 1, 1)).rotate((1, 1, 1), 33)
    assert_contains(b)
    big = s.scale(2.0)
    np.testing.assert_allclose(big(P), ff.sphere(radius=2.0)(P), atol=1e-12)  # still a distance
    squash = s.scale((2, 1, 0.5))
    level = (P[0] / 2) ** 2 + P[1] ** 2 + (P[2] / 0.5) ** 2
    clear = np.abs(level - 1) > 1e-9
    np.testing.assert_array_equal(squash(P)[clear] <= 0, level[clear] <= 1)
    A, B = P[:, :2500], P[:, 2500:]
    assert np.all(np.abs(squash(A) - squash(B)) <= np.linalg.norm(A - B, axis=0) + 1e-12)
    assert squash.bounds == ((-2.0, -1.0, -0.5), (2.0, 1.0, 0.5))
    assert s.scale(-1).bounds == s.bounds
    with pytest.raises(ValueError):
        s.scale(0)


def test_bend_keeps_lengths_along_the_axis():
    bar = ff.box((-2, -0.1, -0.1), (2, 0.1, 0.1))
    k = 0.5
    bent = ff.bend(bar, k)
    R = 1 / k
    for s in (-1.9, -1.0, 0.0, 0.7, 1.9):  # arc length s along the bent centre line
        on_arc = (R * math.sin(s / R), R * (1 - math.cos(s / R)), 0.0)
        assert bent(*on_arc) == pytest.approx(-0.1, abs=1e-12)
    assert bent(2.5, 0.0, 0.0) > 0  # the straight bar's end is no longer there
    # contravariance: the field at the image of a point is the field at the point
    U = RNG.uniform(-1.5, 1.5, size=(3, 500))
    r, th = R - U[1], U[0] / R
    img = np.stack([r * np.sin(th), R - r * np.cos(th), U[2]])
    np.testing.assert_allclose(bent(img), bar(U), atol=1e-12)
    assert_contains(bent)
    down = ff.bend(bar, -k)
    assert down(R * math.sin(1.0 / R), -R * (1 - math.cos(1.0 / R)), 0) == pytest.approx(-0.1)
    assert ff.bend(bar, 0) is bar


def test_taper_and_elongate():
    c = ff.cylinder((0, 0, 0), (0, 2, 0), 1.0)
    t = ff.taper(c, -0.25, "y")  # radius 1 at y = 0 down to 0.5 at y = 2
    assert t(0.99, 0.01, 0) < 0 < t(1.01, 0.01, 0)
    assert t(0.49, 1.99, 0) < 0 < t(0.51, 1.99, 0)
    assert_contains(t)
    e = ff.sphere(radius=1.0).elongate((1, 0, 0))
    np.testing.assert_allclose(e(P), ff.capsule((-1, 0, 0), (1, 0, 0), 1.0)(P), atol=1e-12)
    assert e.bounds == ((-2.0, -1.0, -1.0), (2.0, 1.0, 1.0))


def test_repeat_is_the_distance_to_all_copies():
    s = ff.sphere((0.1, 0, 0), 0.3)
    rep = ff.repeat(s, (1.0, 0.0, 1.0))
    centres = np.array([(i + 0.1, 0.0, k) for i in range(-6, 7) for k in range(-6, 7)])
    Q = RNG.uniform(-3, 3, size=(3, 3000))
    ref = np.min(np.linalg.norm(Q.T[:, None, :] - centres[None], axis=2), axis=1) - 0.3
    np.testing.assert_allclose(rep(Q), ref, atol=1e-12)
    np.testing.assert_allclose(traced(rep, Q), ref, atol=1e-12)
    assert rep.bounds is None
    few = ff.repeat(s, (1.0, 0.0, 0.0), count=2)
    line = np.array([(i + 0.1, 0.0, 0.0) for i in range(-2, 3)])
    ref = np.min(np.linalg.norm(Q.T[:, None, :] - line[None], axis=2), axis=1) - 0.3
    np.testing.assert_allclose(few(Q), ref, atol=1e-12)
    np.testing.assert_allclose(few.bounds[0], (-2.2, -0.3, -0.3), atol=1e-12)
    np.testing.assert_allclose(few.bounds[1], (2.4, 0.3, 0.3), atol=1e-12)


def test_shell_displace_offset_threshold():
    s = ff.sphere(radius=1.0)
    sh = s.shell(0.1)
    assert sh(0, 0, 0) > 0 and sh(1.05, 0, 0) < 0
    d = s.displace(fe.noise, 0.1)
    np.testing.assert_allclose(d(P), s(P) + 0.1 * fe.noise(*P), atol=1e-15)
    o = s.offset(0.5)
    assert o(1.4, 0, 0) < 0 and o.bounds is None
    assert s.offset(-0.5).bounds == s.bounds
    # POV-Ray isosurface { function { F } threshold 0.5 }: inside is where F < 0.5
    g = lambda x, y, z: x * x + y * y + z * z  # noqa: E731
    th = ff.threshold(g, 0.25)
    assert th(0.4, 0, 0) < 0 < th(0.6, 0, 0)
    inv = ff.threshold(g, 0.25, inverse=True)
    assert inv(0.4, 0, 0) > 0 > inv(0.6, 0, 0)
    with pytest.raises(ValueError):
        s.shell(0)


def _triangular(x, y, z):
    return x + 0.3 * fe.sin(y), y, z + 0.2 * x * x


def _triangular_inverse(x, y, z):
    u = x - 0.3 * np.sin(y)
    return u, y, z - 0.2 * u * u


def test_deform_inverts_a_map_with_known_inverse():
    f = ff.box((-0.8, -0.5, -0.6), (0.7, 0.9, 0.5), radius=0.1)
    warped = ff.deform(f, _triangular, iterations=8)
    Q = RNG.uniform(-1.5, 1.5, size=(3, 4000))
    ref = f(np.stack(_triangular_inverse(*Q)))
    np.testing.assert_allclose(warped(Q), ref, atol=1e-10)
    np.testing.assert_allclose(traced(warped, Q), ref, atol=1e-10)  # Newton in the tape
    assert_contains(warped)


def test_deform_by_a_twist_matches_twist():
    f = ff.box((-0.5, -1, -0.3), (0.5, 1, 0.3))
    p = 0.6

    def forward(x, y, z):  # turn by +p y: the forward map of twist(f, p)
        c, s = fe.cos(p * y), fe.sin(p * y)
        return x * c - z * s, y, x * s + z * c

    warped = f.deform(forward, iterations=6)
    Q = RNG.uniform(-1.2, 1.2, size=(3, 3000))
    np.testing.assert_allclose(warped(Q), ff.twist(f, p)(Q), atol=1e-10)
    np.testing.assert_allclose(traced(warped, Q), ff.twist(f, p)(Q), atol=1e-10)


def test_methods_mirror_functions():
    s = ff.box((-1, -1, -1), (1, 1, 1), 0.2)
    pairs = [
        (s.twist(0.3), ff.twist(s, 0.3)), (s.bend(0.2), ff.bend(s, 0.2)),
        (s.taper(0.1), ff.taper(s, 0.1)), (s.repeat((3, 0, 0)), ff.repeat(s, (3, 0, 0))),
        (s.threshold(0.1), ff.threshold(s, 0.1)), (s.scale((1, 2, 3)), ff.scale(s, (1, 2, 3))),
    ]
    for a, b in pairs:
        np.testing.assert_array_equal(a(P), b(P))
        assert a.bounds == b.bounds
