"""Spot lights (`fray.spot_light`, POV-Ray's spotlight with point_at) in both integrators,
against closed forms written here: the irradiance under the spot, pixel by pixel (a
point light inside the cone, 0 outside, the smoothstep in cos between, POV-Ray's
cubic_spline), its total over a floor, and the power the path integrator picks it by."""

import math

import numpy as np
import pytest

import fray
from fray.engine import layout as L
from fray.engine.build import build
from fray.engine.integrators.path import light_power
from fray.geometry.primitives import plane, sphere

BLACK = fray.Sky.constant((0.0, 0.0, 0.0))
WHITE = fray.Material(color=(1.0, 1.0, 1.0), diffuse=1.0, specular=0.0, ambient=0.0)


def _profile(cos_t, radius, falloff, tightness):
    """Fraction of the intensity sent at cos(angle from the axis) = cos_t (POV-Ray)."""
    lo, hi = math.cos(math.radians(falloff)), math.cos(math.radians(radius))
    u = np.clip((cos_t - lo) / (hi - lo), 0.0, 1.0) if hi > lo else (cos_t >= hi) * 1.0
    return np.where(cos_t > 0, u * u * (3 - 2 * u) * np.maximum(cos_t, 0) ** tightness, 0.0)


def _floor_hits(cam, size):
    """World points where the camera's pixel-centre rays meet the floor y = 0."""
    o, d = cam.pixel_rays(size, size)
    return o + d * (-o[:, 1:2] / d[:, 1:2]), o, d


def _ray_misses(o, d, c, r):
    """True where the ray o + t d (t in 0..1 if d is unnormalised) passes farther than r
    from c."""
    t = np.clip(np.einsum("ij,ij->i", c - o, d) / np.einsum("ij,ij->i", d, d), 0, None)
    return np.linalg.norm(o + d * t[:, None] - c, axis=1) > r


# a tilted spot over a floor, with a small ball in its beam casting a shadow
SPOT, AIM, RADIUS, FALLOFF = np.array([0.3, 1.0, -0.2]), np.array([0.0, 0.0, 0.1]), 20, 35
BALL, BALL_R = SPOT + 0.5 * (AIM - SPOT), 0.12
CAM = fray.look_at((0, 3, 0), (0, 0, 0), up=(0, 0, 1), fov=40)


@pytest.mark.parametrize("integrator, scale", [("whitted", 1.0), ("path", 1 / math.pi)])
@pytest.mark.parametrize("tightness", [0.0, 3.0])
def test_irradiance_under_the_spot_is_the_closed_form(integrator, scale, tightness):
    """Each pixel at 1 spp (its centre) of a white Lambertian floor shows scale * E, E =
    I profile cos / d^2 (Whitted: kd E; path at max_depth 1: albedo / pi E); exactly 0
    outside the cone and in the ball's shadow, as a point light's shadow."""
    size, intensity = 48, 2.5
    light = fray.spot_light(tuple(SPOT), tuple(AIM), color=(1.0, 0.5, 0.25),
                            intensity=intensity, radius=RADIUS, falloff=FALLOFF,
                            tightness=tightness)
    scene = fray.Scene(CAM, [fray.obj(plane(), WHITE),
                             fray.obj(sphere(tuple(BALL), BALL_R, segments=48, rings=24),
                                      WHITE)],
                       lights=[light], background=BLACK, ambient=(0, 0, 0), max_depth=1)
    img = fray.render(scene, size, size, spp=1, seed=1, integrator=integrator)
    got = np.asarray(img.beauty, dtype=np.float64).reshape(-1, 3)
    p, o, d = _floor_hits(CAM, size)
    w = SPOT - p
    dist = np.linalg.norm(w, axis=1)
    axis = (AIM - SPOT) / np.linalg.norm(AIM - SPOT)
    cos_t = -(w / dist[:, None]) @ axis
    e = intensity * _profile(cos_t, RADIUS, FALLOFF, tightness) * w[:, 1] / dist**3
    expect = scale * e[:, None] * np.array([1.0, 0.5, 0.25])
    seen = _ray_misses(o, d, BALL, 1.1 * BALL_R)  # the camera sees the floor there
    lit = _ray_misses(p, w, BALL, 1.1 * BALL_R)
    shadow = seen & ~_ray_misses(p, w, BALL, 0.5 * BALL_R)
    inside = cos_t > math.cos(math.radians(RADIUS))
    outside = cos_t < math.cos(math.radians(FALLOFF))
    band = ~inside & ~outside
    assert min((seen & lit & inside).sum(), (seen & lit & band).sum(), outside.sum(),
               shadow.sum()) >= 10  # every zone is tested
    np.testing.assert_allclose(got[seen & lit], expect[seen & lit], rtol=2e-5, atol=1e-7)
    assert np.all(got[seen & outside] == 0.0)
    assert np.all(got[shadow] == 0.0) and np.all(expect[shadow][:, 0] > 0.0)


