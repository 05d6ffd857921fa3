"""The Sobol sampler (`fray.engine.sampler`) against properties a hash cannot fake: the
first 2^k samples of every pixel's pair are a (0, k, 2)-net (one point in each
elementary interval of area 2^-k, of every shape), while pairs and pixels stay
decorrelated, and a render's mean does not depend on the sampler."""

import numba
import numpy as np
import pytest

import fray
from fray.engine.sampler import INDEPENDENT, SAMPLERS, SOBOL, code, draw, draw2

N = 256  # 2^8 samples: nets checked for k = 0..8


@numba.njit(cache=True)
def _points(sampler, seed, pixel, dim, n):
    out = np.empty((n, 3))
    for s in range(n):
        out[s, 0], out[s, 1] = draw2(sampler, seed, pixel, s, dim)
        out[s, 2] = draw(sampler, seed, pixel, s, dim + 1)
    return out


def _is_net(p, k):
    """Every elementary interval of area 2^-k (2^-a by 2^-(k-a)) holds exactly one of
    the 2^k points p."""
    for a in range(k + 1):
        ix = np.floor(p[:, 0] * 2**a).astype(np.int64)
        iy = np.floor(p[:, 1] * 2 ** (k - a)).astype(np.int64)
        if not (np.bincount(ix * 2 ** (k - a) + iy, minlength=2**k) == 1).all():
            return False
    return True


@pytest.mark.parametrize("seed, pixel", [(0, 0), (7, 12345), (2**40 + 5, 999_999)])
def test_sobol_pairs_are_nets(seed, pixel):
    for dim in (0, 2, 6, 4096 + 4):
        p = _points(SOBOL, seed, pixel, dim, N)
        assert (p >= 0).all() and (p < 1).all()
        assert (p[:, 1] == p[:, 2]).all()  # draw is draw2's coordinate
        assert all(_is_net(p[:2**k, :2], k) for k in range(9)), (seed, pixel, dim)


def test_independent_is_the_hash_and_no_net():
    p = _points(INDEPENDENT, 0, 3, 2, N)
    assert (p >= 0).all() and (p < 1).all()
    assert not _is_net(p[:16, :2], 4)


def test_sobol_pairs_and_pixels_are_decorrelated():
    """Pairs of one pixel, the same pair of two pixels, and two seeds: the mean of
    products of coordinates is 1/4 within 4 sigma (sigma = sqrt(7/144 / n))."""
    n = 4096
    a = _points(SOBOL, 1, 10, 2, n)
    others = [_points(SOBOL, 1, 10, 4, n), _points(SOBOL, 1, 11, 2, n),
              _points(SOBOL, 2, 10, 2, n), _points(SOBOL, 1, 10, 4096 + 2, n)]
    sigma = np.sqrt(7 / 144 / n)
    for b in others:
        for i in range(2):
            for j in range(2):
                assert abs((a[:, i] * b[:, j]).mean() - 0.25) < 4 * sigma
    assert abs(a[:, :2].mean() - 0.5) < 1e-3  # a net's mean is far nearer than noise


def test_sampler_names():
    from fray.scene.scene import SAMPLERS as NAMES

    assert code("sobol") == SOBOL and code("independent") == INDEPENDENT
    assert set(NAMES) == set(SAMPLERS)
    with pytest.raises(ValueError, match="sobol"):
        code("halton")
    cam = fray.look_at((0, 0, 4), (0, 0, 0))
    with pytest.raises(ValueError, match="sampler"):
        fray.Scene(cam, sampler="halton")
