"""ImplicitSurface.intersect against closed-form ray distances (fields negative inside)."""

import numpy as np

import fray
from fray.engine.implicit import ImplicitSurface, TraceStats
from fray.expr import trace_scalar

TOL = 1e-4


def surface(fn, lo, hi):
    return ImplicitSurface(trace_scalar(fn), np.asarray(lo, float), np.asarray(hi, float))


def unit_rows(rng, n):
    d = rng.normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def sphere_field(c, r):
    cx, cy, cz = c

    def f(x, y, z):
        return fray.sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2) - r
    return f


def sphere_hits(o, d, c, r, inside_ok=False):
    """First t > 0 on each ray (unit d) of the sphere |p - c| = r; inf on a miss."""
    oc = o - np.asarray(c, float)
    b = np.einsum("ij,ij->i", oc, d)
    cc = np.einsum("ij,ij->i", oc, oc) - r * r
    disc = b * b - cc
    t = np.full(len(o), np.inf)
    ok = disc >= 0
    s = np.sqrt(np.where(ok, disc, 0.0))
    t_near, t_far = -b - s, -b + s
    t = np.where(ok & (t_near > 0), t_near, t)
    if inside_ok:
        t = np.where(ok & (t_near <= 0) & (t_far > 0), t_far, t)
    return t


def assert_same_hits(got, expected, tol=TOL):
    assert np.array_equal(np.isinf(got), np.isinf(expected)), (
        f"{np.count_nonzero(np.isinf(got) != np.isinf(expected))} rays disagree on hit/miss")
    fin = np.isfinite(expected)
    assert np.max(np.abs(got[fin] - expected[fin]), initial=0.0) < tol


def grazing(t_expected_pair, margin):
    """Rays whose two roots are closer than `margin`: tangent, so hit/miss is ill-posed."""
    t0, t1 = t_expected_pair
    return np.isfinite(t0) & (np.abs(t1 - t0) < margin)


# -- sphere ---------------------------------------------------------------------------------


def test_sphere_from_outside():
    rng = np.random.default_rng(1)
    n = 400
    d = unit_rows(rng, n)
    c, r = np.array([0.3, -0.2, 0.1]), 1.0
    o = c + 1.3 * unit_rows(rng, n) - 5.0 * d  # most hit, some miss
    surf = surface(sphere_field(c, r), c - 1.05, c + 1.05)
    expected = sphere_hits(o, d, c, r)
    # skip near-tangent rays (chord shorter than 1e-3): there hit or miss is ill-posed
    oc = o - c
    b = np.einsum("ij,ij->i", oc, d)
    disc = b * b - (np.einsum("ij,ij->i", oc, oc) - r * r)
    keep = np.abs(disc) > 1e-6
    got = surf.intersect(o, d, np.inf)
    assert np.isfinite(expected[keep]).sum() > 100 and np.isinf(expected[keep]).sum() > 100
    assert_same_hits(got[keep], expected[keep])


def test_sphere_from_inside_finds_the_exit():
    rng = np.random.default_rng(2)
    n = 200
    d = unit_rows(rng, n)
    o = 0.6 * rng.uniform(-1, 1, size=(n, 3)) / np.sqrt(3)
    surf = surface(sphere_field((0, 0, 0), 1.0), (-1.1,) * 3, (1.1,) * 3)
    got = surf.intersect(o, d, np.inf)
    assert_same_hits(got, sphere_hits(o, d, (0, 0, 0), 1.0, inside_ok=True))


def test_tmax_limits_the_search():
    o = np.array([[0.0, 0.0, 5.0], [0.0, 0.0, 5.0]])
    d = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, -1.0]])
    surf = surface(sphere_field((0, 0, 0), 1.0), (-1.1,) * 3, (1.1,) * 3)
    got = surf.intersect(o, d, np.array([3.9, 4.1]))
    assert np.isinf(got[0]) and abs(got[1] - 4.0) < TOL


# -- slab -------------------------------------------------------------------------------------