def test_path_floor_mean_is_the_spot_power():
    """All of a downward spot's flux lands on the floor in view, so the mean pixel over
    that square (jittered: 16 spp) is albedo / pi * Phi / area, Phi = 2 pi I (1 - (cos
    radius + cos falloff) / 2)."""
    radius, falloff, intensity, albedo, half = 20.0, 40.0, 3.0, 0.7, 1.25
    height = half / 0.5  # the camera's fov below: tan(fov / 2) = 0.5
    cam = fray.look_at((0, height, 0), (0, 0, 0), up=(0, 0, 1),
                       fov=2 * math.degrees(math.atan(0.5)))
    mt = fray.Material(color=(albedo,) * 3, diffuse=1.0, specular=0.0)
    light = fray.spot_light((0, 1, 0), (0, 0, 0), intensity=intensity, radius=radius,
                            falloff=falloff)
    assert math.tan(math.radians(falloff)) < half  # the whole cone is in view
    scene = fray.Scene(cam, [fray.obj(plane(), mt)], lights=[light], background=BLACK,
                       max_depth=1)
    img = fray.render(scene, 32, 32, spp=16, seed=3, integrator="path")
    phi = 2 * math.pi * intensity * (1 - (math.cos(math.radians(radius))
                                          + math.cos(math.radians(falloff))) / 2)
    expect = albedo / math.pi * phi / (2 * half) ** 2
    assert np.asarray(img.beauty, dtype=np.float64).mean() == pytest.approx(expect, rel=5e-3)


@pytest.mark.parametrize("radius, falloff, tightness, rtol", [
    (30.0, 45.0, 0.0, 1e-5), (10.0, 60.0, 3.5, 1e-5), (5.0, 90.0, 0.5, 1e-5),
    (25.0, 25.0, 1.0, 3e-3)])  # a hard edge: the grid's error is first order
def test_power_is_the_intensity_integrated_over_the_sphere(radius, falloff, tightness, rtol):
    """light_power (what the path integrator picks lights by) = the mean rgb intensity
    profile integrated over the whole sphere of directions, by a midpoint grid in
    (cos theta, phi) about +z, the spot's axis tilted off it."""
    color, intensity = (1.0, 0.5, 0.25), 2.0
    pos, aim = (0.5, 1.0, -2.0), (1.0, -1.0, 1.0)
    light = fray.spot_light(pos, aim, color=color, intensity=intensity, radius=radius,
                            falloff=falloff, tightness=tightness)
    scene = fray.Scene(CAM, [fray.obj(plane(), WHITE)], lights=[light])
    (got,) = light_power(build(scene))
    n = 1500
    z = -1 + (np.arange(2 * n) + 0.5) / n
    ph = (np.arange(4 * n) + 0.5) * (2 * math.pi / (4 * n))
    s = np.sqrt(1 - z * z)[:, None]
    axis = np.subtract(aim, pos) / np.linalg.norm(np.subtract(aim, pos))
    cos_t = s * np.cos(ph) * axis[0] + s * np.sin(ph) * axis[1] + z[:, None] * axis[2]
    integral = _profile(cos_t, radius, falloff, tightness).sum() * (1 / n) * (2 * math.pi
                                                                             / (4 * n))
    assert got == pytest.approx(np.mean(color) * intensity * integral, rel=rtol)


@pytest.mark.parametrize("kwargs, error, match", [
    ({"radius": 40, "falloff": 30}, ValueError, "spot light falloff.*at least its radius"),
    ({"radius": 0}, ValueError, "spot light radius.*greater than 0"),
    ({"radius": 30, "falloff": 95}, ValueError, "spot light falloff.*at most 90"),
    ({"radius": 91, "falloff": 95}, ValueError, "spot light radius.*at most 90"),
    ({"falloff": float("nan")}, ValueError, "spot light falloff.*finite"),
    ({"radius": True}, TypeError, "spot light radius.*number"),
    ({"tightness": -1}, ValueError, "spot light tightness.*at least 0"),
    ({"point_at": (0, 2, 0)}, ValueError, "spot light point_at must differ"),
    ({"point_at": (0, 1)}, ValueError, "spot light point_at.*3 finite numbers"),
    ({"position": (0, float("inf"), 0)}, ValueError, "spot light position"),
    ({"intensity": -2}, ValueError, "spot light intensity.*at least 0"),
    ({"color": (1, -1, 0)}, ValueError, "spot light colour"),
])
def test_bad_values_are_one_clear_error(kwargs, error, match):
    args = {"position": (0, 2, 0), "point_at": (0, 0, 0), **kwargs}
    with pytest.raises(error, match=match):
        fray.spot_light(**args)


def test_defaults_are_povrays_and_the_row_holds_them():
    light = fray.spot_light((0, 2, 0), (0, 0, 3))
    assert (light.radius, light.falloff, light.tightness) == (30.0, 45.0, 0.0)
    (row,) = build(fray.Scene(CAM, [fray.obj(plane(), WHITE)], lights=[light])).lights
    assert row[L.LIGHT_KIND] == L.LIGHT_SPOT and row[L.LIGHT_SAMPLES] == 1
    np.testing.assert_array_equal(row[L.LIGHT_POS:L.LIGHT_POS + 3], [0, 2, 0])
    np.testing.assert_allclose(row[L.LIGHT_AXIS:L.LIGHT_AXIS + 3], [0, -0.5547002, 0.8320503])
    assert row[L.LIGHT_COS_RADIUS] == pytest.approx(math.sqrt(3) / 2)
    assert row[L.LIGHT_COS_FALLOFF] == pytest.approx(math.sqrt(0.5))
