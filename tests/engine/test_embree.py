"""MeshAccelerator: hits, precision far from the origin, threads, occlusion, edge cases."""

import numpy as np
import pytest

from fray.engine.embree import MeshAccelerator, MeshHits
from fray.geometry.mesh import Mesh
from fray.geometry.primitives import box, plane, quad, sphere, triangle


@pytest.fixture(scope="module")
def fine_sphere() -> Mesh:
    return sphere((0.0, 0.0, 0.0), 1.0, segments=512, rings=256)


def unit_rows(rng, n):
    d = rng.normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def aimed_rays(rng, n, center, distance=5.0, spread=0.15):
    """Rays from ``distance`` away, aimed near ``center`` (all hit a unit sphere there)."""
    d = unit_rows(rng, n)
    target = center + spread * unit_rows(rng, n)
    origins = target - distance * d
    return origins, d


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sphere_hit_distance_and_radial_normal(fine_sphere, seed):
    rng = np.random.default_rng(seed)
    d = unit_rows(rng, 200)
    origins = -5.0 * d
    acc = MeshAccelerator([fine_sphere], threads=1)
    hits = acc.intersect(origins, d)
    assert hits.hit.all() and (hits.geom == 0).all()
    np.testing.assert_allclose(hits.t, 4.0, atol=1e-3)
    pos, ns, ng, uv = acc.surface(hits, origins, d)
    radial = pos / np.linalg.norm(pos, axis=1, keepdims=True)
    np.testing.assert_allclose(ns, radial, atol=1e-3)
    np.testing.assert_allclose(np.linalg.norm(ns, axis=1), 1.0)
    np.testing.assert_allclose(np.linalg.norm(ng, axis=1), 1.0)
    assert (np.einsum("ij,ij->i", ng, radial) > 0.99).all(), "outward geometric normal"
    np.testing.assert_allclose(np.linalg.norm(pos, axis=1), 1.0, atol=1e-3)
    # Positions lie on the rays (the float64 re-intersection).
    t64 = np.einsum("ij,ij->i", pos - origins, d)
    np.testing.assert_allclose(origins + t64[:, None] * d, pos, atol=1e-12)
    np.testing.assert_allclose(t64, hits.t, atol=1e-5)
    assert ((uv >= 0) & (uv <= 1)).all()


def test_single_ray_from_distance_five(fine_sphere):
    acc = MeshAccelerator([fine_sphere])
    o = np.array([[0.0, 0.0, 5.0]])
    d = np.array([[0.0, 0.0, -1.0]])
    hits = acc.intersect(o, d)
    assert abs(hits.t[0] - 4.0) < 1e-3
    pos, ns, _, _ = acc.surface(hits, o, d)
    np.testing.assert_allclose(ns[0], [0, 0, 1], atol=1e-3)
    np.testing.assert_allclose(pos[0], [0, 0, 1], atol=1e-3)


@pytest.mark.parametrize("offset", [1e5, -3e5])
def test_far_off_scene_keeps_precision(offset):
    """Translated by 1e5, float32 alone resolves ~8e-3; the local frame keeps ~1e-7."""
    rng = np.random.default_rng(7)
    shift = np.array([offset, 0.5 * offset, -offset])
    mat = np.eye(4)
    mat[:3, 3] = shift
    base = sphere(radius=1.0, segments=128, rings=64)
    near = MeshAccelerator([base], threads=1)
    far = MeshAccelerator([base.transformed(mat)], threads=1)
    o, d = aimed_rays(rng, 500, np.zeros(3))
    h0 = near.intersect(o, d)
    h1 = far.intersect(o + shift, d)
    np.testing.assert_array_equal(h1.prim, h0.prim)
    np.testing.assert_allclose(h1.t, h0.t, atol=1e-4)
    p0, n0, _, _ = near.surface(h0, o, d)
    p1, n1, _, _ = far.surface(h1, o + shift, d)
    np.testing.assert_allclose(p1 - shift, p0, atol=1e-4)
    np.testing.assert_allclose(n1, n0, atol=1e-4)
    # And against the exact facet: hit points are on the ray at the right distance.
    t64 = np.einsum("ij,ij->i", p1 - (o + shift), d)
    np.testing.assert_allclose(t64, h1.t, atol=1e-4)


