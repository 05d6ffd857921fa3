"""Whole-pipeline checks of `fray.render` against closed-form answers.

Camera rays are rebuilt here from the pinhole model (pixel centres at spp=1) so that
hit points, shadow predictions and expected radiance can be computed independently.
"""

import os
import subprocess
import sys

import numpy as np
import pytest

import fray
from fray.geometry.primitives import box, plane, sphere

BLACK = fray.Sky.constant((0.0, 0.0, 0.0))
NO_AMBIENT = (0.0, 0.0, 0.0)


def unit_sphere_field(cx=0.0, cy=0.0, cz=0.0, r=1.0):
    def f(x, y, z):
        return fray.sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2) - r
    return f


def implicit_sphere(center=(0.0, 0.0, 0.0), r=1.0):
    c = np.asarray(center, dtype=float)
    return fray.implicit(unit_sphere_field(*c, r), bounds=(c - 1.1 * r, c + 1.1 * r))


def pixel_rays(camera, width, height):
    """(H, W, 3) unit directions through the pixel centres, as the renderer makes them."""
    eye, right, up, fwd = camera.basis()
    tan_half = np.tan(np.radians(camera.fov) / 2)
    aspect = width / height
    px, py = np.meshgrid(np.arange(width), np.arange(height))
    sx = (2.0 * (px + 0.5) / width - 1.0) * tan_half * aspect
    sy = (1.0 - 2.0 * (py + 0.5) / height) * tan_half
    d = fwd + sx[..., None] * right + sy[..., None] * up
    return eye, d / np.linalg.norm(d, axis=-1, keepdims=True)


def pixel_of(camera, point, width, height):
    """(row, column) of the pixel that sees world `point`."""
    eye, right, up, fwd = camera.basis()
    v = np.asarray(point, dtype=float) - eye
    tan_half = np.tan(np.radians(camera.fov) / 2)
    sx = (v @ right) / (v @ fwd) / (tan_half * width / height)
    sy = (v @ up) / (v @ fwd) / tan_half
    return int((1.0 - sy) / 2.0 * height), int((sx + 1.0) / 2.0 * width)


# -- analytic geometry: distance and normal -------------------------------------------


@pytest.mark.parametrize("kind", ["mesh", "implicit"])
def test_unit_sphere_depth_and_radial_normal(kind):
    shape = (sphere((0, 0, 0), 1.0, segments=512, rings=256) if kind == "mesh"
             else implicit_sphere())
    cam = fray.look_at((0, 0, 5), (0, 0, 0), fov=30)
    w, h = 33, 25  # odd: the centre pixel's ray is the optical axis
    img = fray.render(fray.Scene(cam, [fray.obj(shape)], background=BLACK), w, h)
    cy, cx = h // 2, w // 2
    # the axis ray meets the mesh at a vertex (segments % 4 == 0, equator ring), so the
    # polygon's depth there is the sphere's: 4 for both
    assert abs(img["depth"][cy, cx] - 4.0) < 1e-4
    np.testing.assert_allclose(img["normal"][cy, cx], [0.0, 0.0, 1.0], atol=1e-3)
    # a wider check: every hit pixel's normal is radial at its (reconstructed) hit point
    eye, d = pixel_rays(cam, w, h)
    hit = np.isfinite(img["depth"])
    assert hit.sum() > 50
    p = eye + img["depth"][hit][:, None] * d[hit]
    r = np.linalg.norm(p, axis=1)
    tol = 1e-4 if kind == "implicit" else 1.0 - np.cos(np.pi / 256) + 1e-5
    assert np.all(np.abs(r - 1.0) < tol)
    np.testing.assert_allclose(img["normal"][hit], p / r[:, None], atol=1e-3)


# -- point light falloff ---------------------------------------------------------------


