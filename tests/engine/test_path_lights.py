"""Lights only the path integrator samples: the HDR environment map (importance-sampled,
MIS with BSDF samples that escape), emissive meshes (area-sampled, MIS with BSDF hits)
and emissive exact spheres (cone-sampled, MIS with BSDF hits); and the AOVs of the first
non-delta vertex. Checked against closed forms (a convex diffuse sphere in a uniform
environment shows its albedo), against an independent light of the same radiance (the
rect light, the sphere light), and the sampler against the map by a chi^2 test over its
pixels.
"""

import math

import numpy as np
import pytest
from scipy.stats import chi2

import fray
from fray.engine.envmap import tables
from fray.engine.envmap_kernels import _uv, env_pdf, env_radiance, env_sample
from fray.geometry.mesh import Mesh
from fray.geometry.primitives import plane, sphere
from fray.io.exr import write_exr
from fray.scene.environment import Environment

BLACK = fray.Sky.constant((0.0, 0.0, 0.0))
CAM = fray.look_at((0, 0, 4), (0, 0, 0), fov=25)


def _ball_in(background, seed=2):
    scene = fray.Scene(CAM, [fray.obj(sphere(segments=96, rings=48),
                                      fray.Material(color=(0.5, 0.5, 0.5)))],
                       background=background, max_depth=64)
    img = fray.render(scene, 32, 32, spp=64, seed=seed, integrator="path")
    on = np.asarray(img.alpha) == 1.0
    return np.asarray(img.beauty, dtype=np.float64)[on].mean()


def test_constant_environment_equals_uniform_sky(tmp_path):
    """A constant map (from an EXR, strength and rotation applied) lights a convex diffuse
    sphere of albedo 0.5 as the uniform sky does: 0.5 within 0.005 (furnace-style)."""
    path = tmp_path / "grey.exr"
    write_exr(path, {c: np.full((8, 16), 2.0) for c in "RGB"})
    env = fray.environment(str(path), strength=0.5, rotation=30.0)
    got = _ball_in(env)
    assert abs(got - 0.5) < 0.005
    assert abs(got - _ball_in(fray.Sky.constant((1.0, 1.0, 1.0)))) < 0.005


def _map():
    """A map with a bright sun, a dim band and black pixels: every case of the tables."""
    rng = np.random.default_rng(7)
    px = rng.uniform(0.0, 1.0, (12, 24, 3)) ** 3
    px[2, 5] = 50.0
    px[9:, :] = 0.0
    return Environment(px.astype(np.float32), strength=2.0, rotation=75.0)


def test_environment_sampling_follows_the_map_chi2():
    """Directions env_sample draws land in each pixel as often as its share of radiance
    times solid angle (chi^2 over the pixels, expected counts < 5 pooled, alpha 0.01);
    the pdf it returns is env_pdf's, and env_pdf integrates to 1 over the sphere."""
    t = tables(_map())
    h, w = t.pdf.shape
    rng = np.random.default_rng(3)
    n = 60_000
    counts = np.zeros((h, w))
    off = 0  # draws whose pdf env_pdf does not repeat (a pixel edge rounding the other way)
    for u1, u2 in rng.uniform(size=(n, 2)):
        d, pdf = env_sample(t, u1, u2)
        off += not pdf == pytest.approx(env_pdf(t, d), rel=1e-6)
        u, v, _ = _uv(t, d)
        counts[min(int(v * h), h - 1), min(int(u * w), w - 1)] += 1
    assert off <= n // 1000
    expect = n * t.pdf / t.pdf.sum()
    assert counts[expect == 0].sum() == 0  # black pixels are never drawn
    order = np.argsort(expect, axis=None)
    e, c = expect.ravel()[order], counts.ravel()[order]
    keep = e >= 5
    stat = ((c[keep] - e[keep]) ** 2 / e[keep]).sum()
    pooled_e, pooled_c = e[~keep].sum(), c[~keep].sum()
    dof = keep.sum() - 1
    if pooled_e > 0:
        stat += (pooled_c - pooled_e) ** 2 / pooled_e
        dof += 1
    assert chi2.sf(stat, dof) > 0.01
    # midpoint rule on a 4x finer (u, v) grid, directions from the convention itself
    # (module docstring of fray.scene.environment), rotated by the map's 75 degrees
    k = 4
    v, u = np.meshgrid((np.arange(h * k) + 0.5) / (h * k), (np.arange(w * k) + 0.5) / (w * k),
                       indexing="ij")
    theta, phi = v.ravel() * math.pi, (u.ravel() - 0.5) * 2 * math.pi
    x, y, z = np.sin(theta) * np.sin(phi), np.cos(theta), -np.sin(theta) * np.cos(phi)
    a = math.radians(75.0)
    d = np.stack([math.cos(a) * x + math.sin(a) * z, y, -math.sin(a) * x + math.cos(a) * z], 1)
    dw = 2 * math.pi ** 2 * np.sin(theta) / (h * k * w * k)  # solid angle of a grid cell
    integral = sum(env_pdf(t, tuple(di)) * wi for di, wi in zip(d, dw, strict=True))
    assert integral == pytest.approx(1.0, rel=1e-3)


