"""Primitives: exact distances against independent references, bounds, metadata."""

import numpy as np
import pytest

import fray.fields as ff
from fray.expr import compile_tape, gradient
from fray.expr.kernels import eval_points

RNG = np.random.default_rng(7)


def traced(f, P):
    return eval_points(compile_tape([f.expr]), P)[0]


def grad(f, P):
    return eval_points(compile_tape(gradient(f.expr)), P)


def sd_convex_polygon(px, py, verts):
    """Signed distance to a convex polygon with counter-clockwise vertices (reference)."""
    d = np.full(np.shape(px), np.inf)
    inside = np.ones(np.shape(px), dtype=bool)
    for (ax, ay), (bx, by) in zip(verts, verts[1:] + verts[:1], strict=True):
        ex, ey = bx - ax, by - ay
        wx, wy = px - ax, py - ay
        t = np.clip((wx * ex + wy * ey) / (ex * ex + ey * ey), 0.0, 1.0)
        d = np.minimum(d, np.hypot(wx - t * ex, wy - t * ey))
        inside &= ex * wy - ey * wx >= 0.0
    return np.where(inside, -d, d)


def revolved_reference(P, a, b, ra, rb):
    """Exact distance to the frustum from a (radius ra) to b (radius rb), from its profile."""
    u = (b - a) / np.linalg.norm(b - a)
    d = P - a[:, None]
    t = u @ d
    rho = np.linalg.norm(d - np.outer(u, t), axis=0)
    L = np.linalg.norm(b - a)
    verts = [(-ra, 0.0), (ra, 0.0)] + ([(rb, L), (-rb, L)] if rb > 0 else [(0.0, L)])
    return sd_convex_polygon(rho, t, verts)


def box_reference(P, lo, hi):
    lo, hi = np.asarray(lo, float)[:, None], np.asarray(hi, float)[:, None]
    outside = np.linalg.norm(P - np.clip(P, lo, hi), axis=0)
    inner = np.min(np.minimum(P - lo, hi - P), axis=0)
    return np.where(outside > 0, outside, -inner)


def cloud(n=4000, scale=3.0):
    return RNG.uniform(-scale, scale, size=(3, n))


EXACT = {
    "sphere": ff.sphere((0.2, -0.1, 0.3), 1.3),
    "box": ff.box((-1, -0.5, -0.7), (1.2, 0.5, 0.9)),
    "rounded box": ff.box((-1, -1, -1), (1, 0.5, 1), radius=0.3),
    "cylinder": ff.infinite_cylinder(0.7, (1, 2, 0.5), (0.1, 0.2, 0.3)),
    "capped cylinder": ff.cylinder((0, -1, 0), (0, 1, 0), 0.8),
    "tilted capped cylinder": ff.cylinder((-1, -0.5, 0.2), (1, 1, -0.3), 0.6),
    "cone": ff.cone((0, -1, 0), 1.0, (0, 1, 0), 0.3),
    "tilted cone": ff.cone((0.5, -1, 0), 0.2, (-0.5, 1, 1), 0.9),
    "pointed cone": ff.cone((0, 0, 0), 1.0, (0, 0, 2), 0.0),
    "torus": ff.torus(1.2, 0.3),
    "tilted torus": ff.torus(1.0, 0.4, (1, 1, 0)),
    "plane": ff.plane((1, 2, -1), 0.5),
    "capsule": ff.capsule((-1, 0, 0), (1, 1, 0), 0.4),
    "slab": ff.slab((0, 1, 1), -0.5, 0.7),
}


def test_sphere_values():
    s = ff.sphere((1, 0, 0), 2.0)
    assert s(1, 0, 0) == -2.0
    assert s(4, 0, 0) == 1.0
    assert s(1, 0, 2) == 0.0
    assert s.bounds == ((-1.0, -2.0, -2.0), (3.0, 2.0, 2.0))


def test_box_against_reference():
    P = cloud()
    b = EXACT["box"]
    np.testing.assert_allclose(b(P), box_reference(P, (-1, -0.5, -0.7), (1.2, 0.5, 0.9)),
                               atol=1e-12)
    assert b(0.1, 0, 0.1) == pytest.approx(-0.5)  # nearest face: y = ±0.5
    assert b(3.2, 1.5, 0.9) == pytest.approx(np.hypot(2.0, 1.0))  # nearest: an edge


def test_rounded_box_is_offset_of_inner_box():
    P = cloud()
    r = EXACT["rounded box"]
    ref = box_reference(P, (-0.7, -0.7, -0.7), (0.7, 0.2, 0.7)) - 0.3
    np.testing.assert_allclose(r(P), ref, atol=1e-12)
    assert r.bounds == ((-1.0, -1.0, -1.0), (1.0, 0.5, 1.0))


