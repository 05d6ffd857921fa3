"""The quadric BVH: closest hits equal brute force, occlusion agrees with them, the tree
is well formed, degenerate scenes work, and analytic and tessellated cones share their
silhouette."""

import time

import numpy as np
import pytest

import fray
from fray.engine import quadric_layout as ql
from fray.engine.bvh import BVH, QuadricAccelerator, _build
from fray.engine.bvh_kernels import NODE
from fray.engine.embree import MeshAccelerator
from fray.engine.quadric_kernels import bounds_kernel, brute_force_kernel
from fray.geometry.primitives import cone as cone_mesh


def serial(work, n):
    work(0, n)


def random_scene(rng, n):
    """Spheres, cones (open and capped), boxes, discs, ellipsoids and a plane."""
    k = n // 6
    c = rng.uniform(-10, 10, (6, k, 3))
    rows = [
        ql.spheres(c[0], rng.uniform(0.05, 0.6, k)),
        ql.cones(c[1], rng.uniform(0, 0.5, k), c[1] + rng.normal(size=(k, 3)),
                 rng.uniform(0.01, 0.5, k), capped=rng.integers(0, 2, k)),
        ql.boxes(c[2], c[2] + rng.uniform(-0.8, 0.8, (k, 3))),
        ql.discs(c[3], rng.normal(size=(k, 3)), 0.6, rng.uniform(0, 0.3, k)),
        ql.spheres(np.zeros((k, 3)), 1.0, xf=np.arange(k)),
        ql.planes([0.1, 1.0, 0.0], -11.0),
    ]
    lin = rng.normal(size=(k, 3, 3)) * 0.3 + np.eye(3) * 0.4
    xforms = np.concatenate([lin, c[4][:, :, None]], axis=2).reshape(k, 12)
    return np.concatenate(rows), xforms


def inverse_table(xforms):
    m = np.zeros((len(xforms), 4, 4))
    m[:, :3] = xforms.reshape(-1, 3, 4)
    m[:, 3, 3] = 1
    return np.ascontiguousarray(np.linalg.inv(m)[:, :3].reshape(-1, 12))


def brute(rows, xforms, o, d, tmax):
    t, prim = np.empty(len(o)), np.empty(len(o), np.int64)
    brute_force_kernel(rows, inverse_table(xforms), o, d, tmax, t, prim)
    return t, prim


@pytest.mark.parametrize("seed, all_axes", [(0, False), (1, False), (2, True)])
def test_closest_hit_equals_brute_force_and_occlusion_agrees(seed, all_axes):
    rng = np.random.default_rng(seed)
    rows, xforms = random_scene(rng, 3000)
    acc = QuadricAccelerator(rows, xforms, threads=2, all_axes=all_axes)
    m = 4000
    o = rng.uniform(-14, 14, (m, 3))
    d = rng.normal(size=(m, 3)) * rng.uniform(0.1, 3, (m, 1))
    tmax = np.where(rng.uniform(size=m) < 0.5, np.inf, rng.uniform(0, 20, m))
    t, prim, nrm = acc.intersect(o, d, tmax)
    want_t, want_prim = brute(rows, xforms, o, d, tmax)
    np.testing.assert_array_equal(t, want_t)
    np.testing.assert_array_equal(prim, want_prim)
    assert 0.2 < (prim >= 0).mean() < 0.95
    hit = prim >= 0
    np.testing.assert_allclose(np.linalg.norm(nrm[hit], axis=1), 1.0, atol=1e-12)
    assert (nrm[~hit] == 0).all()
    np.testing.assert_array_equal(acc.occluded(o, d, tmax), np.isfinite(t))  # t <= tmax
    # occlusion just short of the closest hit sees nothing
    short = np.where(hit, t * (1 - 1e-9), tmax)
    assert not acc.occluded(o, d, short)[hit].any()


