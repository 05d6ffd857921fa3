"""Shared test fixtures."""

import numpy as np
import pytest

import fray


@pytest.fixture
def many_spheres():
    """A union of 400 random spheres of radius 0.2 in [-3, 3]^3: a ~5,000-node field.
    Returns (field, centers)."""
    centers = np.random.default_rng(7).uniform(-3, 3, (400, 3))

    def field(x, y, z):
        d = None
        for c in centers:
            s = fray.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2) - 0.2
            d = s if d is None else fray.min(d, s)
        return d

    return field, centers
