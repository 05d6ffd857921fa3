"""Shared test fixtures."""

import os

import numpy as np
import pytest
from hypothesis import settings

import fray

# Property tests draw the same examples on every run (CI included): a run that passes
# here passes there. FRAY_HYPOTHESIS=explore draws new ones, to hunt for failures.
settings.register_profile("fray", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile("explore" if os.environ.get("FRAY_HYPOTHESIS") == "explore" else "fray")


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
