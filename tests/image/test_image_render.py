"""render_image: sample placement, supersampling, determinism, the two evaluators."""

import numpy as np
import pytest

import fray
import fray.image as fi
from fray.image.render import strata


def coords(x, y):
    return fi.rgb((x, y, 0.0))


def test_one_sample_sits_at_the_pixel_centre():
    img = fi.render_image(coords, 4, 2, spp=1)  # window x in [-2, 2], y in [-1, 1]
    assert np.allclose(img.beauty[0, :, 0], [-1.5, -0.5, 0.5, 1.5])
    assert np.allclose(img.beauty[:, 0, 1], [0.5, -0.5])


def test_strata():
    assert strata(1) == (1, 1) and strata(4) == (2, 2) and strata(8) == (2, 4)
    assert strata(7) == (1, 7) and strata(16) == (4, 4)


def test_jittered_samples_average_to_the_pixel_centre_of_a_linear_image():
    img = fi.render_image(coords, 8, 4, spp=64, seed=3)
    plain = fi.render_image(coords, 8, 4, spp=1)
    assert np.allclose(img.beauty, plain.beauty, atol=0.01)
    assert not np.array_equal(img.beauty, plain.beauty)


@pytest.mark.parametrize("backend", ["tape", "numpy"])
def test_supersampling_is_deterministic_for_a_seed(backend):
    img = fi.whirl(fi.checker(0.2, (1, 0, 0), (0, 0, 1)), 120, 0.9)
    a = fi.render_image(img, 24, 16, spp=4, seed=5, backend=backend).beauty
    b = fi.render_image(img, 24, 16, spp=4, seed=5, backend=backend).beauty
    c = fi.render_image(img, 24, 16, spp=4, seed=6, backend=backend).beauty
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_supersampling_measures_coverage():
    """A half-plane edge through a pixel: the pixel's value is the covered fraction."""
    edge = fi.where(lambda x, y: fray.expr.lt(x, 0.3), 1.0, 0.0)
    img = fi.render_image(edge, 1, 1, spp=256, seed=1, window=(0, 0, 1, 1))
    assert img.beauty[0, 0, 0] == pytest.approx(0.3, abs=1 / 16)


def test_tape_and_numpy_evaluators_agree():
    img = fi.blend(fi.rotate(fi.checker(0.3, (0.9, 0.2, 0.1), 0.7), 20),
                   fi.radial_gradient(radius=1.2), fi.linear_gradient())
    a = fi.render_image(img, 32, 20, spp=4, seed=2, backend="tape")
    b = fi.render_image(img, 32, 20, spp=4, seed=2, backend="numpy")
    assert a.metadata["image_backend"] == "tape" and b.metadata["image_backend"] == "numpy"
    assert np.allclose(a.beauty, b.beauty, atol=1e-6)


def test_grey_images_fill_three_channels_and_constants_work():
    g = fi.render_image(lambda x, y: 0.25, 3, 2, backend="numpy")
    assert np.array_equal(g.beauty, np.full((2, 3, 3), 0.25, np.float32))
    t = fi.render_image(lambda x, y: (0.1, 0.2, 0.3), 3, 2, backend="tape")
    assert np.allclose(t.beauty, [0.1, 0.2, 0.3])


@pytest.mark.parametrize("backend", ["tape", "numpy"])
def test_the_wrong_number_of_channels_is_one_clear_error(backend):
    def two(x, y):
        return (x, y)

    with pytest.raises(fi.ImageError, match="returned 2 channels, expected 1"):
        fi.render_image(two, 4, 4, backend=backend)


def test_an_error_in_the_image_function_names_its_line():
    def broken(x, y):
        return {}["no such key"]

    with pytest.raises(fi.ImageError, match=r"test_image_render.py:\d+: error in the image"):
        fi.render_image(broken, 4, 4)


def test_bad_arguments():
    with pytest.raises(fi.ImageError):
        fi.render_image(coords, 0, 4)
    with pytest.raises(fi.ImageError):
        fi.render_image(coords, 4, 4, backend="gpu")
    with pytest.raises(fi.ImageError):
        fi.render_image("not a function", 4, 4)