def test_environment_orientation_and_whitted_background():
    """The lat-long convention: straight up is the top row, -z the centre column, +x a
    quarter to the right; rotation 90 turns -z's column to -x. Whitted shows the map."""
    px = np.zeros((4, 8, 3), dtype=np.float32)
    px[0, :, 0] = 1.0  # top row red
    px[1:3, 3:5, 1] = 1.0  # the two columns at the centre green
    px[1:3, 6, 2] = 1.0  # three quarters across blue
    t = tables(Environment(px))
    assert env_radiance(t, (0.0, 1.0, 0.0)) == (1.0, 0.0, 0.0)
    assert env_radiance(t, (0.0, 0.0, -1.0)) == (0.0, 1.0, 0.0)
    assert env_radiance(t, (1.0, 0.0, 0.0)) == (0.0, 0.0, 1.0)
    turned = tables(Environment(px, rotation=90.0))
    assert env_radiance(turned, (-1.0, 0.0, 0.0)) == (0.0, 1.0, 0.0)
    scene = fray.Scene(fray.look_at((0, 0, 0), (0, 0, -1), fov=10), [],
                       background=Environment(px, strength=3.0))
    img = fray.render(scene, 4, 4)
    np.testing.assert_allclose(img.beauty, np.broadcast_to((0.0, 3.0, 0.0), (4, 4, 3)))


def _floor_and_ball():
    return [fray.obj(plane(), fray.Material(color=(0.6, 0.6, 0.6))),
            fray.obj(sphere((0.3, 0.4, 0.0), 0.4, segments=32, rings=16),
                     fray.Material(color=(0.7, 0.3, 0.2)))]


def _render(objects, lights, seed):
    scene = fray.Scene(fray.look_at((0, 1.2, 3.5), (0, 0.6, 0), fov=45), objects,
                       lights=lights, background=BLACK, max_depth=3)
    img = fray.render(scene, 24, 18, spp=64, seed=seed, integrator="path")
    return np.asarray(img.beauty, dtype=np.float64)


def test_emissive_quad_equals_rect_light():
    """A one-quad emissive mesh of radiance L lights the scene as the rect light of the
    same rectangle and intensity L * area does (its radiance is intensity / area): the
    image means agree within 4 standard errors, the error taken from two seeds of each."""
    corner, e1, e2 = np.array([-0.6, 1.5, -0.4]), np.array([1.2, 0, 0]), np.array([0, 0, 0.8])
    radiance = 3.0
    area = float(np.linalg.norm(np.cross(e1, e2)))
    rect = fray.rect_light(tuple(corner), tuple(e1), tuple(e2), intensity=radiance * area)
    quad = Mesh(np.array([corner, corner + e1, corner + e1 + e2, corner + e2]),
                np.array([[0, 1, 2], [0, 2, 3]]))
    glow = fray.obj(quad, fray.Material(color=(0, 0, 0), diffuse=0.0,
                                        emission=(radiance,) * 3))
    a = [_render(_floor_and_ball(), [rect], s) for s in (1, 2)]
    b = [_render(_floor_and_ball() + [glow], [], s) for s in (1, 2)]
    ma, mb = np.mean([x.mean() for x in a]), np.mean([x.mean() for x in b])
    spread = [abs(x[0].mean() - x[1].mean()) / 2 for x in (a, b)]  # ~ sigma of a 2-mean
    assert abs(ma - mb) < 4 * math.hypot(*spread) + 1e-3 * ma, (ma, mb, spread)
    assert abs(ma - mb) < 0.02 * ma