def _facing_plane_radiance(d, intensity=10.0, albedo=0.8):
    """Centre pixel of a matte plane seen (and lit) head-on from distance d."""
    cam = fray.look_at((0, 0, d), (0, 0, 0), fov=20)
    scene = fray.Scene(
        cam, [fray.obj(plane((0, 0, 1), 0.0, size=4.0), fray.matte((albedo,) * 3))],
        lights=[fray.point_light((0, 0, d), intensity=intensity)],
        background=BLACK, ambient=NO_AMBIENT)
    img = fray.render(scene, 33, 25)
    return img.beauty[12, 16].astype(np.float64)


@pytest.mark.parametrize("d", [2.0, 4.0])
def test_point_light_gives_albedo_intensity_over_d_squared(d):
    rad = _facing_plane_radiance(d)
    np.testing.assert_allclose(rad, 0.8 * 10.0 / d**2, rtol=1e-3)


def test_point_light_falloff_is_exact():
    r2, r4 = _facing_plane_radiance(2.0), _facing_plane_radiance(4.0)
    np.testing.assert_allclose(r2 / r4, 4.0, rtol=1e-6)
    np.testing.assert_allclose(r2, 0.8 * 10.0 / 4.0, rtol=1e-6)


# -- hard shadow ------------------------------------------------------------------------


def _segment_hits_box(p, q, lo, hi):
    """Whether each segment p[i] -> q (q one point) meets the box lo..hi (slab test)."""
    d = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        ta = (lo - p) / d
        tb = (hi - p) / d
    t0 = np.nanmax(np.minimum(ta, tb), axis=1)
    t1 = np.nanmin(np.maximum(ta, tb), axis=1)
    return (t1 >= np.maximum(t0, 0.0)) & (t0 <= 1.0)


def test_box_shadow_darkens_exactly_the_predicted_pixels():
    light = np.array([0.0, 4.0, 0.0])
    lo, hi = np.array([-0.5, 1.5, -0.5]), np.array([0.5, 2.0, 0.5])
    cam = fray.look_at((0, 9, 7), (0, 0, 0), fov=35)
    albedo, ambient, intensity = 0.8, 0.1, 16.0
    scene = fray.Scene(
        cam,
        [fray.obj(plane((0, 1, 0), 0.0, size=20.0), fray.matte((albedo,) * 3),
                  name="ground"),
         fray.obj(box(lo, hi), fray.matte((0.3, 0.3, 0.3)), name="occluder")],
        lights=[fray.point_light(light, intensity=intensity)],
        background=BLACK, ambient=(ambient,) * 3)
    w, h = 96, 72
    img = fray.render(scene, w, h)
    eye, d = pixel_rays(cam, w, h)
    on_ground = img["object_id"] == 0
    p = eye + img["depth"][on_ground][:, None].astype(np.float64) * d[on_ground]
    assert np.all(np.abs(p[:, 1]) < 1e-3)  # the reconstruction lands on the plane
    margin = 0.03
    surely_dark = _segment_hits_box(p, light, lo + margin, hi - margin)
    maybe_dark = _segment_hits_box(p, light, lo - margin, hi + margin)
    lit = ~maybe_dark
    rad = img.beauty[on_ground].astype(np.float64)
    assert surely_dark.sum() > 100 and lit.sum() > 1000
    # under the occluder: the ambient term only
    np.testing.assert_allclose(rad[surely_dark], ambient * albedo, rtol=1e-5)
    # elsewhere: ambient + albedo * I * cos / d^2
    v = light - p[lit]
    dist = np.linalg.norm(v, axis=1)
    expected = ambient * albedo + albedo * intensity * (v[:, 1] / dist) / dist**2
    np.testing.assert_allclose(rad[lit], expected[:, None] * np.ones(3), rtol=1e-3)
    # and the centre, directly below the box, is dark
    cy, cx = pixel_of(cam, (0, 0, 0), w, h)
    assert img["object_id"][cy, cx] == 0
    np.testing.assert_allclose(img.beauty[cy, cx], ambient * albedo, rtol=1e-5)


# -- mirror reflection ------------------------------------------------------------------


