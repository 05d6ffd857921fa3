"""Textured materials in renders: the albedo AOV is the texture at the pixel's hit point
(object space), a constant bump changes nothing, NaN is flagged and counted, and a
texture with the wrong channels is one clear error naming the material."""

import numpy as np
import pytest

import fray
from fray.engine.texturing import NAN_COLOUR
from fray.geometry.primitives import sphere
from fray.scene.transform import apply_points
from fray.textures import color_map, marble, scaled
from fray.textures.texture import evaluate

W, H = 40, 30
TEX = scaled(color_map(marble, [(0.0, (0.9, 0.2, 0.1)), (0.5, (0.1, 0.8, 0.3)),
                                (1.0, (0.2, 0.3, 0.9))], smooth=True), 0.4)


def _scene(material):
    ball = fray.obj(sphere((0, 0, 0), 1.0, segments=48, rings=24), material, name="ball")
    ball = ball.rotate((1, 1, 0), 40.0).translate((0.3, 0.2, -0.5))
    return fray.Scene(camera=fray.look_at((0, 0.5, 4.5), (0.2, 0.1, 0), fov=40),
                      objects=[ball], lights=[fray.point_light((3, 4, 5), intensity=30.0)])


def _camera_dirs(scene):
    """Unit directions through the pixel centres (the renderer's formula at spp=1)."""
    eye, right, up, fwd = scene.camera.basis()
    tan_half = np.tan(np.radians(scene.camera.fov) / 2)
    py, px = np.mgrid[0:H, 0:W]
    sx = (2.0 * (px + 0.5) / W - 1.0) * tan_half * (W / H)
    sy = (1.0 - 2.0 * (py + 0.5) / H) * tan_half
    d = np.asarray(fwd) + sx[..., None] * np.asarray(right) + sy[..., None] * np.asarray(up)
    return np.asarray(eye), d / np.linalg.norm(d, axis=-1, keepdims=True)


def test_albedo_is_the_texture_at_the_hit_point_in_object_space():
    scene = _scene(fray.Material(color=TEX))
    img = fray.render(scene, W, H, spp=1)
    eye, dirs = _camera_dirs(scene)
    depth = img["depth"].astype(np.float64)
    hit = np.isfinite(depth)
    assert hit.sum() > 200
    world = eye + depth[hit][:, None] * dirs[hit]
    ball = scene.objects[0]
    local = apply_points(np.linalg.inv(ball.transform), world)
    want = evaluate(TEX, local, channels=3)
    got = img["albedo"][hit]
    # depth is stored as float32: the point is known to ~1e-7 relative
    assert np.max(np.abs(got - want)) < 2e-3
    assert np.std(got[:, 0]) > 0.05  # really textured, not a constant


def test_bump_of_a_constant_changes_nothing():
    plain = fray.render(_scene(fray.plastic((0.7, 0.4, 0.2))), W, H, spp=1)
    bumped = fray.render(_scene(fray.Material(color=(0.7, 0.4, 0.2), specular=0.5,
                                              shininess=80.0,
                                              bump=(lambda x, y, z: 0.0 * x + 0.7, 0.5))),
                         W, H, spp=1)
    for name in plain.names:
        assert np.array_equal(plain[name], bumped[name]), name


def test_bump_map_tilts_normals():
    plain = fray.render(_scene(fray.plastic((0.7, 0.4, 0.2))), W, H, spp=1)
    bumped = fray.render(_scene(fray.Material(
        color=(0.7, 0.4, 0.2), specular=0.5, shininess=80.0,
        bump=(lambda x, y, z: fray.noise(5 * x, 5 * y, 5 * z), 0.2))), W, H, spp=1)
    assert np.mean(np.abs(plain.beauty - bumped.beauty)) > 1e-3


def test_nan_texture_is_flagged_and_counted():
    img = fray.render(_scene(fray.Material(color=lambda x, y, z: fray.sqrt(x - 10.0))),
                      W, H, spp=1)
    hit = img.alpha > 0
    assert np.all(img["albedo"][hit] == np.float32(NAN_COLOUR))
    assert img.metadata["texture_nan_hits"] == int(hit.sum())
    assert np.all(np.isfinite(img.beauty))


def test_wrong_channel_count_names_the_material():
    mat = fray.Material(color=lambda x, y, z: (x, y), name="Bad_Paint")
    with pytest.raises(TypeError, match=r"ball: material Bad_Paint color: .*returned 2 "
                                        r"channels, expected 3"):
        fray.render(_scene(mat), 8, 6)


def test_uv_texture_reads_the_surface_parameters():
    img = fray.render(_scene(fray.Material(color=lambda x, y, z, uv: (uv[0], uv[1], 0.0))),
                      W, H, spp=1)
    alb = img["albedo"][img.alpha > 0]
    assert np.all((alb >= 0.0) & (alb <= 1.0)) and np.ptp(alb[:, 1]) > 0.2
    assert np.all(alb[:, 2] == 0.0)
