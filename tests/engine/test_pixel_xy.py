"""`kernels.pixel_xy`: a pixel's column and row without an integer division, exact."""

import numba
import numpy as np

from fray.engine.kernels import pixel_xy


@numba.njit(cache=False)
def _all_xy(pixels, width):
    out = np.empty((len(pixels), 2), dtype=np.int64)
    inv = 1.0 / width
    for i in range(len(pixels)):
        out[i, 0], out[i, 1] = pixel_xy(pixels[i], width, inv)
    return out


def test_pixel_xy_is_divmod():
    rng = np.random.default_rng(2)
    for width in (1, 3, 7, 640, 1919, 4096, 7919, 64_000_000):
        k = np.arange(0, 64_000_000 // width + 2)
        edges = np.concatenate([k * width - 1, k * width, k * width + 1])
        p = np.concatenate([edges[(edges >= 0) & (edges < 2**31)][:200_000],
                            rng.integers(0, 64_000_000, 100_000), [2**40 + 12345]])
        got = _all_xy(p.astype(np.int64), width)
        assert np.array_equal(got[:, 1], p // width)
        assert np.array_equal(got[:, 0], p % width)
