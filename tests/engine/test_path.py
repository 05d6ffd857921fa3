"""The path integrator against closed-form answers, after pbrt-v4's integrators_test.cpp
(furnaces) and Mitsuba 3's chi2 module (BSDF sampling against its own pdf).

Furnaces: a closed diffuse sphere of albedo 0.5 seen from inside; every estimate is a
mean over 65 536 paths (σ ≈ 0.0012), checked to 0.005 (pbrt accepts 0.025).
"""

import math

import numpy as np
import pytest
from bsdf_chi2 import ALPHA, CASES, ROUGH_CASES, chi2_p
from bsdf_chi2 import draw as _draw
from bsdf_chi2 import evaluate as _eval
from bsdf_chi2 import incoming as _incoming
from bsdf_chi2 import table as _table

import fray
from fray.engine.build import build
from fray.engine.integrators import INTEGRATORS
from fray.engine.integrators.path import light_power
from fray.geometry.primitives import plane, sphere

BLACK = fray.Sky.constant((0.0, 0.0, 0.0))
INSIDE = fray.look_at((0, 0, 0), (0, 0, -1), fov=90)


def _mean(scene, size=32, spp=64, seed=1, **kw):
    img = fray.render(scene, size, size, spp=spp, seed=seed, integrator="path", **kw)
    return np.asarray(img.beauty, dtype=np.float64)


def _furnace(lights=(), emission=(0.0, 0.0, 0.0), sky=BLACK):
    mt = fray.Material(color=(0.5, 0.5, 0.5), emission=emission)
    return fray.Scene(INSIDE, [fray.obj(sphere(segments=256, rings=128), mt)],
                      lights=list(lights), background=sky, max_depth=64)


def test_registered():
    assert INTEGRATORS["path"].__module__ == "fray.engine.integrators.path"


def test_furnace_point_light():
    """Point light of intensity π at the centre: direct 0.5 per bounce, sum 1."""
    scene = _furnace([fray.point_light((0, 0, 0), intensity=math.pi)])
    assert abs(_mean(scene).mean() - 1.0) < 0.005


def test_furnace_emissive():
    """Emission 0.5 everywhere, found by BSDF sampling alone: 0.5 / (1 - 0.5) = 1."""
    assert abs(_mean(_furnace(emission=(0.5, 0.5, 0.5))).mean() - 1.0) < 0.005


def test_furnace_sphere_light_mis():
    """A sphere light (radius r, intensity π) at the centre lights the wall as the point
    light does, but hides a cosine-weighted share r^2 of the wall behind it, which NEE
    and BSDF samples of it then share by MIS: L = 0.5 / (1 - 0.5 (1 - r^2))."""
    r = 0.2
    scene = _furnace([fray.sphere_light((0, 0, 0), r, intensity=math.pi)])
    assert abs(_mean(scene).mean() - 0.5 / (1 - 0.5 * (1 - r * r))) < 0.005


def _corner_form_factor(x, y):
    """Point-to-parallel-rectangle form factor, the point below one corner (Howell C-11)."""
    a, b = math.sqrt(1 + x * x), math.sqrt(1 + y * y)
    return (x / a * math.atan(y / a) + y / b * math.atan(x / b)) / (2 * math.pi)


def test_rect_light_direct_matches_form_factor():
    """Floor (albedo 0.6) under a square light of side 2s at height h, seen straight down
    through a narrow lens at max_depth 1: L = albedo * L_e * F, F from the closed form."""
    s, h, albedo, intensity = 0.5, 1.0, 0.6, 3.0
    light = fray.rect_light((-s, h, -s), (2 * s, 0, 0), (0, 0, 2 * s), intensity=intensity)
    cam = fray.look_at((0, 0.5, 0), (0, 0, 0), up=(0, 0, 1), fov=0.5)
    scene = fray.Scene(cam, [fray.obj(plane(), fray.Material(color=(albedo,) * 3))],
                       lights=[light], background=BLACK, max_depth=1)
    expect = albedo * intensity / (4 * s * s) * 4 * _corner_form_factor(s / h, s / h)
    assert _mean(scene, 8, 256).mean() == pytest.approx(expect, rel=0.01)


