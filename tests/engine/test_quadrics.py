"""Exact ray-quadric hits: against closed forms (surface points of convex shapes, roots in
50-digit decimal), grazing rays, rays starting on a surface, transforms, bad input."""

from decimal import Decimal, getcontext

import numpy as np
import pytest

from fray.engine import quadric_layout as ql
from fray.engine.quadric_kernels import brute_force_kernel

REL = 1e-9
NO_XF = np.zeros((0, ql.XF_WIDTH))


def trace(rows, o, d, xforms=None, tmax=np.inf):
    """Closest hit over ``rows`` by brute force (no BVH): (t, prim)."""
    rows = np.ascontiguousarray(rows)
    inv = NO_XF if xforms is None else xforms
    o, d = np.ascontiguousarray(o, float), np.ascontiguousarray(d, float)
    t, prim = np.empty(len(o)), np.empty(len(o), np.int64)
    brute_force_kernel(rows, inv, o, d, np.broadcast_to(float(tmax), (len(o),)).copy(), t,
                       prim)
    return t, prim


def normals(rows, o, d, xforms=None):
    from fray.engine.bvh import QuadricAccelerator

    acc = QuadricAccelerator(rows, xforms, map=lambda work, n: work(0, n))
    return acc.intersect(o, d)


def unit(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def entering(rng, p, n_out):
    """Rays that enter a convex body at its surface points p (outward normals n_out):
    the first hit is p, at t0, for any direction pointing into the body."""
    d = unit(rng, len(p)) * rng.uniform(0.5, 2.0, (len(p), 1))
    d = np.where((np.einsum("ij,ij->i", d, n_out) > 0)[:, None], -d, d)
    t0 = rng.uniform(0.1, 20.0, len(p))
    return p - t0[:, None] * d, d, t0


def test_sphere_entry_points_and_normals():
    rng = np.random.default_rng(0)
    c, r = np.array([1.0, -2.0, 0.5]), 1.7
    n_out = unit(rng, 2000)
    p = c + r * n_out
    o, d, t0 = entering(rng, p, n_out)
    rows = ql.spheres(c, r)
    t, prim, nrm = normals(rows, o, d)
    assert (prim == 0).all()
    np.testing.assert_allclose(t, t0, rtol=REL)
    np.testing.assert_allclose(nrm, n_out, atol=1e-9)


def _decimal_sphere_roots(o, d, c, r):
    """Both roots of |o + t d - c|^2 = r^2 in 50-digit decimal arithmetic."""
    getcontext().prec = 50
    oc = [Decimal(float(a)) - Decimal(float(b)) for a, b in zip(o, c, strict=True)]
    dd = [Decimal(float(x)) for x in d]
    a = sum(x * x for x in dd)
    b = sum(x * y for x, y in zip(oc, dd, strict=True))
    cc = sum(x * x for x in oc) - Decimal(float(r)) ** 2
    disc = b * b - a * cc
    if disc < 0:
        return None
    s = disc.sqrt()
    return float((-b - s) / a), float((-b + s) / a)


def test_sphere_random_rays_match_decimal_roots():
    rng = np.random.default_rng(1)
    c, r = np.array([0.3, 0.2, -0.1]), 0.9
    o = rng.uniform(-50, 50, (1500, 3))
    o[:500] = c + unit(rng, 500) * rng.uniform(0.0, 0.89, (500, 1))  # from inside
    d = (c + rng.uniform(-1.2, 1.2, (1500, 3))) - o  # some aimed off: misses
    t, _ = trace(ql.spheres(c, r), o, d)
    for i in range(len(o)):
        roots = _decimal_sphere_roots(o[i], d[i], c, r)
        want = np.inf if roots is None else min((x for x in roots if x > 0), default=np.inf)
        if np.isinf(want):
            assert np.isinf(t[i]), i
        else:
            assert abs(t[i] - want) <= REL * want, (i, t[i], want)


@pytest.mark.parametrize("capped", [True, False])
@pytest.mark.parametrize("r0, r1", [(0.8, 0.3), (0.5, 0.5), (0.0, 1.2), (0.7, 0.0)])
def test_cone_side_entry_points_and_slope_normals(capped, r0, r1):
    rng = np.random.default_rng(2)
    p0, p1 = np.array([1.0, 2.0, 3.0]), np.array([-0.5, 4.0, 2.0])
    h = np.linalg.norm(p1 - p0)
    axis = (p1 - p0) / h
    tang = np.cross(axis, [1.0, 0.0, 0.0])
    tang /= np.linalg.norm(tang)
    bit = np.cross(axis, tang)
    n = 2000
    s = rng.uniform(0.02, 0.98, n)
    phi = rng.uniform(0, 2 * np.pi, n)
    radial = np.cos(phi)[:, None] * tang + np.sin(phi)[:, None] * bit
    p = p0 + (s * h)[:, None] * axis + (r0 + (r1 - r0) * s)[:, None] * radial
    n_out = h * radial + (r0 - r1) * axis
    n_out /= np.linalg.norm(n_out, axis=1, keepdims=True)
    o, d, t0 = entering(rng, p, n_out)
    t, prim, nrm = normals(ql.cones(p0, r0, p1, r1, capped=capped), o, d)
    assert (prim == 0).all()
    np.testing.assert_allclose(t, t0, rtol=REL)
    np.testing.assert_allclose(nrm, n_out, atol=1e-9)


def test_cone_caps_and_open_cone_through_its_ends():
    rng = np.random.default_rng(3)
    p0, p1, r0, r1 = np.zeros(3), np.array([0.0, 0.0, 2.0]), 1.0, 0.5
    n = 500
    rho = np.sqrt(rng.uniform(0, 1, n)) * 0.99
    phi = rng.uniform(0, 2 * np.pi, n)
    disc = np.column_stack([rho * np.cos(phi), rho * np.sin(phi), np.zeros(n)])
    top = disc * r1 + p1
    bottom = disc * r0
    o, d, t0 = entering(rng, np.concatenate([bottom, top]),
                        np.repeat([[0, 0, -1.0], [0, 0, 1.0]], n, axis=0))
    t, prim, nrm = normals(ql.cones(p0, r0, p1, r1), o, d)
    np.testing.assert_allclose(t, t0, rtol=REL)
    np.testing.assert_allclose(nrm[:n], [[0, 0, -1.0]] * n, atol=1e-12)
    np.testing.assert_allclose(nrm[n:], [[0, 0, 1.0]] * n, atol=1e-12)
    # open: a ray along the axis passes through both holes and never meets the side
    t, _ = trace(ql.cones(p0, r0, p1, r1, capped=False), [[0, 0, -5.0]], [[0, 0, 1.0]])
    assert np.isinf(t[0])


def test_box_disc_and_plane_closed_forms():
    rng = np.random.default_rng(4)
    lo, hi = np.array([-1.0, 0.0, 2.0]), np.array([0.5, 3.0, 2.5])
    n = 1200
    axis = rng.integers(0, 3, n)
    side = rng.integers(0, 2, n)
    p = lo + rng.uniform(0.01, 0.99, (n, 3)) * (hi - lo)
    p[np.arange(n), axis] = np.where(side == 1, hi[axis], lo[axis])
    n_out = np.zeros((n, 3))
    n_out[np.arange(n), axis] = np.where(side == 1, 1.0, -1.0)
    o, d, t0 = entering(rng, p, n_out)
    t, _, nrm = normals(ql.boxes(lo, hi), o, d)
    np.testing.assert_allclose(t, t0, rtol=REL)
    np.testing.assert_array_equal(nrm, n_out)

    c, nn, r, hole = np.array([0.0, 1.0, 0.0]), np.array([1.0, 1.0, 0.0]) / np.sqrt(2), 2.0, 0.5
    u = np.cross(nn, [0, 0, 1.0])
    v = np.cross(nn, u)
    rho = rng.uniform(0, 3.0, n)
    phi = rng.uniform(0, 2 * np.pi, n)
    p = c + (rho * np.cos(phi))[:, None] * u + (rho * np.sin(phi))[:, None] * v
    d = unit(rng, n)
    t0 = rng.uniform(0.1, 10, n)
    o = p - t0[:, None] * d
    t, _, nrm = normals(ql.discs(c, nn, r, hole), o, d)
    inside = (rho >= hole) & (rho <= r)
    np.testing.assert_allclose(t[inside], t0[inside], rtol=REL)
    assert np.isinf(t[~inside]).all()
    np.testing.assert_allclose(nrm[inside], np.broadcast_to(nn, (inside.sum(), 3)), atol=1e-15)

    t, _, nrm = normals(ql.planes(nn * 3.0, 1.5), o, d)  # n . p = 1.5 (n normalised)
    want = (1.5 - o @ nn) / (d @ nn)
    want[want <= 0] = np.inf
    np.testing.assert_allclose(t, want, rtol=REL)


def test_grazing_rays_hit_inside_and_miss_outside_the_tangent():
    """A ray tangent to the sphere, moved in or out by delta r: a chord of exact length
    (decimal roots) or nothing, down to delta = 1e-12."""
    rng = np.random.default_rng(5)
    c, r = np.array([0.0, 0.0, 0.0]), 1.0
    for delta in (1e-3, 1e-6, 1e-9, 1e-12):
        n_out = unit(rng, 200)
        tangent = np.cross(n_out, unit(rng, 200))
        tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
        for sign in (1.0, -1.0):
            p = c + r * (1 - sign * delta) * n_out
            o = p - 3.0 * tangent
            t, _ = trace(ql.spheres(c, r), o, tangent)
            if sign < 0:
                assert np.isinf(t).all(), delta
                continue
            for i in range(len(o)):
                want = _decimal_sphere_roots(o[i], tangent[i], c, r)[0]
                assert abs(t[i] - want) <= REL * want, (delta, t[i], want)
        # cylinder: the same in the plane normal to its axis
        cyl = ql.cylinders([0, 0, -10.0], [0, 0, 10.0], r)
        n2 = n_out.copy()
        n2[:, 2] = 0
        n2 /= np.linalg.norm(n2, axis=1, keepdims=True)
        tan2 = np.cross(n2, [0, 0, 1.0])
        o = n2 * r * (1 - delta) - 3.0 * tan2
        t, _ = trace(cyl, o, tan2)
        chord = np.sqrt(1 - (1 - delta) ** 2)
        np.testing.assert_allclose(t, 3.0 - chord, rtol=REL)
        t, _ = trace(cyl, n2 * r * (1 + delta) - 3.0 * tan2, tan2)
        assert np.isinf(t).all()


def test_rays_starting_on_the_surface():
    rng = np.random.default_rng(6)
    c, r = np.array([5.0, -3.0, 2.0]), 2.5
    n_out = unit(rng, 2000)
    p = c + r * n_out
    d = unit(rng, 2000) * 3.0
    t, _ = trace(ql.spheres(c, r), p, d)
    out = np.einsum("ij,ij->i", d, n_out) > 0
    assert np.isinf(t[out]).all()  # leaving: no self-hit at t ~ 0
    chord = -2.0 * np.einsum("ij,ij->i", d, p - c) / np.einsum("ij,ij->i", d, d)
    np.testing.assert_allclose(t[~out], chord[~out], rtol=1e-8)
    # capped cone, rays leaving its side, and a plane: never a hit at t ~ 0
    cone = ql.cones([0, 0, 0.0], 1.0, [0, 0, 1.0], 0.5)
    phi = rng.uniform(0, 2 * np.pi, 500)
    radial = np.column_stack([np.cos(phi), np.sin(phi), np.zeros(500)])
    p = radial * 0.75 + [0, 0, 0.5]
    nrm = radial + [0, 0, 0.5]
    t, _ = trace(cone, p, nrm + 0.3 * unit(rng, 500))
    assert np.isinf(t).all()
    t, _ = trace(ql.planes([0, 1.0, 0], 2.0), rng.uniform(-9, 9, (500, 3)) * [1, 0, 1] +
                 [0, 2.0, 0], unit(rng, 500))
    assert np.isinf(t).all()


def test_affine_transform_makes_an_ellipsoid():
    rng = np.random.default_rng(7)
    axes, centre = np.array([3.0, 0.5, 1.5]), np.array([1.0, 2.0, -1.0])
    rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    fwd = np.concatenate([rot * axes, centre[:, None]], axis=1)  # x -> R diag(axes) x + c
    inv = np.concatenate([(rot / axes).T, -((rot / axes).T @ centre)[:, None]], axis=1)
    n = 1000
    u = unit(rng, n)
    p = u @ fwd[:, :3].T + centre
    n_out = (u / axes) @ rot.T  # inverse transpose of R diag(axes)
    n_out /= np.linalg.norm(n_out, axis=1, keepdims=True)
    o, d, t0 = entering(rng, p, n_out)
    rows = ql.spheres([0, 0, 0.0], 1.0, xf=0)
    t, prim, nrm = normals(rows, o, d, fwd.reshape(1, 12))
    np.testing.assert_allclose(t, t0, rtol=REL)
    np.testing.assert_allclose(nrm, n_out, atol=1e-9)
    t2, _ = trace(rows, o, d, inv.reshape(1, 12))  # kernels take the inverse table
    np.testing.assert_allclose(t2, t0, rtol=REL)


@pytest.mark.parametrize("make, message", [
    (lambda: ql.spheres(np.zeros((5, 3)), [1, 1, 1, np.nan, 1]), "primitive 3: parameter is NaN"),
    (lambda: ql.spheres(np.zeros((5, 3)), [1, 1, -1, 1, 1]), "primitive 2: sphere radius"),
    (lambda: ql.cones([[0, 0, 0], [1, 1, 1]], [1, -0.5], [[0, 0, 1], [1, 1, 2]], 0.5),
     "primitive 1: cone radius is negative"),
    (lambda: ql.cones([[0, 0, 0], [1, 1, 1]], 1, [[0, 0, 1], [1, 1, 1]], 0.5),
     "primitive 1: cone p0 and p1 coincide"),
    (lambda: ql.cones([0, 0, 0], 0, [0, 0, 1], 0), "primitive 0: cone radii are both 0"),
    (lambda: ql.discs([0, 0, 0], [0, 0, 0], 1), "primitive 0: disc normal"),
])
def test_bad_primitives_name_their_index(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_accelerator_rejects_bad_rows_and_transforms():
    from fray.engine.bvh import QuadricAccelerator

    rows = ql.spheres(np.zeros((3, 3)), 1.0)
    rows[1, ql.SPHERE_R] = np.nan
    with pytest.raises(ValueError, match="primitive 1"):
        QuadricAccelerator(rows)
    rows = ql.spheres(np.zeros((2, 3)), 1.0, xf=[-1, 0])
    with pytest.raises(ValueError, match="primitive 1: transform index"):
        QuadricAccelerator(rows)
    with pytest.raises(ValueError, match="transform 0 is singular"):
        QuadricAccelerator(rows, np.zeros((1, 12)))
