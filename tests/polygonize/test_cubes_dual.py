"""Marching cubes and dual contouring on the lazy octree: topology, accuracy, sharp edges,
against analytic shapes and scikit-image's marching cubes on the same lattice."""

import math

import numpy as np
import pytest

from fray import cos, sin
from fray import max as fmax
from fray.expr import compile_tape, trace_scalar
from fray.expr.kernels import eval_points
from fray.fields import box, sphere, torus
from fray.polygonize import polygonize, root_cube
from fray.polygonize.cubes import CASES


def _screw(x, y, z):  # scenes/screw.py: the twisted square, capped
    c, s = cos(1.4 * y), sin(1.4 * y)
    return fmax(abs(x * c + z * s) - 1, abs(-x * s + z * c) - 1, abs(y) - 2.0)


def _saddles(x, y, z):  # many ambiguous faces and cubes at a coarse depth, in a ball
    return fmax(sin(7 * x) * sin(6 * y) * sin(5 * z) + 0.05, x * x + y * y + z * z - 0.8)


SCREW_BOX = ((-1.5, -2.0, -1.5), (1.5, 2.0, 1.5))
SHAPES = {
    "sphere": (sphere((0.1, 0.0, -0.2), 1.0), None),
    "torus": (torus(1.0, 0.3, axis="z"), None),
    "box-minus-sphere": (box() - sphere((0, 0, 0), 1.25), None),
    "screw": (_screw, SCREW_BOX),
    "saddles": (_saddles, ((-1, -1, -1), (1, 1, 1))),
}


def edge_uses(faces):
    """Per undirected edge: (uses in one direction, uses in the other)."""
    d = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    key = np.sort(d, axis=1)
    fwd = d[:, 0] < d[:, 1]
    _, inv = np.unique(key, axis=0, return_inverse=True)
    inv = inv.ravel()
    return np.bincount(inv, fwd), np.bincount(inv, ~fwd)


def test_the_derived_case_table_is_the_classic_shape():
    ntri = (CASES[:, :, 0] >= 0).sum(axis=1)
    assert ntri[0] == ntri[255] == 0 and ntri.max() == 5
    assert ntri[1] == 1 and ntri[3] == 2  # one corner: a triangle; one edge: a quad


@pytest.mark.parametrize("name", list(SHAPES))
def test_marching_cubes_is_watertight_manifold_and_oriented(name):
    field, bounds = SHAPES[name]
    p = polygonize(field, depth=5, bounds=bounds, method="cubes")
    fwd, back = edge_uses(p.faces)
    assert ((fwd == 1) & (back == 1)).all(), name  # each edge in exactly 2 faces, opposite
    assert p.mesh().volume() > 0
    assert len(np.unique(p.vertices, axis=0)) == len(p.vertices)


@pytest.mark.parametrize("name", list(SHAPES))
def test_dual_contouring_is_closed_and_oriented_manifold_where_no_cell_has_two_sheets(name):
    field, bounds = SHAPES[name]
    p = polygonize(field, depth=6 if name == "screw" else 5, bounds=bounds, method="dual")
    fwd, back = edge_uses(p.faces)
    assert (fwd == back).all(), name  # closed, consistently oriented
    uses = set(np.unique(fwd).tolist())
    if name == "screw":  # two sheets through a cell near a crease: an edge in 4 faces
        assert uses == {1, 2}
    else:
        assert uses == {1}, name  # manifold
    assert p.mesh().volume() > 0


@pytest.mark.parametrize("method", ["cubes", "dual"])
@pytest.mark.parametrize("field, area, volume", [
    (sphere((0.1, 0.0, -0.2), 1.0), 4 * math.pi, 4 / 3 * math.pi),
    (torus(1.0, 0.4), 4 * math.pi**2 * 0.4, 2 * math.pi**2 * 0.16),
])
def test_converge_to_analytic_area_and_volume(method, field, area, volume):
    m = polygonize(field, depth=6, method=method).mesh()
    assert abs(m.area() / area - 1) < 0.005
    assert abs(m.volume() / volume - 1) < 0.005


def test_cubes_match_scikit_image_on_the_same_lattice():
    from skimage.measure import marching_cubes

    f = sphere((0.05, -0.1, 0.02), 0.8)
    depth = 5
    p = polygonize(f, depth=depth, method="cubes")
    origin, side = root_cube(f.bounds, depth)
    h, n = side / 2**depth, 2**depth + 1
    g = origin[:, None] + h * np.arange(n)[None, :]
    x, y, z = np.meshgrid(*g, indexing="ij")
    vol = eval_points(compile_tape([trace_scalar(f)]), np.stack([x.ravel(), y.ravel(),
                                                                  z.ravel()]))[0]
    v, faces, _, _ = marching_cubes(vol.reshape(x.shape), 0.0, spacing=(h, h, h))
    assert len(v) == len(p.vertices) and len(faces) == len(p.faces)
    # ours on the sphere (roots refined), theirs interpolated: within a small part of a cell
    r = np.linalg.norm(p.vertices - (0.05, -0.1, 0.02), axis=1)
    assert np.abs(r - 0.8).max() < 1e-9
    np.testing.assert_allclose(np.sort(np.linalg.norm(v + origin - (0.05, -0.1, 0.02),
                                                      axis=1)), np.sort(r), atol=0.02 * h)


def test_dual_vertices_and_normals_on_a_smooth_surface():
    p = polygonize(sphere((0, 0, 0), 1.0), depth=5, method="dual")
    r = np.linalg.norm(p.vertices, axis=1)
    assert np.abs(r - 1).max() < 1e-9  # smooth cells: Newton steps onto F = 0
    np.testing.assert_allclose(p.normals, p.vertices / r[:, None], atol=1e-9)


def test_dual_contouring_keeps_a_box_sharp_where_marching_rounds_it():
    lo, hi = np.array([-0.93, -0.87, -0.91]), np.array([0.89, 0.95, 0.97])
    f = box(lo, hi)
    depth = 5
    h = root_cube((lo, hi), depth)[1] / 2**depth

    def centroid_distance(p):  # exact distance of the face centroids to the box
        c = p.vertices[p.faces].mean(axis=1)
        q = np.abs(c - (lo + hi) / 2) - (hi - lo) / 2
        return np.abs(np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0))

    dual = polygonize(f, depth=depth, method="dual")
    v = dual.vertices
    # the edge x = hi_x, y = hi_y: a vertex on it (within 1e-3 of a cell) in every cell it
    # passes through, away from the corners
    on = np.hypot(v[:, 0] - hi[0], v[:, 1] - hi[1]) < 1e-3 * h
    inner = (v[:, 2] > lo[2] + h) & (v[:, 2] < hi[2] - h)
    assert (on & inner).sum() >= math.floor((hi[2] - lo[2]) / h) - 2
    # and the 8 corners
    corners = np.array([[a[0], b[1], c[2]] for a in (lo, hi) for b in (lo, hi) for c in (lo, hi)])
    assert np.linalg.norm(v[:, None] - corners[None], axis=2).min(axis=0).max() < 1e-3 * h
    assert centroid_distance(dual).max() < 1e-3 * h  # every triangle on the box's faces
    for method in ("tetra", "cubes"):  # the edges chamfered by a good part of a cell
        assert centroid_distance(polygonize(f, depth=depth, method=method)).max() > 0.2 * h
