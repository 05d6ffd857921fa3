"""Mesh primitives: winding, normals, uv, closedness, area and volume."""

import numpy as np
import pytest

from fray.geometry.mesh import Mesh
from fray.geometry.primitives import box, cone, cylinder, plane, quad, sphere, triangle

P0 = np.array([0.3, -0.2, 0.5])
P1 = np.array([1.3, 1.8, -0.5])

PRIMITIVES = {
    "triangle": lambda: triangle((0, 0, 0), (1, 0, 0), (0, 1, 0)),
    "quad": lambda: quad((0, 0, 0), (2, 0, 0), (2, 1, 0), (0, 1, 0)),
    "plane": lambda: plane(),
    "plane-tilted": lambda: plane((1, -2, 0.5), 1.5, 7.0),
    "plane-x": lambda: plane(normal=(1, 0, 0), size=3.0),
    "box": lambda: box((-1, -2, -3), (1, 2, 3)),
    "sphere": lambda: sphere((1, 2, 3), 2.0, segments=32, rings=16),
    "sphere-coarse": lambda: sphere(radius=1.0, segments=3, rings=2),
    "cylinder": lambda: cylinder(P0, P1, 0.7, segments=24),
    "cylinder-open": lambda: cylinder(P0, P1, 0.7, segments=24, caps=False),
    "cylinder-y": lambda: cylinder((0, 0, 0), (0, 1, 0), 1.0),
    "cone-apex1": lambda: cone(P0, 1.0, P1, 0.0, segments=24),
    "cone-apex0": lambda: cone(P0, 0.0, P1, 1.0, segments=24),
    "frustum": lambda: cone(P0, 1.0, P1, 0.4, segments=24),
    "frustum-widening": lambda: cone(P0, 0.4, P1, 1.0, segments=24),
}
CLOSED = [k for k in PRIMITIVES if k.split("-")[0] in ("box", "sphere", "cylinder", "cone",
                                                      "frustum") and k != "cylinder-open"]


@pytest.mark.parametrize("name", list(PRIMITIVES))
def test_outward_winding_and_unit_normals(name):
    m = PRIMITIVES[name]()
    assert isinstance(m, Mesh)
    assert m.normals is not None and m.uv is not None
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0)
    fn = m.face_normals()
    area2 = np.linalg.norm(fn, axis=1)
    assert (area2 > 0).all(), "no degenerate triangles"
    fn = fn / area2[:, None]
    for k in range(3):  # each corner's shading normal agrees with the winding
        dots = np.einsum("ij,ij->i", fn, m.normals[m.faces[:, k]])
        assert dots.min() > 0.0
    assert ((m.uv >= 0) & (m.uv <= 1)).all()


@pytest.mark.parametrize("name", CLOSED)
def test_closed_and_consistently_wound(name):
    """Welding equal positions, every directed edge appears once, and its reverse once."""
    m = PRIMITIVES[name]()
    _, weld = np.unique(np.round(m.vertices, 9), axis=0, return_inverse=True)
    f = weld.ravel()[m.faces.ravel()].reshape(-1, 3)
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    edges = edges[edges[:, 0] != edges[:, 1]]  # none expected, but poles would make them
    directed, count = np.unique(edges, axis=0, return_counts=True)
    assert (count == 1).all(), "an edge is used twice in the same direction"
    reverse = {tuple(e) for e in directed[:, ::-1]}
    assert {tuple(e) for e in directed} == reverse, "an edge has no opposite (a hole)"
    assert m.volume() > 0


