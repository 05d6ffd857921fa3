"""Scenes as data (issue 8): iterative flattening, exact shapes through the renderer,
one Embree geometry for many meshes, errors that name an object's path."""

import time

import numpy as np
import pytest

import fray
from fray.engine.build import build
from fray.engine.tracer import closest_hit
from fray.geometry import primitives
from fray.shapes import cone, sphere


def _scene(*objects, **kw):
    return fray.Scene(camera=fray.look_at((0.0, 0.0, 6.0), (0.0, 0.0, 0.0), fov=30.0),
                      objects=list(objects), **kw)


def test_deep_chain_of_groups_flattens_without_recursion():
    g = fray.obj(sphere((0.0, 0.0, 0.0), 1.0))
    for _ in range(2000):
        g = fray.group(g).translate((0.001, 0.0, 0.0))
    b = build(_scene(g))
    assert b.quadrics.n_prims == 1
    lo, hi = b.quadrics.bounds
    np.testing.assert_allclose((lo + hi) / 2, (2.0, 0.0, 0.0), atol=1e-9)


def test_group_inside_itself_is_an_error_naming_its_path():
    inner = fray.group(fray.obj(sphere((0, 0, 0), 1.0)))
    outer = fray.group(fray.obj(sphere((2, 0, 0), 1.0)), inner, name="loop")
    object.__setattr__(inner, "children", (outer,))  # frozen: only by force
    with pytest.raises(ValueError, match=r"^loop\[1\]\[0\]: group contains itself"):
        build(_scene(outer))


def test_nan_radius_error_names_the_path():
    def fern(depth):
        if depth == 0:
            return fray.obj(cone((0, 0, 0), 0.1, (0, 1, 0), 0.05))
        return fray.group([fern(depth - 1) for _ in range(3)])

    tree = fern(3)
    bad = fray.obj(cone((0, 0, 0), float("nan"), (0, 1, 0), 0.05))
    b2 = list(tree.children[2].children)
    b20 = list(b2[0].children)
    b20[1] = bad
    b2[0] = fray.group(b20)
    tree = fray.group(tree.children[0], tree.children[1], fray.group(b2), name="fern")
    with pytest.raises(ValueError, match=r"^fern\[2\]\[0\]\[1\]: cone radius is NaN"):
        build(_scene(fray.obj(sphere((5, 0, 0), 1.0)), tree))


def test_hundred_thousand_objects_build_quickly():
    build(_scene(fray.obj(sphere((0, 0, 0), 1.0))))  # kernels compiled before the clock
    rng = np.random.default_rng(3)
    mats = [fray.matte((0.5, 0.5, 0.5)), fray.matte((0.9, 0.1, 0.1))]
    g = fray.group([fray.obj(sphere(c, 0.01), mats[i % 2])
                    for i, c in enumerate(rng.uniform(-1, 1, (100_000, 3)).tolist())])
    start = time.perf_counter()
    b = build(_scene(g))
    assert time.perf_counter() - start < 5.0  # ~0.5 s measured; loose for loaded machines
    assert b.quadrics.n_prims == 100_000 and len(b.materials) == 100_000
    assert len(np.unique(b.materials, axis=0)) == 2 and b.names[99_999] == "object 99999"


def test_sphere_under_four_levels_of_transforms_is_exact():
    s = fray.obj(sphere((0.3, -0.2, 0.1), 0.7))
    g = fray.group(s).rotate((1, 2, 3), 40).translate((0.5, 0, 0))
    g = fray.group(g).scale(1.5).rotate((0, 1, 0), -70)
    g = fray.group(g).translate((0, 0.25, -1)).scale(0.8)
    g = fray.group(g).rotate((0, 0, 1), 15)
    m = g.transform @ g.children[0].transform @ g.children[0].children[0].transform @ \
        g.children[0].children[0].children[0].transform
    c = (m @ [0.3, -0.2, 0.1, 1.0])[:3]
    r = 0.7 * 1.5 * 0.8
    b = build(_scene(g))
    rng = np.random.default_rng(1)
    target = c + rng.uniform(-0.5 * r, 0.5 * r, (500, 3))
    o = np.broadcast_to(np.array([0.0, 0.0, 6.0]), (500, 3))
    h = closest_hit(b, o, target - o)
    assert h.hit.all()
    np.testing.assert_allclose(np.linalg.norm(h.position - c, axis=1), r, rtol=1e-9)
    np.testing.assert_allclose(h.normal, (h.position - c) / r, atol=1e-9)


def test_ellipsoid_takes_the_transform_path():
    e = fray.obj(sphere((0, 0, 0), 1.0)).scale((2.0, 0.5, 1.0))
    b = build(_scene(e))
    lo, hi = b.quadrics.bounds
    np.testing.assert_allclose(hi, (2.0, 0.5, 1.0), atol=1e-9)
    h = closest_hit(b, np.array([[0.0, 3.0, 0.0]]), np.array([[0.0, -1.0, 0.0]]))
    np.testing.assert_allclose(h.position[0], (0, 0.5, 0), atol=1e-12)
    np.testing.assert_allclose(h.normal[0], (0, 1, 0), atol=1e-12)