def random_scene(rng):
    meshes = [sphere(rng.normal(size=3) * 2, rng.uniform(0.3, 1.0), 32, 16) for _ in range(4)]
    meshes.append(box((-1, -1, -1), (0.5, 0.2, 0.8)))
    meshes.append(plane((0, 1, 0), -3.0, 20.0))
    return meshes


@pytest.mark.parametrize("seed", [0, 1])
def test_results_identical_for_any_thread_count(seed):
    rng = np.random.default_rng(seed)
    meshes = random_scene(rng)
    n = 20_000  # several chunks per thread
    o = rng.normal(size=(n, 3)) * 4
    d = rng.normal(size=(n, 3))
    tmax = rng.uniform(0.5, 10.0, size=n)
    results = []
    for threads in (1, 2, 3):
        acc = MeshAccelerator(meshes, threads=threads)
        h = acc.intersect(o, d, tmax)
        results.append((h, acc.occluded(o, d, tmax), acc.surface(h, o, d)))
    h1, occ1, s1 = results[0]
    assert h1.hit.sum() > n // 10
    for h, occ, s in results[1:]:
        for f in ("t", "geom", "prim", "u", "v"):
            np.testing.assert_array_equal(getattr(h, f), getattr(h1, f))
        np.testing.assert_array_equal(occ, occ1)
        for a, b in zip(s, s1, strict=True):
            np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_occluded_agrees_with_intersect(seed):
    rng = np.random.default_rng(seed)
    acc = MeshAccelerator(random_scene(rng), threads=2)
    n = 10_000
    o = rng.normal(size=(n, 3)) * 4
    d = rng.normal(size=(n, 3))
    for tmax in (np.inf, 3.0, rng.uniform(0.0, 6.0, size=n)):
        h = acc.intersect(o, d, tmax)
        np.testing.assert_array_equal(acc.occluded(o, d, tmax), h.hit)
        assert (h.t[h.hit] <= tmax if np.isscalar(tmax) else h.t[h.hit] <= tmax[h.hit]).all()


def test_tmax_and_direction_length():
    acc = MeshAccelerator([quad((-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0))])
    o = np.array([[0.1, 0.2, 3.0]] * 4)
    d = np.array([[0, 0, -1.0], [0, 0, -2.0], [0, 0, -1.0], [0, 0, -1.0]])
    h = acc.intersect(o, d, np.array([np.inf, np.inf, 2.9, 3.0]))
    np.testing.assert_allclose(h.t, [3.0, 1.5, np.inf, 3.0], rtol=1e-6)
    np.testing.assert_array_equal(h.geom, [0, 0, -1, 0])
    np.testing.assert_array_equal(h.prim[2], -1)
    pos, ns, ng, uv = acc.surface(h, o, d)
    np.testing.assert_allclose(pos[[0, 1, 3]], [[0.1, 0.2, 0.0]] * 3, atol=1e-12)
    np.testing.assert_allclose(uv[0], [0.55, 0.6], atol=1e-12)
    assert np.isnan(pos[2]).all() and (ns[2] == 0).all() and (uv[2] == 0).all()
    with pytest.raises(ValueError, match="tmax"):
        acc.intersect(o, d, -1.0)


def test_geom_ids_follow_list_order_and_uv_defaults():
    left = box((-3, -1, -1), (-2, 1, 1), name="left")
    right = Mesh(box((2, -1, -1), (3, 1, 1)).vertices, box((2, -1, -1), (3, 1, 1)).faces)
    acc = MeshAccelerator([left, right])
    o = np.zeros((2, 3))
    d = np.array([[-1.0, 0.1, 0.2], [1.0, -0.1, 0.3]])
    h = acc.intersect(o, d)
    np.testing.assert_array_equal(h.geom, [0, 1])
    np.testing.assert_allclose(h.t, [2.0, 2.0], rtol=1e-6)
    _, ns, ng, uv = acc.surface(h, o, d)
    np.testing.assert_allclose(ng, [[1, 0, 0], [-1, 0, 0]], atol=1e-12)
    np.testing.assert_allclose(ns[0], [1, 0, 0], atol=1e-12)  # flat box normals
    assert (uv[1] == 0).all(), "mesh without uv"
    assert acc.n_triangles == 24