def test_emissive_exact_sphere_is_a_light(monkeypatch):
    """An emissive `fray.shapes` sphere of radiance L is a light: it lights the scene as
    the sphere light of its centre, radius r and intensity L pi r^2 does (means within 4
    standard errors, from two seeds of each), as little noisy, and far less than the same
    sphere stretched 0.1 % into an ellipsoid with its emission found by BSDF samples
    alone (the ellipsoid is a proxy light, `test_path_emitters`: switched off here)."""
    c, r, radiance = (-0.6, 2.4, 0.4), 0.2, 20.0  # out of view: the floor and ball's noise
    light = fray.sphere_light(c, r, intensity=radiance * math.pi * r * r)
    glow = fray.Material(color=(0, 0, 0), diffuse=0.0, emission=(radiance,) * 3)
    ball = fray.obj(fray.shapes.sphere(c, r), glow)
    stretched = fray.obj(fray.shapes.sphere(c, r), glow).scale((1.0, 1.001, 1.0))
    a = [_render(_floor_and_ball(), [light], s) for s in (1, 2)]
    b = [_render(_floor_and_ball() + [ball], [], s) for s in (1, 2)]
    monkeypatch.setattr("fray.engine.build.quadric_proxy", lambda *args: None)
    e = [_render(_floor_and_ball() + [stretched], [], s) for s in (1, 2)]
    ma, mb = np.mean([x.mean() for x in a]), np.mean([x.mean() for x in b])
    spread = [abs(x[0].mean() - x[1].mean()) / 2 for x in (a, b)]
    assert abs(ma - mb) < 4 * math.hypot(*spread) + 1e-3 * ma, (ma, mb, spread)
    assert abs(ma - mb) < 0.02 * ma

    def noise(x):
        return float(np.mean((x[0] - x[1]) ** 2))
    assert noise(b) < 1.5 * noise(a), (noise(a), noise(b))
    assert noise(b) < 0.2 * noise(e), (noise(b), noise(e))


def test_aovs_of_the_first_non_delta_vertex():
    """Seen in a mirror, the albedo and normal AOVs are those of the red wall the mirror
    shows (the path integrator's), not the mirror's (Whitted's, the first hit)."""
    mirror = fray.obj(plane((0, 0, 1), 0.0), fray.mirror(reflection=1.0))
    wall = Mesh(np.array([[-50, -50, 9], [50, -50, 9], [50, 50, 9], [-50, 50, 9.0]]),
                np.array([[0, 1, 2], [0, 2, 3]]))
    red = fray.obj(wall, fray.Material(color=(0.8, 0.1, 0.1)))
    scene = fray.Scene(fray.look_at((0, 0, 4), (0, 0, 0), fov=20), [mirror, red],
                       lights=[fray.point_light((0, 0, 6))], background=BLACK, max_depth=4)
    path = fray.render(scene, 6, 6, spp=2, integrator="path")
    np.testing.assert_allclose(path["albedo"], np.broadcast_to((0.8, 0.1, 0.1), (6, 6, 3)),
                               rtol=1e-6)
    np.testing.assert_allclose(path["normal"][..., 2], -1.0, atol=1e-6)
    whitted = fray.render(scene, 6, 6)
    np.testing.assert_allclose(whitted["albedo"], 1.0)
