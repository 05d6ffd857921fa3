"""Blends: the paper's Ricci macro (Fig. 5), bump R-unions, smooth minima."""

import math

import numpy as np
import pytest

import fray.fields as ff
from fray.expr import compile_tape, gradient
from fray.expr.kernels import eval_points

RNG = np.random.default_rng(5)
P = RNG.uniform(-3, 3, size=(3, 20000))
CYLX = ff.quadric_cylinder("x")  # the paper's cylx = y² + z² - 1
CYLY = ff.quadric_cylinder("y")  # cyly = x² + z² - 1
CREASE = (1.05, 1.05, 0.3)  # outside both cylinders, next to where they meet


def test_paper_blend_is_the_macro_literally():
    k = 1.7
    f = ff.paper_blend(CYLX, CYLY, k)
    g1, g2 = P[1] ** 2 + P[2] ** 2 - 1 + 1, P[0] ** 2 + P[2] ** 2 - 1 + 1
    with np.errstate(divide="ignore"):
        ref = np.power(np.power(g1, -k) + np.power(g2, -k), -1 / k) + 1
    np.testing.assert_allclose(f(P), ref, rtol=1e-13)


def test_paper_blend_sign_convention_on_fig5_cylinders():
    """The macro's `+ 1` puts its surface at 2; `blend` is the same solid, negative inside."""
    paper = ff.paper_blend(CYLX, CYLY, 1.7)
    bl = ff.blend(CYLX, CYLY, 1.7)
    # far from the crossing the blend is the cylinder x: its surface y² + z² = 1
    assert paper(20.0, 1.0, 0.0) == pytest.approx(2.0, abs=1e-4)
    assert bl(20.0, 1.0, 0.0) == pytest.approx(0.0, abs=1e-4)
    assert bl(20.0, 0.99, 0.0) < 0 < bl(20.0, 1.01, 0.0)
    # on an axis: deep inside; far from both: outside
    assert bl(5.0, 0.0, 0.0) < 0 and paper(5.0, 0.0, 0.0) < 2
    assert bl(3.0, 3.0, 3.0) > 0 and paper(3.0, 3.0, 3.0) > 2
    # the fillet: outside the plain union, inside the blend
    assert min(CYLX(*CREASE), CYLY(*CREASE)) > 0
    assert bl(*CREASE) < 0 and paper(*CREASE) < 2
    # the same solid: paper thresholded at 2 is the blend
    np.testing.assert_allclose(ff.threshold(paper, 2.0)(P), bl(P), atol=1e-12)
    union = np.minimum(CYLX(P), CYLY(P)) <= 0
    assert np.all(bl(P)[union] <= 1e-12)  # the blend contains the union


def test_ricci_on_surface_one_fields():
    g1 = lambda x, y, z: x * x + y * y + z * z  # noqa: E731  (surface value 1: unit sphere)
    far = lambda x, y, z: 1e6 + 0 * x  # noqa: E731
    r = ff.ricci(g1, far, 2.0)
    pts = RNG.uniform(-1.5, 1.5, size=(3, 100))
    np.testing.assert_allclose(r(pts), g1(*pts), rtol=1e-6)
    # deep inside (negative values) is clamped: still inside, not NaN
    neg = ff.ricci(lambda x, y, z: -1.0 + 0 * x, g1, 2.0)
    assert neg(0.5, 0, 0) == 0.0
    with pytest.raises(ValueError):
        ff.ricci(g1, g1, 0.0)


def test_bump_union_fills_the_crease():
    a, b = ff.sphere((-0.9, 0, 0), 1.0), ff.sphere((0.9, 0, 0), 1.0)
    crease = (0.0, 0.5, 0.0)  # outside both spheres, near their intersection circle
    assert min(a(*crease), b(*crease)) > 0
    bu = ff.bump_union(a, b, 0.3, 0.5, 0.5)
    gu = ff.gauss_union(a, b, 0.3, 0.5, 0.5)
    assert bu(*crease) < 0 and gu(*crease) < 0
    assert ff.bump_union(a, b, -0.3)(0.0, 0.44, 0.0) > 0  # a0 < 0 cuts a groove instead
    np.testing.assert_allclose(ff.bump_union(a, b, 0.0)(P), ff.r_union(a, b)(P), atol=1e-15)
    u = np.minimum(a(P), b(P))
    for f in (bu, gu):
        assert np.all(f(P)[u < 0] < 0)  # everything inside the union stays inside
        assert np.all(f(P)[u > 1.0] > 0)  # far away stays outside
        assert f.bounds is None


def test_bump_intersection_rounds_the_edge():
    a, b = ff.box((-1, -1, -1), (1, 1, 1)), ff.plane((0, 1, 0), 0.0)
    bi = ff.bump_intersection(a, b, 0.2, 0.2, 0.2)
    edge = (0.97, -0.03, 0.0)  # inside the sharp intersection, at its edge
    assert max(a(*edge), b(*edge)) < 0 < bi(*edge)
    assert bi.bounds == (a & b).bounds
    gi = ff.gauss_intersection(a, b, 0.2, 0.2, 0.2)
    assert gi(*edge) > 0
    inside = np.maximum(a(P), b(P)) > 0
    assert np.all(bi(P)[inside] > 0) and np.all(gi(P)[inside] > 0)
    d = ff.bump_difference(a, ff.plane((0, -1, 0), 0.0), 0.2, 0.2, 0.2)
    np.testing.assert_allclose(d(P), bi(P), atol=1e-12)
    assert ff.gauss_difference(a, b, 0.2).bounds == a.bounds


@pytest.mark.parametrize("kind", ["smooth", "exp"])
def test_smooth_minima(kind):
    union = getattr(ff, f"{kind}_union")
    inter = getattr(ff, f"{kind}_intersection")
    diff = getattr(ff, f"{kind}_difference")
    a, b, k = ff.sphere((-0.8, 0, 0), 1.0), ff.sphere((0.8, 0, 0), 1.0), 0.4
    m = np.minimum(a(P), b(P))
    su = union(a, b, k)(P)
    gap = k / 4 if kind == "smooth" else k * math.log(2)
    assert np.all(su <= m + 1e-12) and np.all(su >= m - gap - 1e-12)
    M = np.maximum(a(P), b(P))
    si = inter(a, b, k)(P)
    assert np.all(si >= M - 1e-12) and np.all(si <= M + gap + 1e-12)
    sd = diff(a, b, k)(P)
    D = np.maximum(a(P), -b(P))
    assert np.all(sd >= D - 1e-12)
    if kind == "smooth":
        far = np.abs(a(P) - b(P)) >= k
        np.testing.assert_allclose(su[far], m[far], atol=1e-12)
    f = union(a, b, k)
    assert f.bounds is None
    assert inter(a, b, k).bounds == (a & b).bounds and diff(a, b, k).bounds == a.bounds
    g = eval_points(compile_tape(gradient(f.expr)), P)
    assert np.nanmax(np.linalg.norm(g, axis=0)) <= 1.0 + 1e-9


def test_exp_union_does_not_overflow():
    big = lambda x, y, z: -1e4 + 0 * x  # noqa: E731
    v = ff.exp_union(big, lambda x, y, z: 1e4 + 0 * x, 0.01)(0.0, 0.0, 0.0)
    assert v == pytest.approx(-1e4)