def test_convex_objects_in_a_uniform_sky():
    """Under a uniform sky of 1, a convex diffuse sphere shows its albedo; lossless glass
    and a perfect mirror show the sky itself (glass: eta^2 in and out cancel)."""
    sky = fray.Sky.constant((1.0, 1.0, 1.0))
    cam = fray.look_at((0, 0, 4), (0, 0, 0), fov=25)
    for mt, expect in ((fray.Material(color=(0.5, 0.5, 0.5)), 0.5),
                       (fray.glass(), 1.0), (fray.mirror(reflection=1.0), 1.0)):
        scene = fray.Scene(cam, [fray.obj(sphere(segments=128, rings=64), mt)],
                           background=sky, max_depth=64)
        img = fray.render(scene, 24, 24, spp=64, seed=2, integrator="path")
        on = np.asarray(img.alpha) == 1.0
        got = np.asarray(img.beauty, dtype=np.float64)[on].mean()
        assert got == pytest.approx(expect, abs=0.01), mt


def test_emissive_implicit_seen_directly():
    """A black emissive implicit sphere shows exactly its emission (the camera's hit is
    unweighted); its shadow rays take the implicit branch of the visibility test."""
    def ball(x, y, z):
        return fray.sqrt(x * x + y * y + z * z) - 1.0
    shape = fray.implicit(ball, bounds=((-1.1,) * 3, (1.1,) * 3))
    mt = fray.Material(color=(0.0, 0.0, 0.0), emission=(0.25, 0.5, 2.0))
    scene = fray.Scene(fray.look_at((0, 0, 4), (0, 0, 0), fov=20), [fray.obj(shape, mt)],
                       lights=[fray.point_light((0, 3, 3))], background=BLACK)
    img = fray.render(scene, 8, 8, spp=2, integrator="path")
    on = np.asarray(img.alpha) == 1.0
    assert on.sum() > 10
    np.testing.assert_allclose(np.asarray(img.beauty)[on], np.broadcast_to(
        (0.25, 0.5, 2.0), (on.sum(), 3)), rtol=1e-6)


@pytest.mark.parametrize("sampler", ["sobol", "independent"])
def test_deterministic_across_threads_and_seeded(sampler):
    """Every feature at once; the image is bit-identical for 1 and 2 threads, with either
    sampler."""
    mats = [fray.Material(color=(0.7, 0.6, 0.5)), fray.glass(), fray.metal(),
            fray.plastic(), fray.Material(color=(0.2, 0.2, 0.2), emission=(2.0, 1.0, 0.5))]
    objs = [fray.obj(plane(), mats[0])]
    objs += [fray.obj(sphere((x, 0.5, 0), 0.45, segments=24, rings=12), mt)
             for x, mt in zip((-2, -1, 0, 1), mats[1:], strict=True)]
    objs.append(fray.obj(fray.shapes.box((1.6, 0.2, -0.5), (2.0, 0.6, -0.1)), mats[4]))  # proxy
    lights = [fray.point_light((0, 3, 2), intensity=4.0),
              fray.sphere_light((2, 2, 1), 0.3, intensity=3.0),
              fray.rect_light((-1, 2.5, -1), (1, 0, 0), (0, 0, 1), intensity=2.0),
              fray.directional_light((0.3, -1, -0.2), intensity=0.5)]
    scene = fray.Scene(fray.look_at((0, 1.5, 5), (0, 0.5, 0)), objs, lights=lights,
                       max_depth=6, sampler=sampler)
    one = fray.render(scene, 24, 16, spp=4, seed=5, threads=1, integrator="path")
    two = fray.render(scene, 24, 16, spp=4, seed=5, threads=2, integrator="path")
    np.testing.assert_array_equal(one.beauty, two.beauty)
    assert np.isfinite(one.beauty).all() and one.beauty.max() > 0
    other = fray.render(scene, 24, 16, spp=4, seed=6, threads=2, integrator="path")
    assert not np.array_equal(one.beauty, other.beauty)
    assert one.metadata["sampler"] == sampler
    assert fray.render(scene, 8, 6, threads=1).metadata["sampler"] == "independent"  # Whitted


def test_light_power_picks():
    lights = [fray.point_light((0, 1, 0), intensity=1.0),
              fray.rect_light((0, 1, 0), (1, 0, 0), (0, 0, 1), intensity=2.0)]
    built = build(fray.Scene(INSIDE, [fray.obj(sphere(), fray.matte())], lights=lights))
    np.testing.assert_allclose(light_power(built), [4 * math.pi, 4 * math.pi])
    # an emissive exact sphere of radiance L, radius r: a sphere light's 4 pi I, I = pi r^2 L
    glow = fray.obj(fray.shapes.sphere((0, 2, 0), 0.5), fray.Material(emission=(2.0,) * 3))
    built = build(fray.Scene(INSIDE, [fray.obj(sphere(), fray.matte()), glow], lights=lights))
    np.testing.assert_allclose(light_power(built), [4 * math.pi, 4 * math.pi,
                                                    4 * math.pi * math.pi * 0.25 * 2.0])