def test_plane_slab_in_a_box():
    rng = np.random.default_rng(3)
    n = 300
    surf = surface(lambda x, y, z: fray.max(y - 0.5, -0.5 - y), (-2, -2, -2), (2, 2, 2))
    # from above, going down: the top face y = 0.5 (clipped to |x|, |z| <= 2 by the box)
    o = np.column_stack([rng.uniform(-1, 1, n), np.full(n, 3.0), rng.uniform(-1, 1, n)])
    d = unit_rows(rng, n)
    d[:, 1] = -np.abs(d[:, 1]) - 0.5
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    t = (0.5 - o[:, 1]) / d[:, 1]
    p = o + t[:, None] * d
    inside_box = (np.abs(p[:, 0]) < 2.0) & (np.abs(p[:, 2]) < 2.0)
    clear = np.abs(np.maximum(np.abs(p[:, 0]), np.abs(p[:, 2])) - 2.0) > 1e-3
    got = surf.intersect(o, d, np.inf)
    assert inside_box[clear].sum() > 100
    # a ray landing outside the box may still meet the slab's side cut by the box: only
    # compare the ones that land inside
    sel = clear & inside_box
    assert np.max(np.abs(got[sel] - t[sel])) < TOL
    # from below, going up: the bottom face y = -0.5
    o2 = o * np.array([1.0, -1.0, 1.0])
    d2 = d * np.array([1.0, -1.0, 1.0])
    got2 = surf.intersect(o2, d2, np.inf)
    assert np.max(np.abs(got2[sel] - t[sel])) < TOL
    # a ray parallel to the slab, beside it, never hits; one starting inside exits
    o3 = np.array([[-3.0, 0.7, 0.0], [0.2, 0.1, -0.3]])
    d3 = np.array([[1.0, 0.0, 0.0], [0.0, 0.6, 0.8]])
    got3 = surf.intersect(o3, d3, np.inf)
    assert np.isinf(got3[0])
    assert abs(got3[1] - 0.4 / 0.6) < TOL


# -- box ----------------------------------------------------------------------------------------


def test_box():
    half = np.array([0.8, 0.5, 0.3])
    surf = surface(lambda x, y, z: fray.max(fray.abs(x) - 0.8, fray.abs(y) - 0.5,
                                           fray.abs(z) - 0.3),
                   -half - 0.1, half + 0.1)
    rng = np.random.default_rng(4)
    n = 400
    d = unit_rows(rng, n)
    o = rng.uniform(-1, 1, size=(n, 3)) * half - 4.0 * d
    with np.errstate(divide="ignore"):
        ta = (-half - o) / d
        tb = (half - o) / d
    t0 = np.minimum(ta, tb).max(axis=1)
    t1 = np.maximum(ta, tb).min(axis=1)
    expected = np.where((t1 > t0) & (t0 > 0), t0, np.inf)
    keep = np.abs(t1 - t0) > 1e-3  # not along an edge
    got = surf.intersect(o, d, np.inf)
    assert np.isfinite(expected[keep]).sum() > 300
    assert_same_hits(got[keep], expected[keep])


# -- torus ---------------------------------------------------------------------------------------


def torus_roots(o, d, big, small):
    """All roots t of (|p|^2 + R^2 - r^2)^2 = 4 R^2 (x^2 + z^2) along p = o + t d (|d| = 1)."""
    q = np.array([1.0, 2.0 * o @ d, o @ o + big * big - small * small])
    poly = np.polymul(q, q)
    xz = np.array([d[0] ** 2 + d[2] ** 2, 2 * (o[0] * d[0] + o[2] * d[2]), o[0] ** 2 + o[2] ** 2])
    poly[2:] -= 4 * big * big * xz
    return np.roots(poly)


def test_torus_against_quartic_roots():
    big, small = 1.0, 0.35

    def torus(x, y, z):
        q = fray.sqrt(x * x + z * z) - big
        return fray.sqrt(q * q + y * y) - small

    surf = surface(torus, (-1.4, -0.4, -1.4), (1.4, 0.4, 1.4))
    rng = np.random.default_rng(5)
    n = 200
    d = unit_rows(rng, n)
    target = rng.uniform(-1.3, 1.3, size=(n, 3)) * np.array([1.0, 0.3, 1.0])
    o = target - 4.0 * d
    got = surf.intersect(o, d, np.inf)
    expected = np.full(n, np.inf)
    keep = np.ones(n, bool)
    for i in range(n):
        roots = torus_roots(o[i], d[i], big, small)
        real = np.sort(roots[np.abs(roots.imag) < 1e-6].real)
        real = real[real > 0]
        if len(real):
            expected[i] = real[0]
        # tangent rays (a double root, or a near-real complex pair) are ill-posed
        first = real[0] if len(real) else None
        others = roots if first is None else roots[np.abs(roots - first) > 1e-9]
        near_real = others[np.abs(others.imag) < 1e-2]
        if first is not None and np.any(np.abs(near_real.real - first) < 1e-2):
            keep[i] = False
        if first is None and len(near_real):
            keep[i] = False
    assert keep.sum() > 180 and np.isfinite(expected[keep]).sum() > 100
    assert_same_hits(got[keep], expected[keep])


# -- R-function union ------------------------------------------------------------------------------


