"""Curves: the paper's constructors, lifted arithmetic, transforms, exact derivatives."""

import math

import numpy as np
import pytest

from fray.expr import AX, AY, AZ, Vec, compile_tape, trace_vector, var
from fray.expr import cos as fcos
from fray.expr import rotate as vrotate
from fray.expr.kernels import eval_points
from fray.geometry.curves import (
    Curve,
    catrom,
    circle,
    crotate,
    cubic,
    derivative,
    helix,
    on_surface,
    polyline,
    quad,
    rotate,
    scale,
    segment,
    spiral,
    square,
    torus_knot,
    transl1,
    translate,
)
from fray.geometry.surfaces import torus

P = [(0.0, 0.0, 0.0), (1.0, 2.0, 0.5), (3.0, 1.0, -1.0), (4.0, 3.0, 2.0), (6.0, 0.0, 1.0)]


def fd(curve, t, h=1e-6):
    return (curve.points(t + h) - curve.points(t - h)) / (2 * h)


def traced_points(curve, t):
    """Evaluate a curve through tracing and the numba tape: the render path."""
    tape = compile_tape(trace_vector(curve, (var("t"),)), variables=("t",))
    return eval_points(tape, np.atleast_1d(t)[None]).T


# -- constructors ----------------------------------------------------------------------


def test_quad_passes_through_its_three_knots():
    pm, p0, p1 = np.array(P[:3])
    q = quad(pm, p0, p1)
    np.testing.assert_allclose(q.points(np.array([-1.0, 0.0, 1.0])), [pm, p0, p1], atol=1e-12)


def test_cubic_passes_through_p0_p1_with_catmull_rom_tangents():
    pm, p0, p1, p2 = np.array(P[:4])
    c = cubic(pm, p0, p1, p2)
    np.testing.assert_allclose(c.points(np.array([0.0, 1.0])), [p0, p1], atol=1e-12)
    d = derivative(c)
    np.testing.assert_allclose(d.points(0.0), 0.5 * (p1 - pm), atol=1e-12)
    np.testing.assert_allclose(d.points(1.0), 0.5 * (p2 - p0), atol=1e-12)


def test_cubic_reproduces_straight_lines():
    pts = [np.array([k, 2.0 * k, -k]) for k in range(-1, 3)]
    c = cubic(*pts)
    t = np.linspace(0, 1, 11)
    np.testing.assert_allclose(c.points(t), np.outer(t, [1.0, 2.0, -1.0]), atol=1e-12)


def test_segment_endpoints():
    s = segment((1, 2, 3), (4, 5, 6))
    np.testing.assert_allclose(s.points(np.array([0.0, 0.5, 1.0])),
                               [[1, 2, 3], [2.5, 3.5, 4.5], [4, 5, 6]])


def test_catrom_interpolates_its_points():
    c = catrom(P)
    assert c.domain == (0.0, 4.0)
    np.testing.assert_allclose(c.points(np.arange(5.0)), P, atol=1e-12)
    np.testing.assert_allclose(traced_points(c, np.arange(5.0)), P, atol=1e-12)


def test_catrom_is_c1_at_the_joints():
    c, d = catrom(P), derivative(catrom(P))
    for k in (1.0, 2.0, 3.0):
        left, right = d.points(k - 1e-9), d.points(k + 1e-9)
        np.testing.assert_allclose(left, right, atol=1e-6)
        a, b = c.points(k - 1e-9), c.points(k + 1e-9)
        np.testing.assert_allclose(a, b, atol=1e-7)


def test_catrom_uses_the_papers_end_extrapolation():
    lp = [np.array(p) for p in P]
    pm = quad(lp[2], lp[1], lp[0])(2.0)
    first = cubic(pm, lp[0], lp[1], lp[2])
    t = np.linspace(0, 1, 7)
    np.testing.assert_allclose(catrom(P).points(t), first.points(t), atol=1e-12)