@pytest.mark.parametrize("name,a,b,ra,rb", [
    ("capped cylinder", (0, -1, 0), (0, 1, 0), 0.8, 0.8),
    ("tilted capped cylinder", (-1, -0.5, 0.2), (1, 1, -0.3), 0.6, 0.6),
    ("cone", (0, -1, 0), (0, 1, 0), 1.0, 0.3),
    ("tilted cone", (0.5, -1, 0), (-0.5, 1, 1), 0.2, 0.9),
    ("pointed cone", (0, 0, 0), (0, 0, 2), 1.0, 0.0),
])
def test_revolved_solids_against_profile_distance(name, a, b, ra, rb):
    P = cloud()
    ref = revolved_reference(P, np.array(a, float), np.array(b, float), ra, rb)
    np.testing.assert_allclose(EXACT[name](P), ref, atol=1e-9)


def test_cone_follows_povray_argument_order():
    c = ff.cone((0, 0, 0), 1.0, (0, 2, 0), 0.5)
    assert c(0.99, 1e-3, 0) < 0 < c(1.01, 1e-3, 0)  # radius 1 at p0
    assert c(0.49, 2.0 - 1e-3, 0) < 0 < c(0.51, 2.0 - 1e-3, 0)  # radius 0.5 at p1
    assert c(0, 2.5, 0) == pytest.approx(0.5)
    assert c(0, -0.25, 0) == pytest.approx(0.25)


def test_infinite_cylinder_and_torus():
    P = cloud()
    u = np.array([1, 2, 0.5]) / np.linalg.norm([1, 2, 0.5])
    d = P - np.array([0.1, 0.2, 0.3])[:, None]
    ref = np.linalg.norm(np.cross(d.T, u), axis=1) - 0.7
    np.testing.assert_allclose(EXACT["cylinder"](P), ref, atol=1e-12)
    rho = np.hypot(P[0], P[2])
    np.testing.assert_allclose(EXACT["torus"](P), np.hypot(rho - 1.2, P[1]) - 0.3, atol=1e-12)
    assert EXACT["torus"].bounds == ((-1.5, -0.3, -1.5), (1.5, 0.3, 1.5))
    assert ff.infinite_cylinder().bounds is None


def test_plane_slab_capsule():
    P = cloud()
    n = np.array([1, 2, -1]) / np.linalg.norm([1, 2, -1])
    np.testing.assert_allclose(EXACT["plane"](P), n @ P - 0.5, atol=1e-12)
    assert ff.plane()(0, -1, 0) == -1.0  # inside is below the normal, as in POV-Ray
    m = np.array([0, 1, 1]) / np.sqrt(2)
    np.testing.assert_allclose(EXACT["slab"](P), np.abs(m @ P - 0.1) - 0.6, atol=1e-12)
    a, b = np.array([-1, 0, 0.0]), np.array([1, 1, 0.0])
    t = np.clip((b - a) @ (P - a[:, None]) / ((b - a) @ (b - a)), 0, 1)
    seg = a[:, None] + np.outer(b - a, t)
    np.testing.assert_allclose(EXACT["capsule"](P), np.linalg.norm(P - seg, axis=0) - 0.4,
                               atol=1e-12)


def test_extruded_square_is_the_papers_bbox():
    P = cloud()
    e = ff.extruded_square()
    np.testing.assert_array_equal(e(P), np.maximum(np.abs(P[0]) - 1, np.abs(P[2]) - 1))
    assert e.bounds is None
    q = ff.quadric_cylinder("x")
    np.testing.assert_array_equal(q(P), P[1] * P[1] + P[2] * P[2] - 1)  # the paper's cylx


@pytest.mark.parametrize("name", sorted(EXACT))
def test_exact_distance_properties(name):
    """|grad F| = 1 and p - F grad F lands on the surface: what an exact distance means."""
    f = EXACT[name]
    P = cloud(1500, 2.5)
    v, g = traced(f, P), grad(f, P)
    np.testing.assert_allclose(v, f(P), rtol=1e-12, atol=1e-12)  # tape == NumPy
    norm = np.linalg.norm(g, axis=0)
    ok = np.isfinite(norm)
    assert ok.mean() > 0.99
    np.testing.assert_allclose(norm[ok], 1.0, atol=1e-9)
    Q = P[:, ok] - v[ok] * g[:, ok]
    assert np.max(np.abs(f(Q))) < 1e-9
    A, B = cloud(2000, 2.5), cloud(2000, 2.5)
    assert np.all(np.abs(f(A) - f(B)) <= np.linalg.norm(A - B, axis=0) * (1 + 1e-12))