def test_epsilon_offset_prevents_self_hits():
    rng = np.random.default_rng(3)
    mat = np.eye(4)
    mat[:3, 3] = [50.0, 0.0, 0.0]
    acc = MeshAccelerator([sphere(radius=2.0, segments=64, rings=32).transformed(mat)])
    assert 1e-6 <= acc.epsilon < 1e-3
    o, d = aimed_rays(rng, 2000, np.array([50.0, 0, 0]), distance=10.0)
    h = acc.intersect(o, d)
    pos, _, ng, _ = acc.surface(h, o, d)
    # Leave outward (reflection-like): nothing on a convex shape to hit.
    out = ng + 0.5 * unit_rows(rng, len(ng))
    out[np.einsum("ij,ij->i", out, ng) <= 0] = ng[np.einsum("ij,ij->i", out, ng) <= 0]
    assert not acc.occluded(acc.offset(pos, ng, out), out).any()
    # Go inward (refraction-like): hit the far side, not the entry facet.
    h2 = acc.intersect(acc.offset(pos, ng, d), d)
    assert h2.hit.all() and (h2.t > 1e-3).all()


def test_zero_rays_and_zero_meshes():
    acc = MeshAccelerator([triangle((0, 0, 0), (1, 0, 0), (0, 1, 0))])
    empty = np.zeros((0, 3))
    h = acc.intersect(empty, empty)
    assert isinstance(h, MeshHits) and len(h) == 0 and h.t.dtype == np.float64
    assert acc.occluded(empty, empty).shape == (0,)
    pos, ns, ng, uv = acc.surface(h, empty, empty)
    assert pos.shape == (0, 3) and uv.shape == (0, 2)

    none = MeshAccelerator([], threads=2)
    assert none.epsilon == 1e-6 and none.n_triangles == 0
    o = np.random.default_rng(0).normal(size=(5, 3))
    h = none.intersect(o, -o)
    assert not h.hit.any() and np.isinf(h.t).all() and (h.prim == -1).all()
    assert not none.occluded(o, -o).any()
    pos, ns, _, _ = none.surface(h, o, -o)
    assert np.isnan(pos).all() and (ns == 0).all()
    assert len(none.intersect(empty, empty)) == 0


def test_degenerate_rays_miss_and_broadcast():
    acc = MeshAccelerator([plane()])
    o = np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    d = np.array([[0.0, 0.0, 0.0], [np.nan, 0.0, 0.0], [0.0, -1.0, 0.0]])
    h = acc.intersect(o, d)
    np.testing.assert_array_equal(h.hit, [False, False, True])
    # One shared direction for many origins.
    h = acc.intersect(o, [0.0, -1.0, 0.0])
    assert h.hit.all()
    with pytest.raises(ValueError):
        acc.intersect(o, np.zeros((2, 3)))
    with pytest.raises(TypeError):
        MeshAccelerator(["not a mesh"])


def test_map_covers_each_item_once_waits_for_every_chunk_and_raises_a_helpers_error():
    """`map` shares chunks out over the threads (more chunks than threads): each item is
    worked on exactly once, no chunk is still running when map returns (a slow one on a
    helper included), and an error in a helper's chunk reaches the caller."""
    import threading
    import time

    acc = MeshAccelerator([], threads=2)
    n = 16 * 4096
    seen = np.zeros(n, np.int64)
    running = []

    def work(a, b):
        running.append(1)
        if a == 0:
            time.sleep(0.05)  # the caller's or a helper's: map must wait for it
        seen[a:b] += 1
        running.pop()

    acc.map(work, n)
    assert (seen == 1).all() and not running

    def fails(a, b):
        if threading.get_ident() != main:
            raise RuntimeError("helper failed")
        time.sleep(0.01)

    main = threading.get_ident()
    with pytest.raises(RuntimeError, match="helper failed"):
        for _ in range(20):  # until a helper gets a chunk at all
            acc.map(fails, n)