# -- BSDFs: sampling against pdf (χ², shared with test_bsdf_rough.py), Lambert, energy ---

SMOOTH_CASES = [c for c in CASES if c not in ROUGH_CASES]


@pytest.mark.parametrize("name, mt, theta, entering", SMOOTH_CASES,
                         ids=[f"{c[0]}-{c[2]}" for c in SMOOTH_CASES])
def test_bsdf_sampling_matches_pdf_chi2(name, mt, theta, entering):
    """α = 0.01 with Šidák's correction over every χ² case (bsdf_chi2.CASES)."""
    assert chi2_p(_table(mt), 0, theta, entering) > ALPHA, (name, theta)


def test_lambert_pdf_is_cos_over_pi():
    table = _table(fray.Material(color=(0.3, 0.6, 0.9)))
    d = _incoming(0.7)
    wi, weight, pdf, delta = _draw(table, 0, d, 1000, 3)
    assert not delta.any()
    np.testing.assert_allclose(pdf, wi[:, 2] / math.pi, rtol=1e-12)
    f, pdf_eval = _eval(table, 0, d, wi)
    np.testing.assert_allclose(pdf_eval, pdf, rtol=1e-12)
    np.testing.assert_allclose(f, np.broadcast_to((0.3, 0.6, 0.9), f.shape) / math.pi,
                               rtol=1e-12)  # f = albedo / π
    np.testing.assert_allclose(weight, np.broadcast_to((0.3, 0.6, 0.9), weight.shape))


ENERGY_MATERIALS = [fray.Material(color=(1, 1, 1)), fray.plastic(color=(1, 1, 1)),
                    fray.glass(), fray.mirror(reflection=1.0), fray.metal(color=(1, 1, 1)),
                    fray.Material(diffuse=1, reflection=1, transmission=1, specular=1)]


def test_energy_conserved():
    """mean f cos / pdf <= 1.01 over incoming directions, from outside and (dielectrics,
    with the radiance scaling eta^2 divided out) from inside."""
    table = _table(*ENERGY_MATERIALS)
    rng = np.random.default_rng(7)
    for m in range(len(ENERGY_MATERIALS)):
        for theta in rng.uniform(0, math.pi / 2, 6):
            for entering in (True, False):
                count = 20_000
                d = _incoming(theta)
                wi, weight, _, _ = _draw(table, m, d, count, m, entering)
                refracted = wi[:, 2] < 0
                ior = ENERGY_MATERIALS[m].ior
                eta = 1 / ior if entering else ior
                weight[refracted] /= eta * eta
                assert weight.mean(axis=0).max() <= 1.01, (m, theta, entering)


def ball_scene(tmp_path, shape="fray.geometry.primitives.sphere()"):
    """A scene module of one matte ball under a point light, for the CLI tests."""
    scene = tmp_path / "ball.py"
    scene.write_text("import fray\nimport fray.geometry.primitives\n\n\ndef scene():\n"
                     f"    ball = fray.obj({shape}, fray.matte())\n"
                     "    return fray.Scene(fray.look_at((0, 0, 4)), [ball], "
                     "lights=[fray.point_light((2, 3, 4))])\n")
    return scene


def test_cli_integrator_path(tmp_path):
    """`fray render --integrator path` renders with it and records it and its sampler
    (--sampler, default the scene's: sobol) in the EXR."""
    from fray.cli import main

    scene = ball_scene(tmp_path)
    out = tmp_path / "ball.exr"
    assert main(["render", str(scene), "-o", str(out), "-W", "8", "-H", "6", "--quiet",
                 "--integrator", "path"]) == 0
    meta = fray.Image.load(out).metadata
    assert meta["integrator"] == "path" and meta["sampler"] == "sobol"
    other = tmp_path / "other.exr"
    assert main(["render", str(scene), "-o", str(other), "-W", "8", "-H", "6", "--quiet",
                 "--integrator", "path", "--sampler", "independent"]) == 0
    assert fray.Image.load(other).metadata["sampler"] == "independent"
