"""Colour spaces: round trips, known values, and scikit-image as the independent
reference; segmentation helpers on a drawn scene with known truth."""

import numpy as np
import pytest

from fray.image import (
    SPACES,
    ImageError,
    chroma_mask,
    clean,
    convert,
    hue_mask,
    iou,
    largest_component,
    threshold,
)


def pixels(n=4000, seed=0):
    return np.random.default_rng(seed).random((n // 40, 40, 3))


@pytest.mark.parametrize("space", [s for s in SPACES if s != "linear"])
def test_round_trips_to_1e_6(space):
    rgb = pixels()
    back = convert(convert(rgb, "linear", space), space, "linear")
    np.testing.assert_allclose(back, rgb, atol=1e-6)
    f32 = rgb.astype(np.float32)  # the working type: float32 in, float32 out
    out = convert(f32, "linear", space)
    assert out.dtype == np.float32
    np.testing.assert_allclose(convert(out, space, "linear"), f32, atol=2e-5)


def test_against_scikit_image():
    from skimage import color

    rgb = pixels(seed=1)
    encoded = convert(rgb, "linear", "srgb")
    np.testing.assert_allclose(convert(rgb, "linear", "lab"), color.rgb2lab(encoded),
                               atol=0.02)  # skimage: more digits (1 unit ~ just visible)
    np.testing.assert_allclose(convert(rgb, "linear", "xyz"), color.rgb2xyz(encoded),
                               atol=5e-4)
    np.testing.assert_allclose(convert(rgb, "linear", "hsv"), color.rgb2hsv(encoded),
                               atol=1e-12)
    ycc = convert(rgb, "linear", "ycbcr")  # skimage: studio range, 16..235 of 255
    np.testing.assert_allclose(ycc[..., 0] * 219 + 16, color.rgb2ycbcr(encoded)[..., 0],
                               atol=1e-3)


def test_known_values():
    white = np.ones((1, 1, 3))
    np.testing.assert_allclose(convert(white, "linear", "lab")[0, 0], [100, 0, 0], atol=1e-9)
    np.testing.assert_allclose(convert(white, "linear", "ycbcr")[0, 0], [1, .5, .5], atol=1e-9)
    red = np.array([[[1.0, 0.0, 0.0]]])
    np.testing.assert_allclose(convert(red, "linear", "hsv")[0, 0], [0, 1, 1])
    half = np.full((1, 1, 3), 0.5)
    assert convert(half, "srgb", "linear")[0, 0, 0] == pytest.approx(0.21404114, abs=1e-8)
    hdr = np.full((1, 1, 3), 4.0)  # renders exceed 1: nothing is clamped
    np.testing.assert_allclose(convert(convert(hdr, "linear", "srgb"), "srgb", "linear"), hdr)
    with pytest.raises(ImageError):
        convert(white, "linear", "cmyk")
    with pytest.raises(ImageError):
        convert(np.ones((4, 4)), "linear", "lab")


def test_segmentation_by_hue_cleaned_by_morphology():
    """An orange disc on a grey ramp with salt noise and a specular highlight: the hue
    mask alone is speckled and holed, cleaning gives the disc back."""
    h = w = 64
    y, x = np.mgrid[0:h, 0:w]
    truth = (x - 30) ** 2 + (y - 34) ** 2 <= 15**2
    img = np.repeat((0.1 + 0.5 * x / w)[..., None], 3, axis=2)
    img[truth] = (0.8, 0.3, 0.05)
    img[(x - 25) ** 2 + (y - 29) ** 2 <= 3**2] = 1.0  # highlight: white, no hue
    rng = np.random.default_rng(5)
    img[rng.random((h, w)) < 0.01] = (0.8, 0.3, 0.05)  # orange specks in the background
    raw = hue_mask(img, 0.04)
    assert iou(raw, truth) < 0.97
    cleaned = clean(raw, 1, keep_largest=True)
    assert iou(cleaned, truth) > 0.99
    lum = img @ np.array([0.2126, 0.7152, 0.0722])  # L* >= 50 <=> Y >= (66/116)^3
    np.testing.assert_array_equal(threshold(img, "lab", 0, 50.0), lum >= (66 / 116) ** 3)
    assert np.array_equal(chroma_mask(img, 30), hue_mask(img, 0.04, 0.2, 0.5) & ~(img == 1).all(2))
    assert iou(np.zeros((3, 3)), np.zeros((3, 3))) == 1.0
    assert not largest_component(np.zeros((3, 3), bool)).any()
