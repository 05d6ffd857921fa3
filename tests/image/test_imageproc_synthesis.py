"""Heeger–Bergen synthesis and snakes: the statistics they promise, measured."""

import numpy as np
import pytest

from fray.image import (
    ImageError,
    band_distances,
    circle_contour,
    collapse,
    default_levels,
    laplacian_pyramid,
    match_histogram,
    resample,
    snake,
    synthesize,
)


def gravel(n=96):
    from skimage import data  # bundled in the wheel: no download

    return data.gravel()[:n, :n].astype(np.float32) / 255.0


def test_histogram_matching_gives_the_target_histogram():
    rng = np.random.default_rng(0)
    src, target = rng.standard_normal((30, 40)), rng.random((40, 30)) ** 3
    out = match_histogram(src, target)
    np.testing.assert_array_equal(np.sort(out.ravel()), np.sort(target.ravel()))
    assert np.array_equal(np.argsort(out, axis=None), np.argsort(src, axis=None))  # order kept
    big = match_histogram(rng.standard_normal((60, 80)), target)  # other size: quantiles
    q = np.linspace(0.01, 0.99, 50)
    np.testing.assert_allclose(np.quantile(big, q), np.quantile(target, q), atol=0.02)


def test_laplacian_pyramid_inverts_exactly_at_any_size():
    img = np.random.default_rng(1).random((37, 50, 3))
    for mode in ("reflect", "wrap"):
        bands = laplacian_pyramid(img, 4, mode)
        assert [b.shape[:2] for b in bands] == [(37, 50), (19, 25), (10, 13), (5, 7), (3, 4)]
        np.testing.assert_allclose(collapse(bands, mode), img, atol=1e-12)


def best_crop_rms(out, sample, n=24):
    """The smallest RMS difference between out's top-left n x n patch and any n x n crop
    of the sample (all offsets)."""
    from numpy.lib.stride_tricks import sliding_window_view

    windows = sliding_window_view(sample, (n, n))
    return float(np.sqrt(((windows - out[:n, :n]) ** 2).mean(axis=(2, 3))).min())


def test_synthesised_bands_match_the_sample_and_pixels_do_not():
    sample = gravel()
    out = synthesize(sample, 80, 64, seed=3, iterations=4)
    assert out.shape == (64, 80) and out.dtype == np.float32
    levels = default_levels(sample.shape, out.shape)
    ks = band_distances(out, sample, levels)
    noise = match_histogram(np.random.default_rng(9).random((64, 80)), sample)
    ks_noise = band_distances(noise, sample, levels)
    # The statistic: KS distance of each band's histogram, output vs sample; the low-pass
    # residual (last) has only ~100 pixels, so its distance is coarse.
    assert max(ks[:-1]) < 0.06 and ks[-1] < 0.2 and max(ks_noise[:-1]) > 0.2
    copy_rms = best_crop_rms(sample[10:], sample)  # 0: a crop is found exactly
    assert copy_rms == 0.0
    assert best_crop_rms(out, sample) > 0.5 * sample.std()  # not a copy of any crop
    np.testing.assert_array_equal(out, synthesize(sample, 80, 64, seed=3, iterations=4))
    assert not np.array_equal(out, synthesize(sample, 80, 64, seed=4, iterations=4))


def test_colour_and_tileable_synthesis():
    rng = np.random.default_rng(2)
    base = gravel(64)
    sample = np.stack([base, 0.5 * base + 0.2, np.roll(base, 7, axis=1) * 0.3], axis=-1)
    sample += 0.01 * rng.random(sample.shape).astype(np.float32)
    out = synthesize(sample, 64, 48, seed=0, iterations=3, tileable=True)
    assert out.shape == (48, 64, 3)
    assert max(band_distances(out, sample, default_levels(sample.shape, out.shape))) < 0.15
    # seamless: the jump across the wrap is like any jump between neighbouring rows
    inner = np.abs(np.diff(out, axis=0)).mean()
    assert np.abs(out[0] - out[-1]).mean() < 1.5 * inner
    assert np.abs(out[:, 0] - out[:, -1]).mean() < 1.5 * inner
    for bad in (dict(width=0, height=4), dict(width=4, height=4, iterations=0)):
        with pytest.raises(ImageError):
            synthesize(sample, **bad)
    with pytest.raises(ImageError):
        synthesize(sample[:4, :4], 8, 8)


@pytest.mark.parametrize("r0", [34.0, 8.0], ids=["outside", "inside"])
def test_snake_converges_to_a_disc(r0):
    h = w = 80
    cx, cy, r = 40.3, 38.7, 18.0
    y, x = np.mgrid[0:h, 0:w]
    img = ((x - cx) ** 2 + (y - cy) ** 2 <= r * r).astype(np.float32)
    # the pixel disc's own radius: that of the circle of the same area
    true_r = np.sqrt(img.sum() / np.pi)
    done = []
    c = snake(img, circle_contour(40, 40, r0, 60), progress=lambda i, n: done.append(i))
    d = np.hypot(c[:, 0] - cx, c[:, 1] - cy) - true_r
    assert np.abs(d).max() < 1.0
    assert done and done[-1] < 1000  # stopped on convergence


def test_a_balloon_brings_a_far_snake_in():
    y, x = np.mgrid[0:90, 0:90]
    img = ((x - 45) ** 2 + (y - 45) ** 2 <= 16**2).astype(np.float32)
    true_r = np.sqrt(img.sum() / np.pi)
    init = circle_contour(45, 45, 42, 80)  # 26 pixels out, past a short GVF's reach
    kw = dict(alpha=0.002, beta=0.002, gvf_iterations=30)
    far = snake(img, init, **kw)
    assert np.hypot(far[:, 0] - 45, far[:, 1] - 45).min() > 40
    c = snake(img, init, balloon=-0.2, **kw)
    assert np.abs(np.hypot(c[:, 0] - 45, c[:, 1] - 45) - true_r).max() < 1.0


def test_resample_spaces_points_evenly():
    square = np.array([[0, 0], [4, 0], [4, 1], [4, 4], [0, 4]], float)
    pts = resample(square, 8)
    gaps = np.hypot(*np.diff(np.vstack([pts, pts[:1]]), axis=0).T)
    np.testing.assert_allclose(gaps, 2.0)
    with pytest.raises(ImageError):
        snake(np.zeros((10, 10)), np.zeros((3, 2)))
