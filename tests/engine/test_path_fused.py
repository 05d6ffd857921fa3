"""The path integrator's fused route (`integrators/fused.py`) against its wavefront and
Embree: exact shapes give the wavefront's image to the bit, triangles in the numba BVH
the hits Embree finds; which scenes take the route."""

from types import SimpleNamespace

import numpy as np
import pytest
from test_path_renders import SEED, SPP, _reference, rough_scene, z_test_passes

import fray
from fray.engine import quadric_layout as ql
from fray.engine.build import build
from fray.engine.bvh import QuadricAccelerator
from fray.engine.embree import MeshAccelerator
from fray.engine.integrators import fused
from fray.geometry.primitives import sphere as mesh_sphere
from fray.scene.environment import Environment


def _exact_scene(background):
    """Every material and light kind on exact shapes (one ellipsoid: an affine row)."""
    mats = [fray.Material(color=(0.7, 0.6, 0.5)), fray.glass(), fray.metal(),
            fray.plastic(), fray.Material(color=(0.2, 0.2, 0.2), emission=(2.0, 1.0, 0.5)),
            fray.Material(color=(0.6, 0.6, 0.6), reflection=0.5, roughness=0.3)]
    objs = [fray.obj(fray.shapes.box((-4, -1, -4), (4, 0, 4)), mats[0])]
    objs += [fray.obj(fray.shapes.sphere((x, 0.5, 0), 0.45), mt)
             for x, mt in zip((-2, -1, 0, 1), mats[1:5], strict=True)]
    objs.append(fray.obj(fray.shapes.sphere((5.0, 1.0, 1.25), 1.0), mats[5]).scale(
        (0.4, 0.3, 0.4)))
    lights = [fray.point_light((0, 3, 2), intensity=4.0),
              fray.sphere_light((2, 2, 1), 0.3, intensity=3.0),
              fray.rect_light((-1, 2.5, -1), (1, 0, 0), (0, 0, 1), intensity=2.0),
              fray.directional_light((0.3, -1, -0.2), intensity=0.5)]
    return fray.Scene(fray.look_at((0, 1.5, 5), (0, 0.5, 0)), objs, lights=lights,
                      max_depth=6, background=background)


def _render(scene, route, monkeypatch, threads=1, **kw):
    monkeypatch.setattr(fused, "ENABLED", route == "fused")
    return fray.render(scene, 24, 16, spp=3, seed=5, threads=threads, integrator="path", **kw)


@pytest.mark.parametrize("background", ["sky", "map"])
def test_exact_shapes_render_the_wavefront_image_to_the_bit(background, monkeypatch):
    """Same samples, same per-ray bodies, same tree: every plane equal, for 1 and 2
    threads; with a sky and with an environment map (its MIS branch)."""
    bg = fray.Sky((0.3, 0.35, 0.4), (0.1, 0.15, 0.3)) if background == "sky" else \
        Environment(np.random.default_rng(1).uniform(0, 1, (8, 16, 3)).astype(np.float32))
    scene = _exact_scene(bg)
    assert fused.eligible(build(scene))
    wave = _render(scene, "wavefront", monkeypatch)
    for threads in (1, 2):
        got = _render(scene, "fused", monkeypatch, threads)
        for k in ("albedo", "normal", "depth", "alpha"):
            np.testing.assert_array_equal(got[k], wave[k])
        np.testing.assert_array_equal(got.beauty, wave.beauty)
    assert wave.beauty.max() > 0


def test_triangles_hit_where_embree_does():
    """Distances and normals of the numba BVH's triangles against Embree's (float32
    traversal, float64 refinement) on a sphere mesh: the same hits, to 1e-9."""
    mesh = mesh_sphere((0.2, -0.1, 0.3), 1.3, segments=16, rings=8)
    f = mesh.faces.astype(np.int64)
    v = mesh.vertices
    qa = QuadricAccelerator(ql.triangles(v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]), threads=1)
    ma = MeshAccelerator([mesh], threads=1)
    rng = np.random.default_rng(3)
    o = rng.normal(size=(4000, 3)) * 3.0
    d = rng.normal(size=(4000, 3)) * 0.3 - o  # towards the sphere, some missing
    d /= np.linalg.norm(d, axis=1)[:, None]
    t, prim, normal = qa.intersect(o, d)
    mh = ma.intersect(o, d)
    te = ma.distances(mh, o, d)
    both = np.isfinite(t) & np.isfinite(te)
    assert both.sum() > 1000 and (np.isfinite(t) != np.isfinite(te)).sum() <= 2
    np.testing.assert_allclose(t[both], te[both], rtol=1e-9)
    _, _, geo, *_ = ma.surface(mh, o, d)
    np.testing.assert_allclose(normal[both], geo[both], atol=1e-9)
    assert (prim[both] == mh.prim[both]).mean() > 0.999


def test_mesh_scene_passes_the_z_test_through_the_fused_route():
    """The rough scene (two sphere meshes, a mesh floor) takes the fused route, and its
    image passes `test_path_renders`' per-pixel Z-test against the reference."""
    scene = rough_scene()
    assert fused.eligible(build(scene))
    mean, var = _reference()
    img = fray.render(scene, mean.shape[1], mean.shape[0], spp=SPP, seed=SEED,
                      integrator="path")
    assert z_test_passes(np.asarray(img.beauty, np.float64), SPP, mean, var) >= 0.9975


def test_which_scenes_take_the_fused_route(monkeypatch):
    """Exact shapes and small meshes do; implicit surfaces, textures and big meshes keep
    the wavefront (the last three decided on stand-ins: building them costs compiles)."""
    cam = fray.look_at((0, 0, 4), (0, 0, 0))
    ball = fray.obj(fray.shapes.sphere((0, 0, 0), 1.0), fray.Material())
    mesh = fray.obj(mesh_sphere(segments=16, rings=8), fray.Material())  # 224 triangles
    built = build(fray.Scene(cam, [ball, mesh]))
    assert fused.eligible(built) and fused.eligible(build(fray.Scene(cam, [])))
    monkeypatch.setattr(fused, "MAX_TRIANGLES", 223)
    assert not fused.eligible(built)
    monkeypatch.setattr(fused, "MAX_TRIANGLES", 224)
    assert fused.eligible(built)
    for change in ({"implicits": [object()]}, {"texturing": object()}):
        assert not fused.eligible(SimpleNamespace(**{**vars(built), **change}))


@pytest.mark.parametrize("case", ["point", "emissive", "sphere_light"])
def test_furnaces_through_the_fused_route(case, monkeypatch):
    """`test_path`'s furnaces (a 65k-triangle sphere mesh, past MAX_TRIANGLES) with the
    route forced onto it: the same closed-form answers within 0.005."""
    from test_path import _furnace, _mean

    monkeypatch.setattr(fused, "MAX_TRIANGLES", 10**6)
    r = 0.2
    scene, want = {
        "point": (_furnace([fray.point_light((0, 0, 0), intensity=np.pi)]), 1.0),
        "emissive": (_furnace(emission=(0.5, 0.5, 0.5)), 1.0),
        "sphere_light": (_furnace([fray.sphere_light((0, 0, 0), r, intensity=np.pi)]),
                         0.5 / (1 - 0.5 * (1 - r * r)))}[case]
    assert fused.eligible(build(scene))
    assert abs(_mean(scene).mean() - want) < 0.005