def test_45_degree_mirror_shows_emissive_red_wall():
    cam = fray.look_at((0, 0, 5), (0, 0, 0), fov=30)
    red = fray.Material(color=(1, 0, 0), diffuse=0.0, ambient=0.0, emission=(1.0, 0.0, 0.0))
    scene = fray.Scene(
        cam,
        [fray.obj(plane((1, 0, 1), 0.0, size=1.5), fray.mirror(0.9), name="mirror"),
         fray.obj(plane((-1, 0, 0), -3.0, size=10.0), red, name="red wall")],
        background=BLACK, ambient=(0.2, 0.2, 0.2))
    img = fray.render(scene, 33, 25)
    np.testing.assert_allclose(img.beauty[12, 16], [0.9, 0.0, 0.0], atol=1e-6)
    assert img["object_id"][12, 16] == 0


def test_45_degree_mirror_shows_lit_matte_wall():
    cam = fray.look_at((0, 0, 5), (0, 0, 0), fov=30)
    light = np.array([2.0, 0.0, -3.0])  # behind the mirror's plane: no highlight on it
    intensity, albedo = 20.0, 0.7
    scene = fray.Scene(
        cam,
        [fray.obj(plane((1, 0, 1), 0.0, size=1.5), fray.mirror(0.9), name="mirror"),
         fray.obj(plane((-1, 0, 0), -3.0, size=10.0), fray.matte((albedo, 0, 0)))],
        lights=[fray.point_light(light, intensity=intensity)],
        background=BLACK, ambient=NO_AMBIENT)
    img = fray.render(scene, 33, 25)
    v = light - np.array([3.0, 0.0, 0.0])  # the reflected ray meets the wall at (3, 0, 0)
    dist = np.linalg.norm(v)
    wall = albedo * intensity * (-v[0] / dist) / dist**2
    np.testing.assert_allclose(img.beauty[12, 16], [0.9 * wall, 0.0, 0.0], rtol=1e-3,
                               atol=1e-7)


@pytest.mark.parametrize("kind", ["mesh", "implicit"])
def test_mirror_sphere_reflects_what_is_behind_the_camera(kind):
    shape = (sphere((0, 0, 0), 1.0, segments=128, rings=64) if kind == "mesh"
             else implicit_sphere())
    cam = fray.look_at((0, 0, 5), (0, 0, 0), fov=30)
    glow = fray.Material(color=(0, 1, 0), diffuse=0.0, ambient=0.0, emission=(0.0, 2.0, 0.0))
    scene = fray.Scene(
        cam,
        [fray.obj(shape, fray.mirror(0.9)),
         fray.obj(plane((0, 0, -1), -6.0, size=4.0), glow)],  # behind the eye
        background=fray.Sky.constant((0.0, 0.0, 0.3)), ambient=NO_AMBIENT)
    img = fray.render(scene, 33, 25)
    np.testing.assert_allclose(img.beauty[12, 16], [0.0, 1.8, 0.0], atol=1e-4)
    # a corner pixel sees the blue sky directly
    np.testing.assert_allclose(img.beauty[0, 0], [0.0, 0.0, 0.3], atol=1e-6)


# -- glass -----------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["mesh", "implicit"])
def test_glass_sphere_is_bright_and_bounded(kind):
    sky = np.array([0.2, 0.5, 0.9])
    ambient = 0.1
    shape = (sphere((0, 0, 0), 1.0, segments=128, rings=64) if kind == "mesh"
             else implicit_sphere())
    cam = fray.look_at((0, 0, 5), (0, 0, 0), fov=30)
    scene = fray.Scene(cam, [fray.obj(shape, fray.glass(1.5))],
                       background=fray.Sky.constant(tuple(sky)), ambient=(ambient,) * 3,
                       max_depth=8)
    img = fray.render(scene, 33, 25)
    b = img.beauty.astype(np.float64)
    assert np.all(np.isfinite(b))
    on = img["object_id"] == 0
    assert on.sum() > 50
    # Fresnel splits each ray's weight (R + T = 1): never more than what lies behind
    assert np.all(b[on] <= sky + 1e-5)
    centre = b[12, 16]
    assert img["object_id"][12, 16] == 0
    assert np.all(centre > ambient)
    # every branch (4 % reflected, 96 % refracted, internal bounces) ends in the same sky,
    # so a clear sphere is as bright as the sky but for the weight left after max_depth
    np.testing.assert_allclose(centre, sky, rtol=1e-3)


