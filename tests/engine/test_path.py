"""The path integrator against closed-form answers, after pbrt-v4's integrators_test.cpp
(furnaces) and Mitsuba 3's chi2 module (BSDF sampling against its own pdf).

Furnaces: a closed diffuse sphere of albedo 0.5 seen from inside; every estimate is a
mean over 65 536 paths (σ ≈ 0.0012), checked to 0.005 (pbrt accepts 0.025).
"""

import math

import numpy as np
import pytest

import fray
from fray.engine.build import _material_row, build
from fray.engine.integrators import INTEGRATORS
from fray.engine.integrators.bsdf_kernels import eval_batch, sample_batch
from fray.engine.integrators.path import light_power
from fray.engine.layout import MATERIAL_WIDTH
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


def test_deterministic_across_threads_and_seeded():
    """Every feature at once; the image is bit-identical for 1 and 2 threads."""
    mats = [fray.Material(color=(0.7, 0.6, 0.5)), fray.glass(), fray.metal(),
            fray.plastic(), fray.Material(color=(0.2, 0.2, 0.2), emission=(2.0, 1.0, 0.5))]
    objs = [fray.obj(plane(), mats[0])]
    objs += [fray.obj(sphere((x, 0.5, 0), 0.45, segments=24, rings=12), mt)
             for x, mt in zip((-2, -1, 0, 1), mats[1:], strict=True)]
    lights = [fray.point_light((0, 3, 2), intensity=4.0),
              fray.sphere_light((2, 2, 1), 0.3, intensity=3.0),
              fray.rect_light((-1, 2.5, -1), (1, 0, 0), (0, 0, 1), intensity=2.0),
              fray.directional_light((0.3, -1, -0.2), intensity=0.5)]
    scene = fray.Scene(fray.look_at((0, 1.5, 5), (0, 0.5, 0)), objs, lights=lights,
                       max_depth=6)
    one = fray.render(scene, 24, 16, spp=4, seed=5, threads=1, integrator="path")
    two = fray.render(scene, 24, 16, spp=4, seed=5, threads=2, integrator="path")
    np.testing.assert_array_equal(one.beauty, two.beauty)
    assert np.isfinite(one.beauty).all() and one.beauty.max() > 0
    other = fray.render(scene, 24, 16, spp=4, seed=6, threads=2, integrator="path")
    assert not np.array_equal(one.beauty, other.beauty)


def test_light_power_picks():
    lights = [fray.point_light((0, 1, 0), intensity=1.0),
              fray.rect_light((0, 1, 0), (1, 0, 0), (0, 0, 1), intensity=2.0)]
    built = build(fray.Scene(INSIDE, [fray.obj(sphere(), fray.matte())], lights=lights))
    np.testing.assert_allclose(light_power(built), [4 * math.pi, 4 * math.pi])


# -- BSDFs: sampling against pdf (χ²), Lambert's pdf, energy ---------------------------

def _table(*materials):
    return np.array([_material_row(m) for m in materials]).reshape(-1, MATERIAL_WIDTH)


def _incoming(theta):
    """Unit incoming direction (travelling towards the surface, normal +z) at polar angle
    theta from the normal, in the xz-plane."""
    return np.array([math.sin(theta), 0.0, -math.cos(theta)])


def _draw(table, m, d, count, seed, entering=True):
    rng = np.random.default_rng(seed)
    u = rng.random((count, 4))
    dirs = np.ascontiguousarray(np.broadcast_to(d, (count, 3)))
    wi, weight, pdf = np.empty((count, 3)), np.empty((count, 3)), np.empty(count)
    delta = np.empty(count, dtype=bool)
    sample_batch(0, count, table, m, dirs, (0.0, 0.0, 1.0), entering, u, wi, weight, pdf,
                 delta)
    return wi, weight, pdf, delta


def _eval(table, m, d, wi):
    k, pdf = np.empty(len(wi)), np.empty(len(wi))
    dirs = np.ascontiguousarray(np.broadcast_to(d, wi.shape))
    eval_batch(0, len(wi), table, m, dirs, (0.0, 0.0, 1.0), np.ascontiguousarray(wi), k, pdf)
    return k, pdf


def _gammaincc(a, x):
    """Regularised upper incomplete gamma Q(a, x) (Numerical Recipes' gammq): series for
    x < a + 1, Lentz's continued fraction beyond; scipy is not a dependency."""
    if x <= 0:
        return 1.0
    lg = math.lgamma(a)
    if x < a + 1:
        term = total = 1.0 / a
        ap = a
        for _ in range(10000):
            ap += 1
            term *= x / ap
            total += term
            if abs(term) < abs(total) * 1e-15:
                break
        return 1.0 - total * math.exp(-x + a * math.log(x) - lg)
    b = x + 1 - a
    c, d = 1e300, 1 / b
    h = d
    for i in range(1, 10000):
        an = -i * (i - a)
        b += 2
        d = an * d + b
        d = 1e-300 if abs(d) < 1e-300 else d
        c = b + an / c
        c = 1e-300 if abs(c) < 1e-300 else c
        d = 1 / d
        h *= d * c
        if abs(d * c - 1) < 1e-15:
            break
    return math.exp(-x + a * math.log(x) - lg) * h