@pytest.mark.parametrize(("segments", "rings", "rel"), [(64, 32, 1e-2), (512, 256, 1e-4)])
def test_sphere_area_volume(segments, rings, rel):
    r = 1.7
    c = np.array([5.0, -3.0, 1e3])
    m = sphere(c, r, segments=segments, rings=rings)
    assert m.n_faces == 2 * segments * (rings - 1)
    assert m.area() == pytest.approx(4 * np.pi * r**2, rel=rel)
    assert m.volume() == pytest.approx(4 / 3 * np.pi * r**3, rel=rel)
    assert m.volume() < 4 / 3 * np.pi * r**3, "inscribed"
    radial = (m.vertices - c) / r
    np.testing.assert_allclose(np.linalg.norm(m.vertices - c, axis=1), r)
    np.testing.assert_allclose(m.normals, radial, atol=1e-9)


def test_sphere_poles_split_per_segment():
    m = sphere(segments=8, rings=4)
    poles = np.abs(np.abs(m.vertices[:, 1]) - 1.0) < 1e-12
    assert poles.sum() == 16
    # One pole vertex per segment, at the segment's middle u.
    np.testing.assert_allclose(np.sort(m.uv[poles & (m.vertices[:, 1] > 0), 0]),
                               (np.arange(8) + 0.5) / 8)


def test_box_exact():
    m = box((-1, -2, -3), (1, 2, 3))
    assert m.n_vertices == 24 and m.n_faces == 12
    assert m.area() == pytest.approx(2 * (2 * 4 + 2 * 6 + 4 * 6))
    assert m.volume() == pytest.approx(2 * 4 * 6)
    # Flat shading: the four vertices of each face share one axis-aligned normal.
    assert len(np.unique(m.normals, axis=0)) == 6
    assert (np.abs(m.normals).sum(axis=1) == 1).all()


def polygon_area(r, n):
    return 0.5 * n * r**2 * np.sin(2 * np.pi / n)


@pytest.mark.parametrize(("r0", "r1"), [(1.0, 1.0), (1.0, 0.0), (0.0, 0.8), (1.2, 0.5),
                                        (0.3, 0.9)])
@pytest.mark.parametrize("segments", [16, 64, 256])
def test_cone_volume_area(r0, r1, segments):
    h = float(np.linalg.norm(P1 - P0))
    m = cone(P0, r0, P1, r1, segments=segments)
    a0, a1 = polygon_area(r0, segments), polygon_area(r1, segments)
    # Exact for the faceted frustum (similar regular polygons) ...
    assert m.volume() == pytest.approx(h / 3 * (a0 + np.sqrt(a0 * a1) + a1), rel=1e-10)
    # ... and close to the smooth one.
    smooth = np.pi * h / 3 * (r0**2 + r0 * r1 + r1**2)
    rel = 2 * (2 * np.pi / segments) ** 2
    assert m.volume() == pytest.approx(smooth, rel=rel)
    slant = np.hypot(h, r0 - r1)
    area = np.pi * (r0 + r1) * slant + np.pi * (r0**2 + r1**2)
    assert m.area() == pytest.approx(area, rel=rel)


def test_cylinder_volume_area():
    m = cylinder((0, 0, 0), (0, 3, 0), 0.5, segments=512)
    assert m.volume() == pytest.approx(np.pi * 0.25 * 3, rel=1e-4)
    assert m.area() == pytest.approx(2 * np.pi * 0.5 * 3 + 2 * np.pi * 0.25, rel=1e-4)
    open_ = cylinder((0, 0, 0), (0, 3, 0), 0.5, segments=512, caps=False)
    assert open_.area() == pytest.approx(2 * np.pi * 0.5 * 3, rel=1e-4)


