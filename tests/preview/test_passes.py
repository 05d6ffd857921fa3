"""The passes: their plan, and a render stopped from its progress callback."""

import threading

import numpy as np
import pytest

import fray
from fray.preview.passes import Cancelled, plan, quick, render_passes, upscale
from fray.scene.loader import load_scene


def test_plan():
    assert [(p.width, p.height, p.spp, p.final) for p in plan(640, 480, 4)] == [
        (160, 120, 1, False), (640, 480, 1, False), (640, 480, 4, True)]
    assert [(p.width, p.height, p.spp, p.final) for p in plan(16, 12, 1)] == [
        (16, 12, 1, True)]


def test_upscale_repeats_pixels():
    small = np.arange(6, dtype=np.float32).reshape(2, 3, 1)
    big = upscale(small, 6, 4)
    assert big.shape == (4, 6, 1)
    assert np.array_equal(big[:, :, 0], np.repeat(np.repeat(small[:, :, 0], 2, 0), 2, 1))


def test_a_raise_from_progress_stops_the_render(scene_file):
    """fray.render catches only KeyboardInterrupt: the preview's own exception, raised
    from progress after the first band, must come out of it, and the next render of the
    same scene must be unaffected."""
    scene, _ = load_scene(str(scene_file))
    bands = []

    def progress(done, total):
        bands.append(done)
        raise Cancelled()

    with pytest.raises(Cancelled):
        fray.render(scene, 32, 24, bands=4, progress=progress)
    assert bands == [4]
    cancel = threading.Event()
    passes = render_passes(scene, 32, 24, 2, cancel=cancel)
    p, img = next(passes)
    assert (p.width, p.height, img.width) == (8, 6, 8)
    cancel.set()
    with pytest.raises(Cancelled):
        next(passes)
    whole = [img for _, img in render_passes(scene, 32, 24, 2)]
    assert np.array_equal(whole[-1].beauty, fray.render(scene, 32, 24, spp=2).beauty)


def test_the_quick_pass_has_one_shadow_ray_per_area_light():
    scene = fray.Scene(camera=fray.look_at((0, 0, 4), (0, 0, 0)),
                       lights=[fray.sphere_light((0, 5, 0), 1.0, samples=16),
                               fray.point_light((1, 1, 1))])
    fast = quick(scene)
    assert [getattr(li, "samples", None) for li in fast.lights] == [1, None]
    assert scene.lights[0].samples == 16 and fast.lights[1] is scene.lights[1]
    assert [p.quick for p in plan(64, 48, 2)] == [True, False, False]