@pytest.mark.parametrize("name", [n for n in sorted(EXACT) if EXACT[n].bounds is not None])
def test_bounds_contain_the_solid(name):
    f = EXACT[name]
    lo, hi = (np.array(c)[:, None] for c in f.bounds)
    P = RNG.uniform(lo - 0.5, hi + 0.5, size=(3, 40000))
    inside = f(P) <= 0
    assert inside.any()
    assert np.all((P[:, inside] >= lo - 1e-12) & (P[:, inside] <= hi + 1e-12))


def test_ellipsoid_is_a_proven_bound():
    radii = np.array([1.5, 0.6, 0.3])
    e = ff.ellipsoid(radii, (0.1, 0, 0))
    P = RNG.uniform(-2.5, 2.5, size=(3, 20000))
    q = ((P - np.array([[0.1], [0], [0]])) / radii[:, None])
    level = np.sum(q * q, axis=0)
    v = e(P)
    far = np.abs(level - 1) > 1e-6
    np.testing.assert_array_equal(v[far] <= 0, level[far] <= 1)
    # distance to a dense sample of the surface is >= the true distance >= |F|
    th, ph = np.meshgrid(np.linspace(0, np.pi, 300), np.linspace(0, 2 * np.pi, 600))
    S = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)]).reshape(3, -1)
    S = S * radii[:, None] + np.array([[0.1], [0], [0]])
    assert np.max(np.abs(e(S))) < 1e-12
    T = P[:, :200]
    dist = np.array([np.sqrt(((S - t[:, None]) ** 2).sum(0)).min() for t in T.T])
    assert np.all(np.abs(e(T)) <= dist + 1e-12)
    out = e(T) > 0
    assert np.median(e(T)[out] / dist[out]) > 0.6  # a good bound, not a crude one
    assert e(0.1 + 3.0, 0, 0) == pytest.approx(1.5)  # exact along the axes
    A, B = P[:, :5000], P[:, 5000:10000]
    assert np.all(np.abs(e(A) - e(B)) <= np.linalg.norm(A - B, axis=0) * (1 + 1e-12))
    assert e.bounds == ((-1.4, -0.6, -0.3), (1.6, 0.6, 0.3))


@pytest.mark.parametrize("make", [
    lambda: ff.sphere(radius=-1), lambda: ff.box((0, 0, 0), (1, 0, 1)),
    lambda: ff.box(radius=2), lambda: ff.cone((0, 0, 0), 0, (0, 1, 0), 0),
    lambda: ff.cylinder((0, 0, 0), (0, 0, 0)), lambda: ff.torus(1, 0),
    lambda: ff.infinite_cylinder(axis="w"), lambda: ff.slab("x", 1, 0),
    lambda: ff.plane((0, 0, 0)),
    lambda: ff.ellipsoid((1, 0, 1)), lambda: ff.sphere((0, 0), 1),
])
def test_bad_parameters_are_rejected(make):
    with pytest.raises(ValueError):
        make()


def test_old_spellings_warn_and_mean_what_they_meant():
    """0.1's sphere(radius, center), cylinder(radius, axis, center) and capped_cylinder."""
    P = RNG.uniform(-2, 2, (3, 500))
    with pytest.warns(DeprecationWarning, match="sphere"):
        old = ff.sphere(0.8, (0, 1.2, 0))
    np.testing.assert_array_equal(old(P), ff.sphere((0, 1.2, 0), 0.8)(P))
    assert old.bounds == ff.sphere((0, 1.2, 0), 0.8).bounds
    with pytest.warns(DeprecationWarning, match="sphere"):
        np.testing.assert_array_equal(ff.sphere(0.5)(P), ff.sphere(radius=0.5)(P))
    inf = ff.infinite_cylinder(0.3, "x", (0, 1, 0))
    for call in (lambda: ff.cylinder(0.3, "x", (0, 1, 0)),
                 lambda: ff.cylinder(radius=0.3, axis="x", center=(0, 1, 0))):
        with pytest.warns(DeprecationWarning, match="infinite_cylinder"):
            np.testing.assert_array_equal(call()(P), inf(P))
    with pytest.warns(DeprecationWarning, match="infinite_cylinder"):
        np.testing.assert_array_equal(ff.cylinder(0.3)(P), ff.infinite_cylinder(0.3)(P))
    with pytest.warns(DeprecationWarning, match="capped_cylinder"):
        capped = ff.capped_cylinder((0, 0, 0), (0, 2, 0), 0.5)
    np.testing.assert_array_equal(capped(P), ff.cylinder((0, 0, 0), (0, 2, 0), 0.5)(P))