def test_closed_catrom_wraps_smoothly():
    c = catrom(P[:4], closed=True)
    assert c.closed and c.domain == (0.0, 4.0)
    np.testing.assert_allclose(c.points(4.0), P[0], atol=1e-12)
    d = derivative(c)
    np.testing.assert_allclose(d.points(1e-9), d.points(4.0 - 1e-9), atol=1e-6)


def test_derivative_matches_finite_differences():
    c = catrom(P)
    t = np.array([0.3, 1.7, 2.5, 3.9])
    np.testing.assert_allclose(derivative(c).points(t), fd(c, t), atol=1e-6)


def test_polyline_and_square_on_numbers_arrays_and_traced():
    pl = polyline(P[:3])
    assert pl.domain == (0.0, 2.0) and pl.creases == (1.0,)
    np.testing.assert_allclose(pl.points(1.5), 0.5 * (np.array(P[1]) + P[2]))
    sq = square(2.0)
    corners = [(1, -1, 0), (1, 1, 0), (-1, 1, 0), (-1, -1, 0), (1, -1, 0)]
    t = np.arange(5.0)
    np.testing.assert_allclose(sq.points(t), corners, atol=1e-12)
    np.testing.assert_allclose(tuple(sq(2.5)), (-1, 0, 0))
    t = np.linspace(0, 4, 33)
    np.testing.assert_allclose(traced_points(sq, t), sq.points(t), atol=1e-12)
    assert sq.closed and sq.creases == (0.0, 1.0, 2.0, 3.0)
    np.testing.assert_allclose(sq.points(4.5), sq.points(0.5))  # closed curves wrap


def test_circle_spiral_helix():
    t = np.linspace(0, 2 * math.pi, 9)
    c = circle(2.0).points(t)
    np.testing.assert_allclose(np.linalg.norm(c, axis=1), 2.0)
    s = spiral(1.0, 0.5).points(t)
    np.testing.assert_allclose(s[:, 2], 0.5 * t)
    h = helix(1.0, 3.0, turns=2)
    assert h.domain[1] == pytest.approx(4 * math.pi)
    np.testing.assert_allclose(h.points(h.domain[1]), [1.0, 0.0, 6.0], atol=1e-12)


def test_the_papers_knot_is_a_torus_knot():
    knot = on_surface(torus(2.0, 0.8), lambda t: 2 / 3 * t, lambda t: t, (0.0, 6 * math.pi))
    assert knot.closed
    u = np.linspace(0, 2 * math.pi, 50)
    np.testing.assert_allclose(knot.points(3 * u), torus_knot(3, 2, 2.0, 0.8).points(u),
                               atol=1e-12)


# -- lifted arithmetic and transforms --------------------------------------------------


def test_lifted_arithmetic():
    a, b = circle(1.0), spiral(1.0, 0.2)
    t = np.linspace(0, 6, 13)
    pa, pb = a.points(t), b.points(t)
    np.testing.assert_allclose((a + b).points(t), pa + pb)
    np.testing.assert_allclose((a - b).points(t), pa - pb)
    np.testing.assert_allclose((2 * a).points(t), 2 * pa)
    np.testing.assert_allclose((a * 2).points(t), 2 * pa)
    np.testing.assert_allclose((a / 4).points(t), pa / 4)
    np.testing.assert_allclose((-a).points(t), -pa)
    np.testing.assert_allclose((a + (1, 2, 3)).points(t), pa + [1, 2, 3])
    np.testing.assert_allclose(((1, 2, 3) - a).points(t), [1, 2, 3] - pa)
    np.testing.assert_allclose((a * Vec(1, 2, 3)).points(t), pa * [1, 2, 3])
    np.testing.assert_allclose((a * (lambda t: t)).points(t), pa * t[:, None])
    assert (a + a).closed and not (a + b).closed
    with pytest.raises(TypeError, match="add a vector"):
        a + 1.0


def test_lifted_curves_stay_traceable():
    c = 2 * circle(1.0) + spiral(0.5, 0.1) - (0, 0, 1)
    t = np.linspace(0, 6, 7)
    np.testing.assert_allclose(traced_points(c, t), c.points(t), atol=1e-12)


