"""Adaptive anti-aliasing (`render(aa=...)`): where it samples, that it is deterministic,
and that it approaches a many-sample render where 1 spp is off."""

import numpy as np
import pytest

import fray
from fray.geometry.primitives import sphere

W, H = 24, 18


@pytest.fixture(scope="module")
def disc():
    """A self-lit white ball on black: each pixel's true value is its covered fraction."""
    white = fray.Material(color=(1, 1, 1), diffuse=0.0, ambient=0.0, emission=(1.0, 1.0, 1.0))
    return fray.Scene(fray.look_at((0, 0, 5), (0, 0, 0), fov=30), [fray.obj(sphere(), white)],
                      background=fray.Sky.constant((0.0, 0.0, 0.0)))


def test_refines_edges_only_and_counts_samples(disc):
    img = fray.render(disc, W, H, aa=0.3, aa_depth=2)
    n = img["samples"]
    assert img.metadata["samples"] == int(n.sum())
    assert set(np.unique(n)) <= {1, 5, 9, 21}  # 1, + 2x2, + 2x2 again or 4x4
    edge = (img["alpha"] > 0) & (img["alpha"] < 1)
    assert np.all(n[edge] > 1)
    # the 4x4 grid only where the 2x2 one straddled the rim; pixels whose 5 samples
    # agreed but whose neighbour differs get a second 2x2 (9 in all)
    assert np.all(edge[n == 21]) and np.any(n == 21) and np.any(n == 9)
    base = fray.render(disc, W, H)
    b = base.beauty[..., 0]  # 0 or 1 at one sample per pixel
    pad = np.pad(b, 1, mode="edge")
    differs = np.zeros_like(b, dtype=bool)  # from one of its 4 side neighbours (POV-Ray's)
    for dy, dx in ((0, 1), (2, 1), (1, 0), (1, 2)):
        differs |= pad[dy:dy + H, dx:dx + W] != b
    diagonal = np.zeros_like(b, dtype=bool)  # from a diagonal neighbour only
    for dy, dx in ((0, 0), (0, 2), (2, 0), (2, 2)):
        diagonal |= pad[dy:dy + H, dx:dx + W] != b
    diagonal &= ~differs
    assert np.any(diagonal)  # the rim has such corners, which must not be refined
    np.testing.assert_array_equal(n > 1, differs)
    np.testing.assert_array_equal(img.beauty[n == 1], base.beauty[n == 1])


def test_contrast_of_listed_pixels_is_that_of_the_image():
    from fray.engine.adaptive_kernels import contrast, contrast_at

    y, x = np.divmod(np.arange(7 * 5), 7)
    rgb = np.random.default_rng(5).random((35, 3)) * 0.1 + ((x >= 4) & (y >= 2))[:, None]
    whole = np.zeros(35, dtype=np.bool_)
    contrast(0, 35, rgb, 7, 5, 0.3, whole)
    assert 0 < whole.sum() < 35
    pixels = np.array([0, 6, 7, 17, 28, 34], dtype=np.int64)  # corners, sides, inside
    listed = np.zeros(len(pixels), dtype=np.bool_)
    contrast_at(0, len(pixels), pixels, rgb, 7, 5, 0.3, listed)
    np.testing.assert_array_equal(listed, whole[pixels])


def test_same_image_for_any_threads_and_bands(disc):
    a = fray.render(disc, W, H, aa=0.1, aa_depth=2, seed=3)
    b = fray.render(disc, W, H, aa=0.1, aa_depth=2, seed=3, threads=1, bands=2)
    np.testing.assert_array_equal(a.beauty, b.beauty)
    np.testing.assert_array_equal(a.alpha, b.alpha)
    c = fray.render(disc, W, H, aa=0.1, aa_depth=2, seed=4)
    assert not np.array_equal(a.beauty, c.beauty)


def test_closer_to_many_samples_than_one(disc):
    ref = fray.render(disc, W, H, spp=256).beauty
    one = np.abs(fray.render(disc, W, H).beauty - ref).mean()
    aa = np.abs(fray.render(disc, W, H, aa=0.1, aa_depth=2).beauty - ref).mean()
    assert aa < one / 3


def test_bad_settings():
    with pytest.raises(ValueError, match="aa must"):
        fray.render(None, 4, 3, aa=-1)
    with pytest.raises(ValueError, match="aa_depth"):
        fray.render(None, 4, 3, aa=0.3, aa_depth=0)
    with pytest.raises(ValueError, match="spp"):
        fray.render(None, 4, 3, spp=4, aa=0.3)


@pytest.mark.parametrize("n", [4, 16, 64])
def test_fold_level_is_the_arrays_arithmetic(n):
    """`fold_level` gives, bit for bit, what the per-level NumPy arrays gave: the mean of
    old and new samples, alpha, counts, and the clipped colours' range (NaN kept)."""
    from fray.engine.adaptive_kernels import fold_level

    rng = np.random.default_rng(n)
    beauty, alpha = rng.random((50, 3)) * 1.5, rng.random(50)
    counts = rng.integers(1, 30, 50)
    sel = np.sort(rng.choice(50, 30, replace=False))
    lo = np.clip(beauty[sel], 0, 1) * 0.9
    hi = lo + 0.05
    rows = np.sort(rng.choice(30, 20, replace=False))
    pixels = sel[rows]
    rad = rng.random((20 * n, 3)) * 1.4 - 0.1
    rad[5, 1] = np.nan
    obj = rng.integers(-1, 3, 20 * n)
    want = [beauty.copy(), alpha.copy(), counts.copy(), lo.copy(), hi.copy(), np.zeros(30)]
    b, a, c_, lo_, hi_, spread = want
    c = c_[pixels]
    b[pixels] = (b[pixels] * c[:, None] + rad.reshape(-1, n, 3).sum(axis=1)) / (c + n)[:, None]
    a[pixels] = (a[pixels] * c + (obj >= 0).reshape(-1, n).sum(axis=1)) / (c + n)
    c_[pixels] = c + n
    clipped = np.clip(rad.reshape(-1, n, 3), 0.0, 1.0)
    lo_[rows] = np.minimum(lo_[rows], clipped.min(axis=1))
    hi_[rows] = np.maximum(hi_[rows], clipped.max(axis=1))
    spread[rows] = (hi_[rows] - lo_[rows]).sum(axis=1)
    got = [beauty, alpha, counts, lo, hi, np.zeros(30)]
    fold_level(pixels, rows, n, rad, obj, *got)
    for g, w in zip(got, want, strict=True):
        np.testing.assert_array_equal(g, w)
    assert np.isnan(got[0][pixels[5 // n], 1]) and counts[pixels[0]] == want[2][pixels[0]]
