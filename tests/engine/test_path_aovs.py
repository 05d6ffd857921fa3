"""The path integrator's albedo and normal AOVs where a path ends on a light before any
non-delta vertex (`path_kernels.light_aov`) and on emissive surfaces: the light's
radiance capped at 1 and its normal facing the ray, the same on the fused route and the
wavefront, checked against the light's geometry written here."""

import numpy as np
import pytest

import fray
from fray.engine.build import build
from fray.engine.integrators import fused

BLACK = fray.Sky.constant((0.0, 0.0, 0.0))
W = H = 16


def _render(scene, route, monkeypatch, spp=4):
    monkeypatch.setattr(fused, "ENABLED", route == "fused")
    return fray.render(scene, W, H, spp=spp, seed=3, integrator="path")


def _both(scene, monkeypatch, spp=4):
    """The fused route's image and the wavefront's, every plane checked equal."""
    assert fused.eligible(build(scene))
    wave = _render(scene, "wavefront", monkeypatch, spp)
    got = _render(scene, "fused", monkeypatch, spp)
    for k in ("albedo", "normal"):
        np.testing.assert_array_equal(got[k], wave[k])
    np.testing.assert_array_equal(got.beauty, wave.beauty)
    return got


def _rect_scene(color, intensity):
    """Looking up (and a little tilted) at a 2 x 2 rect light facing down at y = 3 that
    fills the middle of the view, a diffuse ball beside it; nothing else: black around."""
    light = fray.rect_light((-1, 3, -1), (2, 0, 0), (0, 0, 2), color=color,
                            intensity=intensity)
    ball = fray.obj(fray.shapes.sphere((1.8, 3.0, 0.0), 0.4), fray.Material(color=(0.3,) * 3))
    return fray.Scene(fray.look_at((0.2, 0, 0.3), (0, 3, 0), fov=70), [ball], [light],
                      background=BLACK, max_depth=3)


def _inside_rect(img_shape, scene, pad=0.15):
    """Pixels whose whole footprint sees the rect light, and those that see none of it
    (nor the ball): by tracing the pixel's corners against the square, written here."""
    eye, right, up, fwd = (np.asarray(v, float) for v in scene.camera.basis())
    tan = np.tan(np.radians(scene.camera.fov) / 2)
    full = np.zeros(img_shape, bool)
    none = np.zeros(img_shape, bool)
    for y in range(img_shape[0]):
        for x in range(img_shape[1]):
            hits = []
            for jx in (-pad, 1 + pad):
                for jy in (-pad, 1 + pad):
                    sx = (2 * (x + jx) / W - 1) * tan
                    sy = (1 - 2 * (y + jy) / H) * tan
                    d = fwd + sx * right + sy * up
                    t = (3.0 - eye[1]) / d[1] if d[1] > 0 else -1.0
                    p = eye + t * d
                    hits.append(t > 0 and abs(p[0]) < 1 and abs(p[2]) < 1)
            full[y, x] = all(hits)
            none[y, x] = not any(hits) and x < W // 2  # the ball is on the right
    return full, none


@pytest.mark.parametrize("color, intensity, albedo", [
    ((1.0, 1.0, 1.0), 40.0, (1.0, 1.0, 1.0)),    # radiance 10: capped at 1
    ((0.6, 0.3, 0.1), 4.0, (0.6, 0.3, 0.1)),     # radiance I / area = the colour
])
def test_a_rect_light_seen_from_the_camera(color, intensity, albedo, monkeypatch):
    """Where every sample sees the light: albedo = its radiance capped at 1, normal = its
    face normal (0, -1, 0), which faces the camera below it; where none does (and no
    surface): 0, as before. Fused and wavefront agree to the bit."""
    scene = _rect_scene(color, intensity)
    img = _both(scene, monkeypatch)
    full, none = _inside_rect((H, W), scene)
    assert full.sum() >= 20 and none.sum() >= 5
    np.testing.assert_allclose(img["albedo"][full], np.broadcast_to(albedo, (full.sum(), 3)),
                               rtol=1e-6)
    np.testing.assert_allclose(img["normal"][full], np.broadcast_to((0, -1, 0), (full.sum(), 3)),
                               atol=1e-6)
    assert not img["albedo"][none].any() and not img["normal"][none].any()
    # the beauty there is the light's radiance, as before (the AOV changes nothing else)
    np.testing.assert_allclose(img.beauty[full], np.broadcast_to(
        np.asarray(color) * intensity / 4, (full.sum(), 3)), rtol=1e-6)


def test_a_rect_light_seen_from_above_faces_the_camera(monkeypatch):
    """The same light seen from above: its normal turned to (0, 1, 0), against the ray."""
    light = fray.rect_light((-1, 0, -1), (2, 0, 0), (0, 0, 2), intensity=40.0)
    scene = fray.Scene(fray.look_at((0, 3, 0), (0, 0, 0), up=(0, 0, -1), fov=30), [], [light],
                       background=BLACK, max_depth=2)
    img = _both(scene, monkeypatch)
    np.testing.assert_allclose(img["normal"], np.broadcast_to((0, 1, 0), (H, W, 3)), atol=1e-6)
    np.testing.assert_allclose(img["albedo"], 1.0)


