"""Witkin-Heckbert particles: on the surface and evenly spread."""

import numpy as np

from fray.fields import sphere, torus
from fray.polygonize.particles import nearest_spacing, particles


def test_particles_end_on_the_surface_evenly_spread():
    r = particles(sphere((0.2, 0.0, 0.0), 1.0), 400, iterations=120)
    dist = np.abs(np.linalg.norm(r.points - (0.2, 0.0, 0.0), axis=1) - 1.0)
    assert dist.max() < 1e-3
    d = nearest_spacing(r.points)
    assert d.std() / d.mean() < 0.2
    np.testing.assert_allclose(r.normals, (r.points - (0.2, 0, 0)), atol=1e-6)


def test_particles_on_a_torus_and_the_nearest_spacing_is_exact():
    r = particles(torus(1.0, 0.35), 300, iterations=120)
    d = nearest_spacing(r.points)
    brute = np.sort(np.linalg.norm(r.points[:, None] - r.points[None], axis=2), axis=1)[:, 1]
    np.testing.assert_allclose(d, brute, rtol=1e-12)
    assert d.std() / d.mean() < 0.2
    assert r.residual < 1e-3
