"""sRGB encoding and PNG previews."""

import numpy as np
import pytest
from PIL import Image as PILImage

from fray.io.atomic import OutputError
from fray.io.png import (
    _float32_to_srgb8,
    _srgb8_exact,
    _srgb8_steps,
    srgb_encode,
    to_srgb8,
    write_png,
)


def test_srgb_known_values():
    assert to_srgb8(np.array([0.0, 1.0, 0.5])).tolist() == [0, 255, 188]
    assert srgb_encode(np.array([0.0]))[0] == 0.0
    assert srgb_encode(np.array([1.0]))[0] == 1.0
    assert srgb_encode(np.array([1.0], np.float32))[0] == 1.0
    assert srgb_encode(np.array([0.5]))[0] == pytest.approx(0.735356983, abs=1e-9)
    # 18% grey, a standard reference
    assert srgb_encode(np.array([0.18]))[0] == pytest.approx(0.461356129, abs=1e-9)


def test_srgb_linear_segment_and_boundary():
    assert srgb_encode(np.array([0.001]))[0] == pytest.approx(0.01292, abs=1e-12)
    edge = 0.0031308
    below = srgb_encode(np.array([edge]))[0]
    above = srgb_encode(np.array([np.nextafter(edge, 1.0)]))[0]
    assert below == pytest.approx(12.92 * edge, abs=1e-12)
    assert above == pytest.approx(below, abs=1e-6)  # the two pieces meet (0.04045)
    assert to_srgb8(np.array([edge]))[0] == 10


def test_srgb_monotonic_clamped_and_nan_safe():
    x = np.linspace(-1.0, 2.0, 10001)
    y = srgb_encode(x)
    assert np.all(np.diff(y) >= 0)
    assert y.min() == 0.0 and y.max() == 1.0
    assert srgb_encode(np.array([np.nan, np.inf, -np.inf])).tolist() == [0.0, 1.0, 0.0]


def test_float32_table_equals_float64_rounding():
    """The float32 table path gives _srgb8_exact's bytes (all 2**32 patterns were checked
    once, ~5 min; here every step and bucket edge, their neighbours and random patterns)."""
    _, step = _srgb8_steps()
    steps = step[step != 0xFFFFFFFF].astype(np.int64)
    edges = np.arange(1 << 16, dtype=np.int64) << 16
    near = np.concatenate([steps + d for d in (-1, 0, 1, 2)] + [edges + d for d in (-1, 0, 1)])
    special = [0, 0x80000000, 0x3F800000, 0x3F7FFFFF, 0x3F800001, 0x7F7FFFFF, 0x7F800000,
               0x7F800001, 0x7F80FFFF, 0x7FC00000, 0x7FFFFFFF, 0xFF800000, 0xFFC00000,
               0xFFFF0000, 0xFFFFFFFF]
    rng = np.random.default_rng(1)
    bits = np.concatenate([near % (1 << 32), special,
                           rng.integers(0, 1 << 32, 2_000_000, dtype=np.uint64),
                           rng.integers(0, 0x3F800000, 2_000_000, dtype=np.uint64)])
    x = bits.astype(np.uint32).view(np.float32)
    with np.errstate(invalid="ignore"):  # float64 of a signalling NaN
        assert np.array_equal(_float32_to_srgb8(x), _srgb8_exact(x))
    assert np.count_nonzero(step != 0xFFFFFFFF) == 256  # 255 steps + the NaN bucket
    image = rng.normal(0.3, 0.4, (7, 5, 3)).astype(np.float32)[:, ::2]  # not contiguous
    assert np.array_equal(to_srgb8(image), _srgb8_exact(image))
    assert to_srgb8(np.array([np.nan, -np.inf, np.inf, -0.0, 2.0], np.float32)).tolist() \
        == [0, 0, 255, 0, 255]
    assert to_srgb8(np.float32(0.5)).shape == () and to_srgb8(np.float32(0.5)) == 188


def test_srgb_keeps_float32():
    assert srgb_encode(np.zeros(3, np.float32)).dtype == np.float32
    assert srgb_encode(np.zeros(3)).dtype == np.float64
    assert srgb_encode(np.zeros(3, np.float16)).dtype == np.float32


def test_exposure_doubles():
    rgb = np.array([0.1, 0.2, 0.25])
    assert np.array_equal(to_srgb8(rgb, exposure=1.0), to_srgb8(2 * rgb))
    assert np.array_equal(to_srgb8(rgb, exposure=-2.0), to_srgb8(rgb / 4))


def test_write_png_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    rgb = rng.random((5, 7, 3)).astype(np.float32)
    path = write_png(tmp_path / "a.png", rgb, exposure=0.5, metadata={"spp": 4})
    with PILImage.open(path) as im:
        assert im.mode == "RGB" and im.size == (7, 5)
        assert im.text["spp"] == "4"
        pixels = np.asarray(im)
    assert np.array_equal(pixels, to_srgb8(rgb, 0.5))
    assert [p.name for p in tmp_path.iterdir()] == ["a.png"]


def test_write_png_exposure_file(tmp_path):
    rgb = np.full((2, 2, 3), 0.25, np.float32)
    write_png(tmp_path / "a.png", rgb, exposure=1.0)
    write_png(tmp_path / "b.png", 2 * rgb)
    with PILImage.open(tmp_path / "a.png") as a, PILImage.open(tmp_path / "b.png") as b:
        assert np.array_equal(np.asarray(a), np.asarray(b))
        assert np.asarray(a)[0, 0, 0] == 188


@pytest.mark.parametrize("shape", [(4, 4), (4, 4, 4), (0, 4, 3)])
def test_write_png_rejects_bad_shapes(tmp_path, shape):
    with pytest.raises(ValueError, match="H, W, 3"):
        write_png(tmp_path / "a.png", np.zeros(shape))
    assert list(tmp_path.iterdir()) == []


def test_write_png_missing_folder(tmp_path):
    with pytest.raises(OutputError, match="does not exist"):
        write_png(tmp_path / "no" / "a.png", np.zeros((2, 2, 3)))