def _sphere_rays(eye, centre, r, fov, jx, jy):
    """(direction, b, discriminant) of each pixel's ray at offset (jx, jy) against the
    sphere (centre, r), for a camera at eye looking down -z."""
    tan = np.tan(np.radians(fov) / 2)
    ys, xs = np.mgrid[0:H, 0:W]
    d = np.stack([(2 * (xs + jx) / W - 1) * tan, (1 - 2 * (ys + jy) / H) * tan,
                  -np.ones((H, W))], -1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    oc = np.asarray(eye, float) - centre
    b = d @ oc
    return d, b, b * b - (oc @ oc - r * r)


def _on_sphere(eye, centre, r, fov):
    """Pixels all of whose samples meet the sphere (its four corners do)."""
    return np.all([_sphere_rays(eye, centre, r, fov, jx, jy)[2] > 0
                   for jx in (0, 1) for jy in (0, 1)], axis=0)


def test_a_sphere_light_seen_directly_and_in_a_mirror(monkeypatch):
    """A sphere light seen from the camera: albedo its radiance (0.4, 0.2, 0.1), normal
    the sphere's at the hit facing the camera (the pixel's mean over its samples: within
    0.02 of the normal at its centre); seen in a white mirror (the delta chain's light,
    beta 1) the same albedo and the normal it shows the mirror (-z). Fused and wavefront
    agree to the bit."""
    r, eye, fov = 0.5, (0.0, 0.0, 2.5), 30.0
    i = 0.4 * np.pi * r * r  # radiance I / (pi r^2) = 0.4 times the colour
    light = fray.sphere_light((0, 0, 0), r, color=(1.0, 0.5, 0.25), intensity=i)
    scene = fray.Scene(fray.look_at(eye, (0, 0, 0), fov=fov), [], [light], background=BLACK,
                       max_depth=3)
    img = _both(scene, monkeypatch, spp=8)
    alb, nrm = img["albedo"], img["normal"]
    inner = _on_sphere(eye, np.zeros(3), r, fov)
    assert inner.sum() > 20
    np.testing.assert_allclose(alb[inner], np.broadcast_to((0.4, 0.2, 0.1), (inner.sum(), 3)),
                               rtol=1e-6)
    d, b, disc = _sphere_rays(eye, np.zeros(3), r, fov, 0.5, 0.5)
    n = (np.asarray(eye) + (-b - np.sqrt(np.maximum(disc, 0)))[..., None] * d) / r
    assert (np.sum(nrm[inner] * n[inner], axis=-1) > 0.98).all()
    outside = ~np.any([_sphere_rays(eye, np.zeros(3), r, fov, jx, jy)[2] > 0
                       for jx in (0, 1) for jy in (0, 1)], axis=0)
    assert outside.sum() > 20 and not alb[outside].any() and not nrm[outside].any()

    # out of view beside the camera, seen in a mirror at z = -2: a virtual sphere at z = -4.5
    light = fray.sphere_light((1.2, 0, 0.5), r, color=(1.0, 0.5, 0.25), intensity=i)
    mirror = fray.obj(fray.shapes.box((-9, -9, -3), (9, 9, -2)), fray.mirror(reflection=1.0))
    scene = fray.Scene(fray.look_at(eye, (0, 0, 0), fov=fov), [mirror], [light],
                       background=BLACK, max_depth=3)
    img = _both(scene, monkeypatch, spp=8)
    seen = _on_sphere(eye, np.array([1.2, 0, -4.5]), r, fov)
    assert seen.sum() > 3
    np.testing.assert_allclose(img["albedo"][seen],
                               np.broadcast_to((0.4, 0.2, 0.1), (seen.sum(), 3)), rtol=1e-6)
    assert (img["normal"][seen][:, 2] < -0.5).all()


def test_an_emissive_surface_adds_its_emission_to_its_albedo(monkeypatch):
    """An emissive exact sphere (a light of built.emitters, traced): albedo = colour +
    emission capped at 1 per channel; a non-emissive one keeps its colour."""
    glow = fray.obj(fray.shapes.sphere((-0.6, 0, 0), 0.5),
                    fray.Material(color=(0.2, 0.2, 0.2), emission=(2.0, 0.5, 0.1)))
    plain = fray.obj(fray.shapes.sphere((0.6, 0, 0), 0.5), fray.Material(color=(0.3, 0.4, 0.5)))
    scene = fray.Scene(fray.look_at((0, 0, 3), (0, 0, 0), fov=40), [glow, plain], [],
                       background=BLACK, max_depth=2)
    img = _both(scene, monkeypatch)
    oid = img["object_id"]
    on = img.alpha == 1.0
    for k, want in ((0, (1.0, 0.7, 0.3)), (1, (0.3, 0.4, 0.5))):
        got = img["albedo"][on & (oid == k)]
        assert len(got) > 20
        np.testing.assert_allclose(got, np.broadcast_to(want, got.shape), rtol=1e-6)