def test_transforms():
    c = circle(1.0)
    t = np.linspace(0, 6, 7)
    p = c.points(t)
    np.testing.assert_allclose(translate(c, (0, 0, 2)).points(t), p + [0, 0, 2])
    np.testing.assert_allclose(scale(c, 3).points(t), 3 * p)
    np.testing.assert_allclose(scale(c, (1, 2, 3)).points(t), p * [1, 2, 3])
    r = rotate(c, AX, 90).points(t)  # y goes to z
    np.testing.assert_allclose(r, np.stack([p[:, 0], 0 * t, p[:, 1]], 1), atol=1e-12)
    np.testing.assert_allclose(crotate(c, AX, 90).points(t), r, atol=1e-12)
    np.testing.assert_allclose(transl1(c, AY, 2.5).points(t), p + [0, 2.5, 0])
    assert transl1(c, AY, 1).closed


def test_angles_are_degrees_unless_given_as_radians():
    """Degrees as typed (90 is exactly pi/2 after conversion); radians= passes through."""
    c, t = circle(1.0), np.linspace(0, 6, 7)
    for f in (rotate, crotate):
        np.testing.assert_array_equal(f(c, AZ, 90).points(t),
                                      f(c, AZ, radians=math.pi / 2).points(t))
        np.testing.assert_allclose(f(c, AZ, 180).points(t), -c.points(t) * [1, 1, -1],
                                   atol=1e-12)
        with pytest.raises(TypeError, match="exactly one"):
            f(c, AZ, 90, radians=1.0)
        with pytest.raises(TypeError, match="exactly one"):
            f(c, AZ)
    assert vrotate(Vec(1.0, 0.0, 0.0), AZ, 90).y == 1.0
    np.testing.assert_allclose(tuple(vrotate((1.0, 0.0, 0.0), AZ, 30)),
                               (math.sqrt(3) / 2, 0.5, 0.0), atol=1e-15)


def test_derivatives_are_exact_and_compose():
    c = spiral(2.0, 0.5)
    t = np.linspace(0, 5, 11)
    d, dd = derivative(c), derivative(derivative(c))
    np.testing.assert_allclose(d.points(t), np.stack(
        [-2 * np.sin(t), 2 * np.cos(t), 0.5 + 0 * t], 1), atol=1e-12)
    np.testing.assert_allclose(dd.points(t), np.stack(
        [-2 * np.cos(t), -2 * np.sin(t), 0 * t], 1), atol=1e-12)
    assert d.points(np.zeros((2, 3))).shape == (2, 3, 3)
    assert isinstance(d(0.5).x, float)
    assert derivative(c) is d  # cached


def test_untraceable_curve_gets_a_clear_error():
    c = Curve(lambda t: Vec(math.cos(t), 0.0, 0.0), name="mathcos")
    with pytest.raises(TypeError, match="mathcos.*cannot be traced"):
        derivative(c)
    ok = Curve(lambda t: Vec(fcos(t), 0.0, 0.0))
    assert derivative(ok)(math.pi / 2).x == pytest.approx(-1.0)


# -- bad input -------------------------------------------------------------------------


def test_bad_input():
    with pytest.raises(ValueError, match="zero length"):
        crotate(circle(1.0), (0, 0, 0), 1.0)
    with pytest.raises(ValueError, match="zero length"):
        rotate(circle(1.0), (0, 0, 0), 1.0)
    with pytest.raises(ValueError, match="at least 3"):
        catrom(P[:2])
    with pytest.raises(ValueError, match="finite"):
        quad((0, 0, 0), (math.nan, 0, 0), (1, 1, 1))
    with pytest.raises(ValueError, match="empty"):
        Curve(lambda t: Vec(t, t, t), domain=(1.0, 1.0))
    bad = Curve(lambda t: (t, t), name="flat")
    with pytest.raises(ValueError, match="'flat' returned 2 components"):
        bad.points(np.zeros(4))
    wrong = Curve(lambda t: Vec(np.zeros(3), 0.0, 0.0), name="wrong")
    with pytest.raises(ValueError, match="'wrong'"):
        wrong.points(np.zeros(5))
    assert AZ.z == 1.0
