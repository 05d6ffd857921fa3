"""Render tests of the path integrator after Mitsuba 3's test_renders.py: a small seeded
scene with a rough conductor and a rough dielectric, rendered at W x H with SPP samples,
is compared per pixel with a stored reference mean and per-sample variance by a Z-test
(alpha 0.01, Šidák-corrected over the pixels); it passes where >= 99.75% of the pixels
pass. The reference (renders/reference/path_rough.npz) is the mean of REF_RENDERS
independent renders of SPP samples each (seeds 1000...), the per-sample variance SPP
times their variance; regenerate it with `make references`.
"""

import math
import os
from pathlib import Path

import numpy as np
import pytest
from scipy.special import erfc

import fray
from fray.geometry.primitives import plane, sphere

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "renders" / "reference" / "path_rough.npz"
W, H, SPP, SEED = 48, 36, 64, 3
REF_RENDERS = 64  # x SPP samples per pixel in the reference
UPDATE = os.environ.get("FRAY_UPDATE_REFERENCES") == "1"
GOLD = (1.0, 0.71, 0.29)


def rough_scene(gold_roughness=0.35, glass_roughness=0.25):
    """A rough gold ball and a rough glass ball on a grey floor, lit by a tilted square
    light above the camera and a dim sky."""
    gold = fray.Material(color=GOLD, diffuse=0.0, reflection=1.0, metallic=True,
                         roughness=gold_roughness)
    glass = fray.Material(diffuse=0.0, transmission=1.0, ior=1.5, roughness=glass_roughness)
    objs = [fray.obj(plane(), fray.Material(color=(0.5, 0.5, 0.5))),
            fray.obj(sphere((-0.65, 0.5, 0), 0.5, segments=48, rings=24), gold),
            fray.obj(sphere((0.65, 0.5, 0.2), 0.5, segments=48, rings=24), glass)]
    light = fray.rect_light((-1.2, 2.4, 2.6), (2.4, 0, 0), (0, 0.8, 0.8), intensity=8.0)
    return fray.Scene(fray.look_at((0, 1.3, 4.2), (0, 0.45, 0), fov=34), objs,
                      lights=[light], background=fray.Sky.constant((0.08, 0.088, 0.104)),
                      max_depth=6)


def _render(scene, seed, spp=SPP):
    img = fray.render(scene, W, H, spp=spp, seed=seed, integrator="path")
    return np.asarray(img.beauty, dtype=np.float64)


def _make_reference(scene):
    renders = np.stack([_render(scene, 1000 + k) for k in range(REF_RENDERS)])
    mean = renders.mean(axis=0)
    var = SPP * renders.var(axis=0, ddof=1)
    REFERENCE.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(REFERENCE, mean=mean.astype(np.float32), var=var.astype(np.float32),
                        spp=REF_RENDERS * SPP)


def z_test_passes(image, spp, mean, var, significance=0.01):
    """Fraction of pixels (any channel failing fails the pixel) whose Z-test p-value
    exceeds the Šidák-corrected level; Mitsuba's floor of 1e-4 on the variance keeps
    pixels of constant radiance (the sky) from demanding exact equality."""
    z = np.abs(image - mean) * np.sqrt(spp / np.maximum(var, 1e-4))
    p = erfc(z / math.sqrt(2))  # two-sided
    alpha = 1 - (1 - significance) ** (1 / (image.shape[0] * image.shape[1]))
    return float((p > alpha).all(axis=2).mean())


def _reference():
    if UPDATE:
        _make_reference(rough_scene())
    assert REFERENCE.exists(), f"no reference {REFERENCE}: run `make references`"
    ref = np.load(REFERENCE)
    return ref["mean"].astype(np.float64), ref["var"].astype(np.float64)


def test_rough_scene_matches_reference():
    mean, var = _reference()
    got = _render(rough_scene(), SEED)
    assert np.isfinite(got).all() and got.max() > 0
    frac = z_test_passes(got, SPP, mean, var)
    assert frac >= 0.9975, f"{100 * frac:.2f}% of pixels pass the Z-test"


@pytest.mark.parametrize("change", [{"gold_roughness": 0.2}, {"glass_roughness": 0.6}])
def test_the_z_test_sees_a_change_of_roughness(change):
    """The same test rejects the scene with one roughness changed: it has power (measured
    at seeds 3, 4 with the Sobol sampler: 0.9936, 0.9942 and 0.986, 0.983 of the pixels
    pass, the unchanged scene 0.9994, 0.9988; the noisier glass hides changes to 0.1 or
    0). The reference's variance is the independent sampler's: Sobol's is lower, so the
    test is conservative for it."""
    if UPDATE:
        pytest.skip("updating references")
    mean, var = _reference()
    assert z_test_passes(_render(rough_scene(**change), SEED), SPP, mean, var) < 0.9975


def test_textured_roughness_is_the_constant_roughness():
    """A texture returning a constant roughness renders the path-traced image the
    constant material does, bit for bit: textures reach the path integrator's rows."""
    def ball(mt):
        return fray.Scene(fray.look_at((0, 0, 4), (0, 0, 0), fov=30),
                          [fray.obj(sphere(segments=24, rings=12), mt)],
                          lights=[fray.point_light((2, 3, 4), intensity=20.0)], max_depth=3)
    common = {"color": GOLD, "diffuse": 0.2, "reflection": 0.8, "metallic": True}
    plain = fray.Material(roughness=0.4, **common)
    textured = fray.Material(roughness=lambda x, y, z: 0.4 + 0.0 * x, **common)
    smooth = fray.Material(**common)
    a, b, c = (fray.render(ball(m), 12, 12, spp=2, seed=1, integrator="path").beauty
               for m in (plain, textured, smooth))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