def test_r_union_of_two_spheres():
    c1, c2, r = np.array([-0.5, 0.0, 0.0]), np.array([0.6, 0.1, 0.0]), 0.8
    f1, f2 = sphere_field(c1, r), sphere_field(c2, r)

    def union(x, y, z):  # negative inside: the R-conjunction's dual, <= min(f1, f2)
        a, b = f1(x, y, z), f2(x, y, z)
        return a + b - fray.sqrt(a * a + b * b)

    # numerically: same sign as min(f1, f2) everywhere, so the same zero set
    rng = np.random.default_rng(6)
    pts = rng.uniform(-2, 2, size=(20000, 3))
    g1 = np.linalg.norm(pts - c1, axis=1) - r
    g2 = np.linalg.norm(pts - c2, axis=1) - r
    ru = g1 + g2 - np.sqrt(g1 * g1 + g2 * g2)
    m = np.minimum(g1, g2)
    away = np.abs(m) > 1e-9
    assert np.array_equal(np.sign(ru[away]), np.sign(m[away]))
    assert np.all(ru <= m + 1e-12)

    lo = np.minimum(c1, c2) - r - 0.1
    hi = np.maximum(c1, c2) + r + 0.1
    surf = surface(union, lo, hi)
    n = 400
    d = unit_rows(rng, n)
    o = 0.5 * (c1 + c2) + rng.uniform(-1, 1, size=(n, 3)) * np.array([1.3, 0.9, 0.9]) - 5 * d
    expected = np.minimum(sphere_hits(o, d, c1, r), sphere_hits(o, d, c2, r))
    # drop near-tangent rays on either sphere
    keep = np.ones(n, bool)
    for c in (c1, c2):
        oc = o - c
        b = np.einsum("ij,ij->i", oc, d)
        keep &= np.abs(b * b - (np.einsum("ij,ij->i", oc, oc) - r * r)) > 1e-6
    got = surf.intersect(o, d, np.inf)
    assert np.isfinite(expected[keep]).sum() > 150
    assert_same_hits(got[keep], expected[keep])


# -- fields with undefined (NaN) regions -------------------------------------------------


def half_sphere_field(x, y, z):
    """Ball of radius 1 about (0.5, 0, 0), undefined (NaN) for x < 0: sqrt(x) cancels out."""
    s = fray.sqrt(x)
    return (s + (fray.sqrt((x - 0.5) ** 2 + y * y + z * z) - 1.0)) - s


HALF_LO, HALF_HI = (-0.6, -1.1, -1.1), (1.6, 1.1, 1.1)


def test_nan_region_is_outside_and_counted():
    surf = surface(half_sphere_field, HALF_LO, HALF_HI)
    o = np.array([[3.0, 0.0, 0.0],      # from +x: the defined side, hits at x = 1.5
                  [-0.3, 3.0, 0.0],     # straight down through x < 0 only: undefined, a miss
                  [-0.3, 0.0, 3.0]])
    d = np.array([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    stats = TraceStats()
    got = surf.intersect(o, d, np.inf, stats)
    assert abs(got[0] - 1.5) < TOL
    assert np.isinf(got[1]) and np.isinf(got[2])
    assert stats.nan_rays >= 2 and stats.rays == 3


def test_ray_from_nan_region_into_the_solid_hits_the_boundary():
    surf = surface(half_sphere_field, HALF_LO, HALF_HI)
    o = np.array([[-3.0, 0.0, 0.0], [-3.0, 0.3, 0.1]])
    d = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    got = surf.intersect(o, d, np.inf)
    np.testing.assert_allclose(got, 3.0, atol=TOL)  # the cut face x = 0


def test_nan_field_renders_without_crashing():
    cam = fray.look_at((0.5, 0.5, 4.0), (0.5, 0.0, 0.0), fov=45)
    scene = fray.Scene(cam, [fray.obj(fray.implicit(half_sphere_field,
                                                    bounds=(HALF_LO, HALF_HI)))],
                       lights=[fray.point_light((2, 3, 4), intensity=20.0)])
    img = fray.render(scene, 40, 30)
    assert np.all(np.isfinite(img.beauty))
    assert img.stats.nan_rays > 0 and img.metadata["nan_rays"] == img.stats.nan_rays
    hit = img["object_id"] == 0
    assert hit.sum() > 50 and (~hit).sum() > 50
    assert np.all(np.isfinite(img["normal"][hit]))


def test_a_5000_node_field_renders(many_spheres):
    """A union of 400 spheres (~5,000 DAG nodes), box derived by interval arithmetic."""
    field, _ = many_spheres
    scene = fray.Scene(fray.look_at((0, 0, 12), (0, 0, 0)), [fray.obj(fray.implicit(field))],
                       [fray.point_light((5, 5, 10), intensity=100)])
    img = fray.render(scene, 40, 30)
    assert img.stats.step_limit == 0
    hit = img["object_id"] == 0
    assert 0.2 < hit.mean() < 0.95
    assert np.all(np.isfinite(img["depth"][hit])) and np.all(np.isinf(img["depth"][~hit]))