@pytest.mark.parametrize("all_axes", [False, True])
def test_tree_is_well_formed(all_axes):
    rng = np.random.default_rng(2)
    c = rng.uniform(-1, 1, (5000, 3))
    lo, hi = c - rng.uniform(0, 0.05, (5000, 3)), c + rng.uniform(0, 0.05, (5000, 3))
    b = BVH(lo, hi, all_axes)
    assert sorted(b.order) == list(range(5000))
    covered = np.zeros(5000, int)
    stack, depth = [(0, 1)], 0
    while stack:
        k, dep = stack.pop()
        depth = max(depth, dep)
        box = b.boxes[k]
        if b.count[k]:
            idx = b.order[b.child[k]:b.child[k] + b.count[k]]
            covered[idx] += 1
            assert (lo[idx] >= box[:3]).all() and (hi[idx] <= box[3:]).all()
        else:
            for ch in (b.child[k], b.child[k] + 1):
                assert (b.boxes[ch, :3] >= box[:3]).all() and (b.boxes[ch, 3:] <= box[3:]).all()
                stack.append((ch, dep + 1))
    assert (covered == 1).all() and depth == b.depth
    assert b.depth < 40


def _leaf_depths(b):
    """{primitive: depth of its leaf (root 0)} of BVH b."""
    out, stack = {}, [(0, 0)]
    while stack:
        k, dep = stack.pop()
        if b.count[k]:
            for i in b.order[b.child[k]:b.child[k] + b.count[k]]:
                out[int(i)] = dep
        else:
            stack += [(b.child[k], dep + 1), (b.child[k] + 1, dep + 1)]
    return out


def test_all_axes_frees_a_floor_of_two_large_triangles():
    """bench/vs_mitsuba.py's twin: a 20 x 20 floor of two triangles under three spheres.
    The floor's boxes overlap every x plane (the longest centroid axis): split on x
    alone, the floor sits 3 levels down and every ray passes 3 node pairs to reach it;
    the y plane puts it in a leaf below the root, each sphere in a leaf of its own."""
    v = np.array([[-10, 0, -10], [10, 0, -10], [10, 0, 10], [-10, 0, 10]], float)
    tri = ql.triangles(v[[0, 0]], v[[2, 3]], v[[1, 2]])
    balls = ql.spheres([[-1.3, 0.5, 0.0], [0.0, 0.7, -0.5], [1.3, 0.5, 0.3]], [0.5, 0.7, 0.5])
    rows = np.concatenate([tri, balls])
    lo, hi = np.empty((5, 3)), np.empty((5, 3))
    bounds_kernel(rows, np.zeros((0, 12)), lo, hi)
    assert _leaf_depths(BVH(lo, hi))[0] == 3
    b = BVH(lo, hi, all_axes=True)
    depths = _leaf_depths(b)
    assert depths[0] == depths[1] == 1 and sorted(depths[k] for k in (2, 3, 4)) == [2, 3, 3]
    assert sorted(b.count[b.count > 0]) == [1, 1, 1, 2]
    acc = QuadricAccelerator(rows, all_axes=True, threads=1)  # and it traces as before
    rng = np.random.default_rng(3)
    o = rng.uniform(-3, 3, (2000, 3)) + [0, 3, 0]
    d = rng.normal(size=(2000, 3))
    tmax = np.full(2000, np.inf)
    t, prim, _ = acc.intersect(o, d, tmax)
    want_t, want_prim = brute(rows, np.zeros((0, 12)), o, d, tmax)
    np.testing.assert_array_equal(t, want_t)
    np.testing.assert_array_equal(prim, want_prim)
    assert (prim == 0).any() and (prim >= 2).any()


def test_build_resumes_when_its_stack_is_full():
    """A pending-node stack of one row grows and the build goes on: the same tree."""
    rng = np.random.default_rng(4)
    c = rng.uniform(-1, 1, (3000, 3))
    lo, hi = c - 0.01, c + 0.01
    b = BVH(lo, hi)
    order, nodes = np.arange(3000), np.empty((5999, NODE))
    m, depth = _build(np.concatenate([lo, hi], axis=1), order, nodes, pending=1)
    assert (m, depth) == (b.n_nodes, b.depth) and depth > 8
    np.testing.assert_array_equal(nodes[:m], b.nodes)
    np.testing.assert_array_equal(order, b.order)