def test_analytic_and_mesh_cones_agree_within_a_pixel_through_render():
    p0, p1 = (0.2, -0.8, 0.1), (-0.3, 0.9, -0.2)
    exact = fray.render(_scene(fray.obj(cone(p0, 0.5, p1, 0.15))), 80, 60, threads=1)
    mesh = fray.render(_scene(fray.obj(primitives.cone(p0, 0.5, p1, 0.15, segments=64))),
                       80, 60, threads=1)
    a, m = exact.alpha > 0.5, mesh.alpha > 0.5
    assert a.sum() > 300
    edge = np.zeros_like(a)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            edge |= a != np.roll(np.roll(a, dy, 0), dx, 1)
    assert not ((a != m) & ~edge).any()


def test_merged_meshes_keep_their_object_ids():
    boxes = [fray.obj(primitives.box((x - 0.3, -0.3, -0.3), (x + 0.3, 0.3, 0.3)))
             for x in (-2.0, 0.0, 2.0)]
    b = build(_scene(fray.obj(sphere((0, 2, 0), 0.3)), *boxes))
    assert len(b.accelerator._geometries) == 1
    o = np.array([[x, 0.0, 5.0] for x in (-2.0, 0.0, 2.0, 0.0, 5.0)])
    o[3] = (0.0, 2.0, 5.0)
    h = closest_hit(b, o, np.array([0.0, 0.0, -1.0]) + 0 * o)
    assert h.obj.tolist() == [1, 2, 3, 0, -1]
    np.testing.assert_allclose(h.t[:3], 4.7, rtol=1e-9)


def test_too_large_a_scene_is_refused_before_the_build(monkeypatch):
    from fray.engine import build as build_module

    monkeypatch.setattr(build_module, "_free_memory", lambda: 1000)
    with pytest.raises(MemoryError, match=r"scene too large: 2 shapes need about .* GiB"):
        build(_scene(fray.obj(sphere((0, 0, 0), 1.0)), fray.obj(sphere((3, 0, 0), 1.0))))


def test_shadows_through_quadrics_opaque_and_transparent():
    from fray.engine.tracer import shadow_transmittance

    tinted = fray.Material(color=(1.0, 0.5, 0.25), diffuse=0.0, transmission=0.8)
    o = np.array([[0.0, 0.0, 5.0], [3.0, 0.0, 5.0], [6.0, 0.0, 5.0]])
    d = np.array([0.0, 0.0, -1.0]) + 0 * o
    b = build(_scene(fray.obj(sphere((0, 0, 0), 1.0), tinted),
                     fray.obj(sphere((3, 0, 0), 1.0))))
    vis = shadow_transmittance(b, o, d, np.full(3, 10.0))
    np.testing.assert_allclose(vis, [[(0.8 * c) ** 2 for c in (1.0, 0.5, 0.25)], [0, 0, 0],
                                     [1, 1, 1]], atol=1e-12)
    b = build(_scene(fray.obj(sphere((3, 0, 0), 1.0))))  # opaque only: the any-hit path
    np.testing.assert_array_equal(shadow_transmittance(b, o, d, np.full(3, 10.0)),
                                  [[1, 1, 1], [0, 0, 0], [1, 1, 1]])


def test_transforms_fold_into_plane_disc_and_box_parameters():
    from fray.shapes import box, disc, plane

    cases = [  # (object, ray origin, direction, expected t or inf)
        (fray.obj(plane((0, 1, 0), 0.0)).rotate((0, 0, 1), 90).translate((2, 0, 0)),
         (5, 0, 0), (-1, 0, 0), 3.0),
        (fray.obj(box((0, 0, 0), (1, 1, 1))).scale(2).translate((1, 0, 0)),
         (5, 1, 1), (-1, 0, 0), 2.0),
        (fray.obj(disc((0, 0, 0), (0, 0, 1), 1.0)).rotate((1, 0, 0), 90).scale(2),
         (1.5, 5, 0), (0, -1, 0), 5.0),
        (fray.obj(disc((0, 0, 0), (0, 0, 1), 1.0)).rotate((1, 0, 0), 90).scale(2),
         (2.5, 5, 0), (0, -1, 0), np.inf),
        (fray.obj(box((-0.5, -0.5, -0.5), (0.5, 0.5, 0.5))).rotate((0, 1, 0), 45),  # XF path
         (0, 0, 5), (0, 0, -1), 5 - 0.5 * np.sqrt(2)),
    ]
    for o, start, d, t in cases:
        h = closest_hit(build(_scene(o)), np.array([start], float), np.array([d], float))
        np.testing.assert_allclose(h.t[0], t, rtol=1e-12)
