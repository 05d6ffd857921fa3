"""Filters and morphology against their definitions (impulse responses, brute-force 2D
convolution, min/max duality) and against scikit-image where it has the same operator."""

import numpy as np
import pytest
from scipy import ndimage

from fray.image import (
    ImageError,
    bilateral,
    binomial_kernel,
    box,
    closing,
    convolve,
    cross_se,
    dilate,
    disc_se,
    erode,
    gaussian,
    gaussian_kernel,
    laplacian,
    median,
    morph_gradient,
    opening,
    scharr,
    separable,
    sobel,
    square_se,
    tophat,
    unsharp,
)


def impulse(n=41):
    a = np.zeros((n, n))
    a[n // 2, n // 2] = 1.0
    return a


@pytest.mark.parametrize("sigma", [1.0, 2.5])
def test_gaussian_of_an_impulse_is_the_sampled_gaussian(sigma):
    out = gaussian(impulse(), sigma)
    assert out.sum() == pytest.approx(1.0, abs=1e-12)
    y, x = np.mgrid[-20:21, -20:21]
    measured = np.sqrt((out * x * x).sum())  # the second moment along x
    assert measured == pytest.approx(sigma, rel=2e-3)  # truncation at 4 sigma
    ref = np.exp(-(x * x + y * y) / (2 * sigma**2))
    r = int(4 * sigma + 0.5)
    ref[(abs(x) > r) | (abs(y) > r)] = 0
    np.testing.assert_allclose(out, ref / ref.sum(), atol=1e-15)


def test_separable_equals_full_2d_convolution():
    rng = np.random.default_rng(0)
    img = rng.random((23, 31, 3))
    kx, ky = rng.random(5), rng.random(7)
    full = np.outer(ky, kx)[::-1, ::-1]  # convolve flips; separable correlates
    for mode in ("reflect", "mirror", "nearest", "wrap", "constant"):
        np.testing.assert_allclose(separable(img, kx, mode, kernel_y=ky),
                                   convolve(img, full, mode), atol=1e-12)


def test_box_binomial_and_gradients_match_their_kernels():
    rng = np.random.default_rng(1)
    img = rng.random((20, 24))
    np.testing.assert_allclose(box(img, 3), ndimage.uniform_filter(img, 3), atol=1e-12)
    assert binomial_kernel(4).tolist() == [1 / 16, 4 / 16, 6 / 16, 4 / 16, 1 / 16]
    gx, gy = sobel(img)
    np.testing.assert_allclose(gx, ndimage.sobel(img, axis=1) / 8, atol=1e-12)
    np.testing.assert_allclose(gy, ndimage.sobel(img, axis=0) / 8, atol=1e-12)
    from skimage.filters import scharr_h, scharr_v

    sx, sy = scharr(img)  # skimage normalises Scharr to 2x ours; borders differ
    np.testing.assert_allclose(sx[1:-1, 1:-1], scharr_v(img)[1:-1, 1:-1] / 2, atol=1e-12)
    np.testing.assert_allclose(sy[1:-1, 1:-1], scharr_h(img)[1:-1, 1:-1] / 2, atol=1e-12)
    np.testing.assert_allclose(laplacian(img), ndimage.laplace(img), atol=1e-12)
    ramp = np.add.outer(np.zeros(9), np.arange(9.0) * 3)  # d/dx = 3 inside
    assert np.allclose(sobel(ramp)[0][:, 1:-1], 3) and np.allclose(scharr(ramp)[0][:, 1:-1], 3)


def test_unsharp_median_bilateral():
    rng = np.random.default_rng(2)
    img = rng.random((16, 18, 3)).astype(np.float32)
    assert unsharp(img, 1.0, 0.0).dtype == np.float32
    np.testing.assert_allclose(unsharp(img, 1.0, 0.7),
                               img + 0.7 * (img - gaussian(img, 1.0)), atol=1e-6)
    salt = np.full((15, 15), 0.5)
    salt[7, 7] = 1.0
    assert np.all(median(salt, 3) == 0.5)
    np.testing.assert_allclose(median(img, 5)[..., 1], ndimage.median_filter(img[..., 1], 5))
    # huge range sigma: the plain normalised Gaussian of the same support
    flat = bilateral(img, 1.0, 1e6)
    k = np.exp(-0.5 * np.arange(-2, 3) ** 2)
    np.testing.assert_allclose(flat, separable(img, k / k.sum()), atol=1e-5)
    step = np.zeros((10, 10))
    step[:, 5:] = 1.0  # a tiny range sigma keeps an edge sharp
    np.testing.assert_allclose(bilateral(step, 2.0, 0.01), step, atol=1e-12)


def test_bad_parameters_raise_image_errors():
    for call in (lambda: gaussian(impulse(), -1), lambda: box(impulse(), 0),
                 lambda: median(impulse(), 2.5), lambda: gaussian(impulse(), 1, "clamp"),
                 lambda: gaussian_kernel(0), lambda: erode(impulse(), np.ones((2, 2)))):
        with pytest.raises(ImageError):
            call()


SES = [disc_se(2), square_se(3), cross_se(2), np.array([[0, 1, 1], [0, 1, 0], [1, 0, 0]])]


@pytest.mark.parametrize("se", SES, ids=["disc", "square", "cross", "custom"])
def test_erosion_dilation_duality_and_opening_idempotence(se):
    rng = np.random.default_rng(3)
    img = rng.random((25, 27))
    reflected = np.asarray(se, bool)[::-1, ::-1]
    np.testing.assert_array_equal(dilate(img, se), -erode(-img, reflected))
    o = opening(img, se)
    np.testing.assert_array_equal(opening(o, se), o)
    c = closing(img, se)
    np.testing.assert_array_equal(closing(c, se), c)
    assert np.all(o <= img) and np.all(c >= img)  # anti-extensive, extensive
    binary = rng.random((25, 27)) > 0.6
    bo = opening(binary, se)
    assert bo.dtype == bool and np.array_equal(opening(bo, se), bo)
    np.testing.assert_array_equal(dilate(binary, se), ~erode(~binary, reflected))


def test_morphology_against_scikit_image_and_derived_operators():
    from skimage import morphology as sk

    rng = np.random.default_rng(4)
    img = rng.random((30, 30))
    se = disc_se(2)
    inner = (slice(3, -3), slice(3, -3))  # borders differ by convention
    np.testing.assert_array_equal(erode(img, se)[inner], sk.erosion(img, se)[inner])
    np.testing.assert_array_equal(dilate(img, se)[inner], sk.dilation(img, se)[inner])
    np.testing.assert_array_equal(tophat(img, se)[inner], sk.white_tophat(img, se)[inner])
    g = morph_gradient(img, square_se(3))
    assert np.all(g >= 0)
    blob = np.zeros((20, 20), bool)
    blob[5:15, 5:15] = True
    blob[2, 2] = True  # a speck the opening removes
    assert not opening(blob, square_se(3))[2, 2] and opening(blob, square_se(3))[5:15, 5:15].all()
    assert tophat(blob, square_se(3))[2, 2]