def test_gammaincc_against_closed_forms():
    for x in (0.1, 1.0, 3.0, 30.0):  # Q(1, x) = e^-x; Q(2, x) = (1 + x) e^-x
        assert _gammaincc(1.0, x) == pytest.approx(math.exp(-x), rel=1e-12)
        assert _gammaincc(2.0, x) == pytest.approx((1 + x) * math.exp(-x), rel=1e-12)


def _chi2_p(table, m, theta, count=200_000, nz=20, nphi=40, seed=0):
    """p-value of the χ² test of `sample`'s non-delta directions (and its share of delta
    samples, as one more cell) against `eval_base`'s pdf integrated over each cell of a
    (cos theta, phi) grid on the whole sphere; cells expecting < 5 are pooled."""
    d = _incoming(theta)
    wi, _, _, delta = _draw(table, m, d, count, seed)
    w = wi[~delta]
    z = np.clip(w[:, 2], -1, 1 - 1e-12)
    phi = np.arctan2(w[:, 1], w[:, 0]) % (2 * np.pi)
    iz = np.minimum(((z + 1) / 2 * nz).astype(int), nz - 1)
    ip = np.minimum((phi / (2 * np.pi) * nphi).astype(int), nphi - 1)
    observed = np.bincount(iz * nphi + ip, minlength=nz * nphi).astype(float)
    sub = 8  # midpoint rule on a sub x sub grid per cell (dω = dz dφ)
    zc = -1 + (np.arange(nz * sub) + 0.5) * 2 / (nz * sub)
    pc = (np.arange(nphi * sub) + 0.5) * 2 * np.pi / (nphi * sub)
    zz, pp = np.meshgrid(zc, pc, indexing="ij")
    s = np.sqrt(1 - zz**2)
    dirs = np.stack([s * np.cos(pp), s * np.sin(pp), zz], -1).reshape(-1, 3)
    _, pdf = _eval(table, m, d, dirs)
    cell = (2 / (nz * sub)) * (2 * np.pi / (nphi * sub))
    expected = count * (pdf.reshape(nz, sub, nphi, sub).sum(axis=(1, 3)) * cell).ravel()
    observed = np.append(observed, delta.sum())
    expected = np.append(expected, max(count - expected.sum(), 0.0))
    small = expected < 5
    obs = np.append(observed[~small], observed[small].sum())
    exp = np.append(expected[~small], expected[small].sum())
    keep = exp > 0
    assert obs[~keep].sum() == 0, "samples where the pdf is zero"
    chi2 = float(((obs[keep] - exp[keep]) ** 2 / exp[keep]).sum())
    return _gammaincc((keep.sum() - 1) / 2, chi2 / 2)


CHI2_MATERIALS = {
    "lambert": fray.Material(color=(0.8, 0.8, 0.8)),
    "plastic": fray.plastic(),
    "mixed": fray.Material(diffuse=0.7, reflection=0.4, transmission=0.3, specular=0.5),
}


@pytest.mark.parametrize("name", sorted(CHI2_MATERIALS))
def test_bsdf_sampling_matches_pdf_chi2(name):
    """α = 0.01 with Šidák's correction over the tests of this parametrisation."""
    tests = len(CHI2_MATERIALS) * 2
    alpha = 1 - (1 - 0.01) ** (1 / tests)
    table = _table(CHI2_MATERIALS[name])
    for theta in (0.3, 1.3):
        assert _chi2_p(table, 0, theta) > alpha, (name, theta)


def test_lambert_pdf_is_cos_over_pi():
    table = _table(fray.Material(color=(0.3, 0.6, 0.9)))
    d = _incoming(0.7)
    wi, weight, pdf, delta = _draw(table, 0, d, 1000, 3)
    assert not delta.any()
    np.testing.assert_allclose(pdf, wi[:, 2] / math.pi, rtol=1e-12)
    k, pdf_eval = _eval(table, 0, d, wi)
    np.testing.assert_allclose(pdf_eval, pdf, rtol=1e-12)
    np.testing.assert_allclose(k, 1 / math.pi, rtol=1e-12)  # f = albedo / π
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


def test_cli_integrator_path(tmp_path):
    """`fray render --integrator path` renders with it and records it in the EXR."""
    from fray.cli import main

    scene = tmp_path / "ball.py"
    scene.write_text("import fray\nfrom fray.geometry.primitives import sphere\n\n\n"
                     "def scene():\n    return fray.Scene(fray.look_at((0, 0, 4)), "
                     "[fray.obj(sphere(), fray.matte())],\n"
                     "                      lights=[fray.point_light((2, 3, 4))])\n")
    out = tmp_path / "ball.exr"
    assert main(["render", str(scene), "-o", str(out), "-W", "8", "-H", "6", "--quiet",
                 "--integrator", "path"]) == 0
    assert fray.Image.load(out).metadata["integrator"] == "path"