@pytest.mark.parametrize(("r0", "r1"), [(1.0, 0.0), (0.0, 1.0), (1.0, 0.3), (0.3, 1.0)])
def test_cone_side_normals_follow_slope(r0, r1):
    """Side normals are perpendicular to the generator line and to the tangent."""
    m = cone(P0, r0, P1, r1, segments=32, caps=False)
    axis = (P1 - P0) / np.linalg.norm(P1 - P0)
    n = m.normals
    rel = m.vertices - P0
    h_along = rel @ axis
    radial = rel - h_along[:, None] * axis
    rl = np.linalg.norm(radial, axis=1)
    ok = rl > 1e-9  # not at an apex
    radial[ok] /= rl[ok, None]
    generator = (r1 - r0) * radial + np.linalg.norm(P1 - P0) * axis
    np.testing.assert_allclose(np.einsum("ij,ij->i", n[ok], generator[ok]), 0.0, atol=1e-9)
    assert (np.einsum("ij,ij->i", n[ok], radial[ok]) > 0).all()
    # POV-Ray's cone: the ends are at p0 (radius r0) and p1 (radius r1).
    at0 = np.isclose(h_along, 0.0)
    np.testing.assert_allclose(rl[at0], r0, atol=1e-12)
    np.testing.assert_allclose(rl[~at0], r1, atol=1e-12)


def test_cone_caps_are_flat():
    m = cone(P0, 1.0, P1, 0.5, segments=16)
    axis = (P1 - P0) / np.linalg.norm(P1 - P0)
    dots = m.normals @ axis
    assert (np.isclose(dots, 1.0)).sum() == 17 and (np.isclose(dots, -1.0)).sum() == 17
    assert cone(P0, 1.0, P1, 0.0, segments=16).n_faces == 32  # side + base cap


def test_plane_orientation_and_size():
    m = plane((0, 2, 0), -1.0, size=10.0)  # POV-Ray's plane{2*y, -1}: the plane y = -1
    np.testing.assert_allclose(m.normals, np.tile([0, 1, 0], (4, 1)))
    lo, hi = m.bounds()
    np.testing.assert_allclose(lo, [-5, -1, -5])
    np.testing.assert_allclose(hi, [5, -1, 5])
    assert m.area() == pytest.approx(100.0)
    n = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
    np.testing.assert_allclose(plane((1, -2, 0.5), 1.5).vertices @ n, 1.5)  # n.p = offset


def test_plane_center_keyword_is_deprecated_but_works():
    with pytest.warns(DeprecationWarning, match="plane"):
        m = plane(center=(0, -1, 0), normal=(0, 2, 0), size=10.0)
    np.testing.assert_array_equal(m.vertices, plane((0, 1, 0), -1.0, size=10.0).vertices)
    with pytest.warns(DeprecationWarning, match="plane"):
        m = plane((0, -1, 0), (0, 2, 0), 10.0)  # 0.1's positional (center, normal, size)
    np.testing.assert_array_equal(m.vertices, plane((0, 1, 0), -1.0, size=10.0).vertices)


def test_triangle_and_quad_keep_given_winding():
    t = triangle((0, 0, 0), (0, 1, 0), (1, 0, 0))
    np.testing.assert_allclose(t.normals[0], [0, 0, -1])
    q = quad((0, 0, 0), (1, 0, 0), (1, 0, -1), (0, 0, -1))
    np.testing.assert_allclose(q.normals[0], [0, 1, 0])
    assert q.area() == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda: triangle((0, 0, 0), (1, 1, 1), (2, 2, 2)), "degenerate"),
        (lambda: quad((0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0)), "degenerate"),
        (lambda: box((0, 0, 0), (1, 0, 1)), "lo < hi"),
        (lambda: sphere(radius=-1.0), "radius"),
        (lambda: sphere(segments=2), "segments"),
        (lambda: cone((0, 0, 0), 0.0, (0, 1, 0), 0.0), "radii"),
        (lambda: cone((0, 0, 0), -1.0, (0, 1, 0), 1.0), "radii"),
        (lambda: cone((0, 0, 0), 1.0, (0, 0, 0), 1.0), "coincide"),
        (lambda: plane(normal=(0, 0, 0)), "normal"),
        (lambda: sphere(center=(0, np.nan, 0)), "finite"),
    ],
)
def test_bad_parameters(make, words):
    with pytest.raises(ValueError, match=words):
        make()
