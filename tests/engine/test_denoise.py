"""Denoising with Open Image Denoise: closer to a converged render than the noisy input,
HDR radiance kept above 1, and the noisy beauty kept in the EXR as its own layer."""

import numpy as np
from test_path import ball_scene

import fray
from fray.engine.denoise import denoise
from fray.geometry.primitives import plane, sphere

BLACK = fray.Sky.constant((0.0, 0.0, 0.0))


def _scene():
    """A floor and a ball under a bright rect light out of view (just above the top of
    the frame; aimed at (0, 0.2, 0) the camera saw it as a thin strip, whose 20 at 4 spp
    made most of the MSE): the floor below it has radiance about 1.8 (> 1, what an LDR
    denoiser would clamp). White-noise samples: OIDN
    is trained on them (at 4 spp Sobol's image is already 6x closer to the reference
    than the independent one, and OIDN on this 48x36 crop does not improve it)."""
    objs = [fray.obj(plane(), fray.Material(color=(0.6, 0.6, 0.6))),
            fray.obj(sphere((0.6, 0.4, 0.0), 0.4, segments=32, rings=16),
                     fray.Material(color=(0.7, 0.3, 0.2)))]
    light = fray.rect_light((-0.5, 1.1, -0.5), (1, 0, 0), (0, 0, 1), intensity=20.0)
    return fray.Scene(fray.look_at((0, 1.0, 2.5), (0, -0.3, 0), fov=50), objs,
                      lights=[light], background=BLACK, max_depth=3, sampler="independent")


def test_denoised_is_closer_to_the_reference_and_keeps_hdr(tmp_path):
    """A 4-spp render denoised (and with prefiltered guides) has a smaller MSE against a
    128-spp render than the noisy one; radiance above 1 stays above 1; the EXR holds the
    noisy beauty as the layer noisy.R/G/B and says which denoiser ran."""
    scene = _scene()
    ref = fray.render(scene, 48, 36, spp=128, seed=9, integrator="path").beauty
    img = fray.render(scene, 48, 36, spp=4, seed=1, integrator="path", denoise=True)
    noisy = img["noisy"]

    def mse(x):
        return float(np.mean((np.asarray(x, dtype=np.float64) - ref) ** 2))

    assert mse(img.beauty) < 0.5 * mse(noisy), (mse(img.beauty), mse(noisy))
    # OIDN's final-frame recipe: the guides denoised first, then cleanAux
    pre = denoise(noisy, img["albedo"], img["normal"], prefilter=True)
    assert mse(pre) < 0.5 * mse(noisy) and not np.array_equal(pre, img.beauty)
    bright = ref.mean(axis=2) > 1.3
    assert bright.sum() > 20
    assert img.beauty[bright].mean() > 1.3
    assert img.metadata["denoiser"].startswith("oidn")
    out = img.save(tmp_path / "d.exr", preview=False)[0]
    back = fray.Image.load(out)
    np.testing.assert_array_equal(back["noisy"], noisy)
    assert back.metadata["denoiser"] == img.metadata["denoiser"]


def test_cli_denoise(tmp_path):
    """`fray render --denoise` writes the denoised beauty and the noisy layer."""
    from fray.cli import main

    scene = ball_scene(tmp_path, "fray.shapes.sphere((0, 0, 0), 1.0)")
    out = tmp_path / "ball.exr"
    assert main(["render", str(scene), "-o", str(out), "-W", "8", "-H", "6", "--quiet",
                 "--integrator", "path", "--spp", "2", "--denoise"]) == 0
    img = fray.Image.load(out)
    assert "noisy" in img and img.metadata["denoiser"].startswith("oidn")
