"""Reference image of the `whirl` image module (scenes/whirl.py), small and seeded, against
renders/reference/whirl_image.exr, with the metric of tests/test_reference_images.py.

Regenerate: FRAY_UPDATE_REFERENCES=1 .venv/bin/pytest -q tests/image/test_whirl_reference.py
"""

import os
from pathlib import Path

import numpy as np
import pytest

from fray.engine.image import Image
from fray.image import render_image
from fray.scene.loader import load_scene

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "renders" / "reference" / "whirl_image.exr"
OUTPUT = ROOT / "tests" / "output"
W, H, SPP, SEED = 160, 80, 4, 7
MEAN_TOL, PIXEL_TOL, PIXEL_FRACTION = 2e-3, 0.05, 0.005


@pytest.mark.slow
def test_whirl_matches_reference():
    fn, _ = load_scene("whirl", entry="image")
    img = render_image(fn, W, H, spp=SPP, seed=SEED)
    if os.environ.get("FRAY_UPDATE_REFERENCES") == "1":
        img.save(REFERENCE)
        return
    assert REFERENCE.exists(), "no whirl reference: run with FRAY_UPDATE_REFERENCES=1"
    want = np.clip(Image.load(REFERENCE).beauty, 0, 1)
    diff = np.abs(np.clip(img.beauty, 0, 1) - want).max(axis=2)
    mean, frac = float(diff.mean()), float((diff > PIXEL_TOL).mean())
    if mean >= MEAN_TOL or frac >= PIXEL_FRACTION:
        OUTPUT.mkdir(parents=True, exist_ok=True)
        img.save(OUTPUT / "whirl_image.exr")
    assert mean < MEAN_TOL and frac < PIXEL_FRACTION, (
        f"whirl: mean difference {mean:.2e}, {100 * frac:.2f}% of pixels off by more than "
        f"{PIXEL_TOL}; wrote {OUTPUT}/whirl_image.exr")


def test_the_eight_bit_half_differs_from_the_float_half_because_of_the_bits():
    """The point of the image: the same chain, visibly worse at 8 bits per step, and
    close to the float half again at 16."""

    def off(bits):
        fn, _ = load_scene("whirl", {"bits": bits}, entry="image")
        b = render_image(fn, W, H, spp=1).beauty
        return float((np.abs(b[:, : W // 2] - b[:, W // 2:]).max(axis=2) > 0.1).mean())

    eight, sixteen = off(8), off(16)
    assert eight > 0.02  # misplaced checker edges
    assert sixteen < eight / 5
