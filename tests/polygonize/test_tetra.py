"""Marching tetrahedra on the lazy octree vs analytic areas and volumes, and mesh topology."""

import math

import numpy as np
import pytest

from fray.fields import sphere, torus
from fray.polygonize import polygonize


def edge_counts(faces):
    """(undirected edge use counts, number of distinct directed edges, total directed edges)."""
    d = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    _, counts = np.unique(np.sort(d, axis=1), axis=0, return_counts=True)
    return counts, len(np.unique(d, axis=0)), len(d)


@pytest.mark.parametrize("name, field, area, volume", [
    ("sphere", sphere((0.1, 0.0, -0.2), 1.0), 4 * math.pi, 4 / 3 * math.pi),
    ("torus", torus(1.0, 0.4), 4 * math.pi**2 * 0.4, 2 * math.pi**2 * 0.16),
])
def test_converges_to_analytic_area_and_volume(name, field, area, volume):
    m = polygonize(field, depth=6).mesh()
    assert abs(m.area() / area - 1) < 0.01, name
    assert abs(m.volume() / volume - 1) < 0.01, name


@pytest.mark.parametrize("field", [sphere((0, 0, 0), 1.0), torus(1.0, 0.3, axis="z")])
def test_closed_meshes_are_watertight_oriented_without_duplicates(field):
    p = polygonize(field, depth=5)
    counts, distinct_directed, directed = edge_counts(p.faces)
    assert (counts == 2).all()  # every edge in exactly two faces
    assert distinct_directed == directed  # each directed edge once: consistent winding
    assert p.mesh().volume() > 0  # outward
    assert len(np.unique(p.vertices, axis=0)) == len(p.vertices)  # one vertex per edge root
    assert np.isin(np.arange(len(p.vertices)), p.faces).all()


def test_vertices_on_surface_and_exact_normals():
    p = polygonize(sphere((0, 0, 0), 1.0), depth=4)
    r = np.linalg.norm(p.vertices, axis=1)
    assert np.abs(r - 1).max() < 1e-9  # roots refined on the field, not interpolated
    np.testing.assert_allclose(p.normals, p.vertices / r[:, None], atol=1e-9)


def test_resolution_picks_the_depth():
    assert polygonize(sphere((0, 0, 0), 1.0), resolution=20).depth == 5