# -- determinism -------------------------------------------------------------------------

_RENDER_SNIPPET = """
import sys, numba, numpy as np, fray
from fray.scene.loader import load_scene
scene, _ = load_scene("showcase")
assert any(type(li).__name__ == "SphereLight" for li in scene.lights)
img = fray.render(scene, 64, 48, spp=4, seed=int(sys.argv[2]))
np.save(sys.argv[1], img.beauty)
print(numba.get_num_threads())
"""


def _render_in_subprocess(tmp_path, threads, seed=0):
    out = tmp_path / f"beauty_{threads}_{seed}.npy"
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads)}
    res = subprocess.run([sys.executable, "-c", _RENDER_SNIPPET, str(out), str(seed)],
                         env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert res.stdout.split()[-1] == str(threads)
    return np.load(out)


def test_bit_identical_for_one_and_two_threads(tmp_path):
    one = _render_in_subprocess(tmp_path, 1)
    two = _render_in_subprocess(tmp_path, 2)
    assert one.shape == (48, 64, 3) and one.dtype == np.float32
    assert np.all(np.isfinite(one)) and one.max() > 0
    assert one.tobytes() == two.tobytes()


def test_seed_changes_the_image_only_when_sampling():
    from fray.scene.loader import load_scene

    scene, _ = load_scene("showcase")
    a = fray.render(scene, 32, 24, spp=2, seed=0).beauty
    b = fray.render(scene, 32, 24, spp=2, seed=1).beauty
    again = fray.render(scene, 32, 24, spp=2, seed=0).beauty
    assert a.tobytes() == again.tobytes()
    assert a.tobytes() != b.tobytes()


# -- AOVs ----------------------------------------------------------------------------------


def test_aovs_object_id_depth_alpha_albedo():
    cam = fray.look_at((0, 0, 6), (0, 0, 0), fov=40)
    red, green, blue = fray.matte((0.9, 0.1, 0.1)), fray.matte((0.1, 0.9, 0.1)), \
        fray.matte((0.1, 0.1, 0.9))
    objects = [
        fray.obj(sphere((-1.2, 0, 0), 0.5), red, name="left"),
        fray.group(fray.obj(implicit_sphere((0, 0, 0), 0.5), green, name="middle"),
                   fray.obj(box((-0.4, -0.4, -0.4), (0.4, 0.4, 0.4)), blue,
                            name="right").translate((1.2, 0, 0))),
    ]
    scene = fray.Scene(cam, objects, background=fray.Sky.constant((0.5, 0.5, 0.5)))
    w, h = 80, 60
    img = fray.render(scene, w, h)
    oid, depth, alpha, alb = img["object_id"], img["depth"], img.alpha, img["albedo"]
    far = np.hypot(6.0, 1.2)  # eye to the side objects' centres
    for k, (centre, mat, near) in enumerate([((-1.2, 0, 0), red, far - 0.5),
                                             ((0, 0, 0), green, 5.5),
                                             ((1.2, 0, 0), blue, 5.6 * far / 6.0)]):
        y, x = pixel_of(cam, centre, w, h)
        assert oid[y, x] == k
        assert alpha[y, x] == 1.0
        np.testing.assert_allclose(alb[y, x], mat.color, atol=1e-6)
        assert abs(depth[y, x] - near) < 0.05
    miss = oid == -1
    assert miss[0, 0] and miss[-1, -1] and miss.sum() > 0.5 * w * h
    assert np.all(np.isposinf(depth[miss])) and np.all(np.isfinite(depth[~miss]))
    assert np.all(alpha[miss] == 0.0) and np.all(alpha[~miss] == 1.0)
    assert np.all(img["normal"][miss] == 0.0) and np.all(alb[miss] == 0.0)
    assert set(np.unique(oid)) == {-1.0, 0.0, 1.0, 2.0}
    np.testing.assert_allclose(img.beauty[miss], 0.5, atol=1e-6)


# -- implicit vs mesh: the nearer hit wins -------------------------------------------------


@pytest.mark.parametrize("implicit_in_front", [False, True])
def test_nearer_of_implicit_and_mesh_wins(implicit_in_front):
    cam = fray.look_at((0, 0, 6), (0, 0, 0), fov=30)
    z_imp, z_box = (1.0, -1.0) if implicit_in_front else (-1.0, 1.0)
    objects = [
        fray.obj(implicit_sphere((0, 0, z_imp), 0.5), fray.matte((0, 1, 0)), name="implicit"),
        fray.obj(box((-0.5, -0.5, z_box - 0.25), (0.5, 0.5, z_box + 0.25)),
                 fray.matte((1, 0, 0)), name="mesh"),
    ]
    img = fray.render(fray.Scene(cam, objects, background=BLACK), 33, 25)
    centre_id = img["object_id"][12, 16]
    centre_depth = img["depth"][12, 16]
    if implicit_in_front:
        assert centre_id == 0
        assert abs(centre_depth - (6.0 - z_imp - 0.5)) < 1e-4
        np.testing.assert_allclose(img["normal"][12, 16], [0, 0, 1], atol=1e-3)
    else:
        assert centre_id == 1
        assert abs(centre_depth - (6.0 - z_box - 0.25)) < 1e-4


def test_image_does_not_depend_on_band_size():
    """Random numbers are keyed by image pixel and light sample, not by band layout."""
    from fray.scene.loader import load_scene

    scene, _ = load_scene("showcase")
    a = fray.render(scene, 48, 36, spp=2, seed=3, bands=1)
    b = fray.render(scene, 48, 36, spp=2, seed=3, bands=7)
    assert np.array_equal(a.beauty, b.beauty)


def test_cli_threads_flag_renders(tmp_path):
    from fray.cli import main

    out = tmp_path / "t.exr"
    assert main(["render", "showcase", "-W", "16", "-H", "12", "--threads", "1", "--quiet",
                 "-o", str(out)]) == 0
    assert out.exists()


# -- integrators -----------------------------------------------------------------------------


def _small_scene():
    cam = fray.look_at((0, 0, 5), (0, 0, 0), fov=30)
    return fray.Scene(cam, [fray.obj(sphere((0, 0, 0), 1.0), fray.matte((0.2, 0.4, 0.6)))],
                      background=BLACK)


def test_unknown_integrator_is_one_clear_error():
    with pytest.raises(ValueError, match=r"unknown integrator 'bdpt'; choose from path, whitted"):
        fray.render(_small_scene(), 8, 6, integrator="bdpt")


def test_integrator_is_recorded_and_whitted_is_the_default():
    scene = _small_scene()
    default = fray.render(scene, 16, 12)
    named = fray.render(scene, 16, 12, integrator="whitted")
    assert default.metadata["integrator"] == named.metadata["integrator"] == "whitted"
    assert default.beauty.tobytes() == named.beauty.tobytes()


def test_a_scene_picks_its_default_integrator_and_the_caller_overrides_it():
    import dataclasses

    scene = dataclasses.replace(_small_scene(), integrator="path")
    own = fray.render(scene, 16, 12, spp=2)
    named = fray.render(_small_scene(), 16, 12, spp=2, integrator="path")
    assert own.metadata["integrator"] == "path"
    assert own.beauty.tobytes() == named.beauty.tobytes()
    assert fray.render(scene, 16, 12, integrator="whitted").metadata["integrator"] == "whitted"
    with pytest.raises(TypeError, match="integrator must be a name"):
        fray.Scene(camera=scene.camera, integrator=1)


def test_driver_runs_any_registered_integrator(monkeypatch):
    """A new integrator is a function in the registry; the driver gives it the camera rays
    and their first hits, and fills the AOVs itself."""
    from fray.engine import integrators

    seen = []

    def constant(band, origins, dirs, first):
        seen.append((band.n_samples, len(dirs), len(first.obj)))
        return np.where(first.obj[:, None] >= 0, 0.25, 0.75) * np.ones((len(dirs), 3))

    monkeypatch.setitem(integrators.INTEGRATORS, "constant", constant)
    scene = _small_scene()
    img = fray.render(scene, 33, 25, spp=2, integrator="constant", bands=5)
    ref = fray.render(scene, 33, 25, spp=2)
    assert img.metadata["integrator"] == "constant"
    assert all(n == nd == nh == 5 * 33 * 2 for n, nd, nh in seen)
    hit = img["object_id"] >= 0
    np.testing.assert_array_equal(img.beauty[hit & (img.alpha == 1)], 0.25)
    np.testing.assert_array_equal(img.beauty[img.alpha == 0], 0.75)
    for k in ("depth", "normal", "albedo", "object_id"):
        assert img[k].tobytes() == ref[k].tobytes()
    assert img.alpha.tobytes() == ref.alpha.tobytes()


@pytest.mark.parametrize("spp", [3, 8])
def test_pixel_means_are_numpys_mean_to_the_bit(monkeypatch, spp):
    """The driver averages each pixel's samples in a kernel; the result is numpy's own
    reshape-and-mean of the radiance the integrator returned, to the last bit."""
    from fray.engine import integrators

    returned = []

    def noise(band, origins, dirs, first):
        rng = np.random.default_rng(band.pixels[0])
        returned.append(rng.standard_normal((len(dirs), 3)) * rng.random((len(dirs), 1)) * 1e3)
        return returned[-1]

    monkeypatch.setitem(integrators.INTEGRATORS, "noise", noise)
    img = fray.render(_small_scene(), 17, 9, spp=spp, integrator="noise", bands=4)
    ref = np.concatenate([r.reshape(-1, spp, 3).mean(axis=1) for r in returned])
    assert img.beauty.tobytes() == ref.astype(np.float32).reshape(9, 17, 3).tobytes()
    from fray.engine.pixel_kernels import pixel_means_kernel

    x = np.concatenate(returned)  # and in float64, before the image's float32
    out = np.full((len(x) // spp + 2, 3), np.nan)
    pixel_means_kernel(0, len(x) // spp, x, spp, 1, out)
    assert out[1:-1].tobytes() == x.reshape(-1, spp, 3).mean(axis=1).tobytes()


def test_cli_integrator_option(tmp_path, capsys):
    from fray.cli import main
    from fray.io.exr import read_exr

    out = tmp_path / "w.exr"
    assert main(["render", "showcase", "-W", "16", "-H", "12", "--quiet",
                 "--integrator", "whitted", "-o", str(out)]) == 0
    assert read_exr(out)[1]["integrator"] == "whitted"
    capsys.readouterr()
    assert main(["render", "showcase", "--integrator", "nope",
                 "-o", str(tmp_path / "x.exr")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "--integrator" in err and "'nope'" in err and "whitted" in err
    assert not (tmp_path / "x.exr").exists()


def test_camera_pixel_rays_are_the_renderers_rays():
    """Camera.pixel_rays (NumPy, for hand tracing) and the camera kernel give the same
    rays at 1 spp."""
    from fray.engine.kernels import camera_rays
    from fray.engine.sampler import INDEPENDENT

    cam = fray.look_at((1.0, 2.0, 5.0), (0.0, 0.3, 0.0), fov=35)
    w, h = 17, 11
    o, d = cam.pixel_rays(w, h)
    eye, r, u, f = cam.basis()
    dirs = np.empty((w * h, 3))
    camera_rays(0, w * h, r, u, f, np.tan(np.radians(cam.fov) / 2), w, h,
                np.arange(w * h, dtype=np.int64), 1, 0, dirs, INDEPENDENT)  # as renders call it
    np.testing.assert_allclose(d, dirs, atol=1e-14)
    np.testing.assert_array_equal(o, np.broadcast_to(eye, o.shape))
