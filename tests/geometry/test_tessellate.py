"""Tessellation: accuracy, closed meshes, exact normals, adaptivity and bad input."""

import math

import numpy as np
import pytest

from fray.expr import AZ, Vec, sqrt
from fray.geometry.curves import circle, crotate, on_surface, polyline, square
from fray.geometry.surfaces import Surface, revol, sphere, torus, tube
from fray.geometry.tessellate import tessellate
from fray.scene.loader import load_scene

R, r = 2.0, 0.7
TORUS_AREA, TORUS_VOLUME = 4 * math.pi**2 * R * r, 2 * math.pi**2 * R * r * r
SPHERE_AREA, SPHERE_VOLUME = 4 * math.pi * 1.5**2, 4 / 3 * math.pi * 1.5**3


def edge_counts(mesh):
    f = mesh.faces.astype(np.int64)
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e[:, 0] * mesh.n_vertices + e[:, 1], return_counts=True)
    return counts


def assert_consistent(mesh, strict=True):
    """Face winding agrees with the vertex normals; normals unit; uv in [0, 1].

    strict=False allows disagreement on a negligible area (the cone that closes a
    seashell's apex meets the exact normals of the whorl at right angles).
    """
    fn = mesh.face_normals()
    area = np.linalg.norm(fn, axis=1)
    agree = np.einsum("ij,ij->i", fn / area[:, None], mesh.normals[mesh.faces].mean(axis=1))
    if strict:
        assert agree.min() > 0.5
    else:
        assert area[agree < 0.5].sum() < 1e-4 * area.sum()
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)
    assert mesh.uv.min() >= 0 and mesh.uv.max() <= 1


@pytest.mark.parametrize("res", [(96, 48), (128, 64)])
def test_torus_area_and_volume_within_half_a_percent(res):
    m = tessellate(torus(R, r), resolution=res)
    assert m.area() == pytest.approx(TORUS_AREA, rel=5e-3)
    assert m.volume() == pytest.approx(TORUS_VOLUME, rel=5e-3)


def test_sphere_area_and_volume_within_half_a_percent():
    m = tessellate(sphere(radius=1.5), resolution=(64, 128))
    assert m.area() == pytest.approx(SPHERE_AREA, rel=5e-3)
    assert m.volume() == pytest.approx(SPHERE_VOLUME, rel=5e-3)


@pytest.mark.parametrize("surface,area,volume", [
    (torus(R, r), TORUS_AREA, TORUS_VOLUME), (sphere(radius=1.5), SPHERE_AREA, SPHERE_VOLUME)])
def test_errors_converge_quadratically(surface, area, volume):
    errs = []
    for n in (16, 32, 64, 128):
        m = tessellate(surface, resolution=(n, n))
        errs.append((abs(m.area() / area - 1), abs(m.volume() / volume - 1)))
    for (a0, v0), (a1, v1) in zip(errs, errs[1:], strict=False):
        assert 3.0 < a0 / a1 < 5.0 and 3.0 < v0 / v1 < 5.0  # halving h quarters the error


def test_torus_mesh_is_closed_and_welded():
    st = {}
    m = tessellate(torus(R, r), resolution=(40, 24), stats=st)
    assert m.n_vertices == 40 * 24 and m.n_faces == 2 * 40 * 24
    assert np.all(edge_counts(m) == 2)
    assert len(np.unique(m.vertices.round(12), axis=0)) == m.n_vertices  # no seam duplicates
    assert st["welded"] == (True, True) and st["closed"] and st["normals"] == "exact"
    assert_consistent(m)


def test_sphere_poles_collapse_and_the_mesh_is_closed():
    st = {}
    m = tessellate(sphere(radius=1.5), resolution=(24, 32), stats=st)
    assert st["poles"] == ["s0", "s1"]
    assert m.n_vertices == 23 * 32 + 2
    assert np.all(edge_counts(m) == 2)
    top = np.flatnonzero(np.isclose(m.vertices[:, 2], 1.5))
    assert len(top) == 1
    np.testing.assert_allclose(m.normals[top[0]], [0, 0, 1], atol=1e-12)
    assert m.volume() > 0
    assert_consistent(m)


def test_normals_are_outward_and_exact():
    m = tessellate(torus(R, r), resolution=(32, 16))
    p = m.vertices
    core = p * [1, 1, 0]
    core = R * core / np.linalg.norm(core, axis=1, keepdims=True)
    np.testing.assert_allclose(m.normals, (p - core) / r, atol=1e-12)


def test_normals_agree_with_finite_differences():
    # a bumpy, traced surface: compare exact normals with central differences
    def f(s, t):
        w = 1.0 + 0.3 * sqrt(1.0 + s * s)
        return Vec(w * s, t + 0.2 * s * t, 0.4 * s * s - 0.3 * t * t * t)

    sf = Surface(f, (-1, 1), (-1, 1), name="bumpy")
    m = tessellate(sf, resolution=(20, 20))
    s, t = (m.uv * 2 - 1).T
    h = 1e-6
    ps = (sf.points(s + h, t) - sf.points(s - h, t)) / (2 * h)
    pt = (sf.points(s, t + h) - sf.points(s, t - h)) / (2 * h)
    n = np.cross(ps, pt)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    np.testing.assert_allclose(m.normals, n, atol=1e-7)


def test_untraceable_surfaces_fall_back_to_central_differences():
    def f(s, t):  # NumPy inside: cannot be traced, still vectorised
        w = R + r * np.cos(s)
        return Vec(w * np.cos(t), w * np.sin(t), r * np.sin(s))

    st = {}
    sf = Surface(f, (0, 2 * math.pi), (0, 2 * math.pi), (True, True), name="numpy torus")
    m = tessellate(sf, resolution=(32, 16), stats=st)
    assert st["normals"].startswith("central differences")
    exact = tessellate(torus(R, r), resolution=(32, 16))
    np.testing.assert_allclose(m.vertices, exact.vertices, atol=1e-12)
    np.testing.assert_allclose(m.normals, exact.normals, atol=1e-6)
    assert np.all(edge_counts(m) == 2)