def test_degenerate_scenes():
    rng = np.random.default_rng(3)
    o = rng.uniform(-5, 5, (500, 3))
    d = rng.normal(size=(500, 3))
    # identical spheres (one centroid: halving, never SAH), a chain of doubling spacing
    # (a deep, lopsided tree), only planes, nothing at all
    scenes = [ql.spheres(np.zeros((1000, 3)), 1.0),
              ql.spheres(np.array([[2.0 ** k * 1e-3, 0, 0] for k in range(60)]), 1e-4),
              ql.planes([[0, 1.0, 0], [1.0, 0, 0]], [-1.0, 2.0]),
              np.zeros((0, ql.ROW))]
    for rows in scenes:
        acc = QuadricAccelerator(rows, map=serial)
        t, prim, _ = acc.intersect(o, d)
        want_t, want_prim = brute(rows, np.zeros((0, 12)), o, d, np.full(500, np.inf))
        np.testing.assert_array_equal(t, want_t)
        if len(rows) != 1000:  # 1000 coincident spheres: any of them is the closest
            np.testing.assert_array_equal(prim, want_prim)
        np.testing.assert_array_equal(acc.occluded(o, d), np.isfinite(want_t))


def test_rays_validated():
    acc = QuadricAccelerator(ql.spheres([0, 0, 0], 1.0), map=serial)
    with pytest.raises(ValueError, match="tmax"):
        acc.intersect([[0, 0, 5.0]], [[0, 0, -1.0]], -1.0)
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        acc.intersect(np.zeros((2, 2)), np.zeros((2, 2)))
    t, prim, _ = acc.intersect([0, 0, 5.0], [[0, 0, -1.0], [0, 0, 1.0]])
    np.testing.assert_array_equal(t, [4.0, np.inf])
    np.testing.assert_array_equal(prim, [0, -1])


def camera(width, height, eye, target, fov=40.0):
    return fray.look_at(eye, target, fov=fov).pixel_rays(width, height)


@pytest.mark.parametrize("r0, r1, capped", [(0.6, 0.2, True), (0.5, 0.0, True),
                                            (0.4, 0.4, False)])
def test_analytic_and_tessellated_cone_silhouettes_agree_within_a_pixel(r0, r1, capped):
    w, h = 160, 120
    p0, p1 = (0.2, -0.8, 0.1), (-0.3, 0.9, -0.2)
    o, d = camera(w, h, (1.5, 0.8, 3.5), (0, 0, 0))
    t_q, _, _ = QuadricAccelerator(ql.cones(p0, r0, p1, r1, capped=capped),
                                   map=serial).intersect(o, d)
    mesh = MeshAccelerator([cone_mesh(p0, r0, p1, r1, segments=64, caps=capped)], threads=1)
    a = np.isfinite(t_q).reshape(h, w)
    b = mesh.intersect(o, d).hit.reshape(h, w)
    assert a.sum() > 1000
    edge = np.zeros_like(a)  # pixels with a neighbour on the other side of the silhouette
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            edge |= a != np.roll(np.roll(a, dy, 0), dx, 1)
    assert not ((a != b) & ~edge).any()
    assert (a != b).sum() <= 0.02 * a.sum()


def test_hundred_thousand_spheres_build_quickly():
    rng = np.random.default_rng(4)
    rows = ql.spheres(rng.uniform(-1, 1, (100_000, 3)), 0.01)
    QuadricAccelerator(rows[:10], map=serial)  # compiled before the clock starts
    start = time.perf_counter()
    QuadricAccelerator(rows, map=serial)
    assert time.perf_counter() - start < 2.0  # ~0.1 s measured; loose for loaded machines


def test_zero_and_nan_directions_miss():
    rows, xforms = random_scene(np.random.default_rng(5), 600)
    acc = QuadricAccelerator(rows, xforms, map=serial)
    o = np.zeros((4, 3))
    d = np.array([[0, 0, 0.0], [np.nan, 0, 1.0], [0, np.nan, np.nan], [0, 0, 0.0]])
    t, prim, nrm = acc.intersect(o, d)
    assert np.isinf(t).all() and (prim == -1).all() and (nrm == 0).all()
    assert not acc.occluded(o, d).any()
