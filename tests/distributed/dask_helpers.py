"""The distributed tests' scene, its in-process reference renders, and the check that
two images have the same pixels (a module of its own: `conftest` is a shared name)."""

from pathlib import Path

import numpy as np

import fray
from fray.scene.loader import load_scene

MOVING = Path(__file__).parent / "scenes" / "moving.py"
W, H = 32, 24  # tiny: the point is which pixels, not how many
FPS = 24.0


def reference(n=None, aa=None, seed=0, **params):
    """The single-process render of frame `n` (None: the still at t = 0)."""
    t, frame = (None, None) if n is None else (n / FPS, n)
    scene, _ = load_scene(str(MOVING), params, t=t, frame=frame)
    return fray.render(scene, W, H, aa=aa, seed=seed)


def same_pixels(a, b):
    """Every plane of the two images equal, bit for bit (NaN where NaN)."""
    assert a.names == b.names
    for name in a.names:
        assert np.array_equal(a[name], b[name], equal_nan=True), name
    return True


def roundtrip(img, path):
    """`img` as it reads back from an EXR (what a frame file holds)."""
    img.save(path, preview=False)
    return fray.Image.load(path)