def test_reversed_ranges_keep_closed_meshes_outward():
    m = tessellate(torus(R, r), s_range=(2 * math.pi, 0), resolution=(48, 24))
    assert m.volume() == pytest.approx(TORUS_VOLUME, rel=2e-2)
    assert_consistent(m)


def test_weld_false_keeps_seams_for_uv():
    m = tessellate(torus(R, r), resolution=(16, 8), weld=False)
    assert m.n_vertices == 17 * 9 and m.uv.max() == 1.0
    assert m.volume() > 0 and set(np.unique(edge_counts(m))) == {1, 2}
    assert_consistent(m)


def test_partial_ranges_are_not_welded():
    st = {}
    m = tessellate(torus(R, r), t_range=(0, math.pi), resolution=(16, 8), stats=st)
    assert st["welded"] == (True, False) and m.n_vertices == 16 * 9


def test_creases_get_split_normals():
    cyl = revol(polyline([(0, 0, 0), (1, 0, 0), (1, 0, 2), (0, 0, 2)]), AZ)
    st = {}
    m = tessellate(cyl, resolution=(12, 32), stats=st)
    assert st["creases"] == 2 and st["poles"] == ["s0", "s1"]
    caps = np.isclose(np.abs(m.normals[:, 2]), 1.0, atol=1e-9)
    assert caps.sum() >= 2 * (3 * 32 + 1)  # cap rings carry the flat cap normal
    assert m.volume() == pytest.approx(2 * math.pi, rel=1e-2)
    assert_consistent(m)


def test_square_tube_is_sharp_and_closed():
    knot = on_surface(torus(2.0, 0.8), lambda t: 2 / 3 * t, lambda t: t, (0, 6 * math.pi))
    m = tessellate(tube(knot, square(0.4)), resolution=(8, 300))
    fn = m.face_normals()
    fn /= np.linalg.norm(fn, axis=1, keepdims=True)
    assert np.einsum("ij,ij->i", fn, m.normals[m.faces].mean(axis=1)).min() > 0.999
    length = np.linalg.norm(np.diff(knot.sample(20001), axis=0), axis=1).sum()
    assert m.volume() == pytest.approx(0.16 * length, rel=1e-2)


def test_seashell_apex_collapses():
    gen = crotate(circle(0.6), (1, 0, 0), 90) + (1.0, 0.0, -1.5)
    st = {}
    shell, _ = load_scene("seashell", {"gen": gen, "kappa": 0.1, "turns": 6}, entry="seashell")
    m = tessellate(shell, resolution=(24, 300), stats=st)
    assert "t0" in st["poles"] and m.n_vertices == 24 * 300 + 1
    assert_consistent(m, strict=False)


def test_tolerance_bounds_the_chord_error():
    sizes = []
    for tol in (1e-2, 1e-3):
        st = {}
        tessellate(torus(R, r), tolerance=tol, stats=st)
        ns, nt = st["resolution"]
        sag_tube = r * (1 - math.cos(math.pi / ns))  # s runs around the tube
        sag_ring = (R + r) * (1 - math.cos(math.pi / nt))
        assert max(sag_tube, sag_ring) <= tol
        assert max(sag_tube, sag_ring) > tol / 8  # and not wastefully fine
        sizes.append(ns * nt)
    assert sizes[1] > 5 * sizes[0]


@pytest.mark.parametrize("kwargs,match", [
    ({"s_range": (1.0, 1.0)}, "'torus'.*s_range"),
    ({"t_range": (0.0, math.nan)}, "'torus'.*t_range"),
    ({"resolution": (0, 8)}, "'torus'.*resolution"),
    ({"resolution": 2.5}, "'torus'.*resolution"),
    ({"tolerance": -1.0}, "'torus'.*tolerance"),
])
def test_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        tessellate(torus(), **kwargs)


def test_bad_surfaces():
    flat = Surface(lambda s, t: (s, t), name="flat")
    with pytest.raises(ValueError, match="'flat' returned 2 components"):
        tessellate(flat, resolution=4)
    holes = Surface(lambda s, t: Vec(s, t, sqrt(0.5 - s)), name="holes")
    with pytest.raises(ValueError, match=r"'holes' gives non-finite points at s=0\.75, t=0"):
        tessellate(holes, resolution=4)
    shape = Surface(lambda s, t: Vec(np.zeros(3), 0.0, 0.0), name="shape")
    with pytest.raises(ValueError, match="'shape'"):
        tessellate(shape, resolution=4)
    scalar = Surface(lambda s, t: Vec(math.cos(s), t, 0.0), name="scalar only")
    with pytest.raises(TypeError, match="'scalar only' cannot be evaluated on arrays"):
        tessellate(scalar, resolution=4)


@pytest.mark.parametrize("name", ["seashell", "deformed_sphere", "knot", "surfaces"])
def test_paper_scene_surfaces_tessellate_cleanly(name):
    """Every parametric surface of the paper's scenes, at the scene's own resolution."""
    scene, _ = load_scene(name)
    surfaces = [o for o in scene.objects if isinstance(o.shape, Surface)]
    assert surfaces
    for o in surfaces:
        m = tessellate(o.shape, resolution=o.resolution)
        assert m.n_faces > 1000 and np.isfinite(m.vertices).all()
        assert_consistent(m, strict=name != "seashell")
