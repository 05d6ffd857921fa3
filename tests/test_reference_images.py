"""Reference-image regression tests: every bundled scene, small and seeded, against
renders/reference/<scene>.exr.

Metric: per-pixel absolute difference of the linear beauty, clamped to [0, 1]. A scene
passes when the mean difference is below 2e-3 and fewer than 0.5% of pixels differ
by more than 0.05 (a few silhouette pixels may flip between hit and miss on another
CPU). On failure the render and a difference image are written to tests/output/.
A missing reference fails. Regenerate all references with `make references`.
"""

import os
from pathlib import Path

import numpy as np
import pytest

import fray
from fray.engine.image import Image
from fray.scene.loader import list_scenes, load_scene

ROOT = Path(__file__).resolve().parents[1]
REFERENCES = ROOT / "renders" / "reference"
OUTPUT = ROOT / "tests" / "output"
W, H, SPP, SEED = 80, 60, 2, 7
MEAN_TOL, PIXEL_TOL, PIXEL_FRACTION = 2e-3, 0.05, 0.005
UPDATE = os.environ.get("FRAY_UPDATE_REFERENCES") == "1"

SCENES = [name for name, _ in list_scenes()]


def test_every_bundled_scene_has_a_reference():
    assert SCENES, "no bundled scenes found"
    if UPDATE:
        pytest.skip("updating references")
    missing = [s for s in SCENES if not (REFERENCES / f"{s}.exr").exists()]
    assert not missing, f"missing references (run `make references`): {missing}"


@pytest.mark.slow
@pytest.mark.parametrize("name", SCENES)
def test_scene_matches_reference(name):
    scene, _ = load_scene(name)
    img = fray.render(scene, W, H, spp=SPP, seed=SEED)
    ref_path = REFERENCES / f"{name}.exr"
    if UPDATE:
        REFERENCES.mkdir(parents=True, exist_ok=True)
        img.save(ref_path, preview=True)
        return
    assert ref_path.exists(), f"no reference for {name}: run `make references`"
    ref = Image.load(ref_path)
    got = np.clip(img.beauty, 0, 1)
    want = np.clip(ref.beauty, 0, 1)
    diff = np.abs(got - want).max(axis=2)
    mean, frac = float(diff.mean()), float((diff > PIXEL_TOL).mean())
    if mean >= MEAN_TOL or frac >= PIXEL_FRACTION:
        OUTPUT.mkdir(parents=True, exist_ok=True)
        img.save(OUTPUT / f"{name}.exr")
        Image(np.repeat(diff[..., None], 3, axis=2)).save(OUTPUT / f"{name}.diff.exr")
    assert mean < MEAN_TOL and frac < PIXEL_FRACTION, (
        f"{name}: mean difference {mean:.2e} (tolerance {MEAN_TOL}), {100 * frac:.2f}% of "
        f"pixels off by more than {PIXEL_TOL}; wrote {OUTPUT}/{name}.exr and .diff.exr")
