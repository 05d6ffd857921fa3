"""Samplers: where a kernel's random numbers come from, keyed by (seed, pixel, sample, dim).

Two samplers with the signature of `rng.uniform`, both stateless, so an image stays
bit-identical for any thread count or ray order:

- INDEPENDENT: `rng.uniform`, a hash per dimension (white noise).
- SOBOL: a shuffled, Owen-scrambled Sobol sampler after Burley 2020 ("Practical Hash-based
  Owen Scrambling"), padded in 2D as pbrt-v4's PaddedSobolSampler: dimensions 2q and
  2q + 1 form pair q, the first two dimensions of Sobol's sequence (van der Corput and
  the Pascal-matrix dimension), a (0, 2)-sequence: samples 0..2^k-1 of any pixel's pair
  are a (0, k, 2)-net, one point in each elementary interval of area 2^-k. Per (seed,
  pixel, pair) a hash picks a nested uniform (Owen) scramble of the sample index, which
  shuffles the order of the samples without breaking the nets (an aligned block of 2^k
  indices maps onto another), so different pairs are decorrelated, and a scramble of
  each coordinate, which keeps the nets and makes each point uniform on [0, 1)^2.
  Best at powers of two spp; any spp works (a subset of the next net).

Kernels take the sampler as an int and call `draw` (one dimension) or `draw2` (dims
dim, dim + 1 with dim even: one pair). Lay 2D decisions on pairs; a 1D decision takes
one coordinate of a pair, whose other coordinate may serve another 1D decision.
"""

import numba
import numpy as np

from ..scene.values import check_choice
from .rng import _G, _mix, uniform

__all__ = ["INDEPENDENT", "SOBOL", "SAMPLERS", "draw", "draw2", "sobol2", "code", "used"]

INDEPENDENT = 0
SOBOL = 1
SAMPLERS = {"independent": INDEPENDENT, "sobol": SOBOL}

_LOW = np.uint64(0xFFFFFFFF)
_SCALE = 1.0 / 4294967296.0  # 2^-32: a 32-bit integer to [0, 1)


def _pascal_tables():
    """XOR tables of the Sobol dimension 1 generator (column c: v_0 = 2^31, v_c = v_{c-1}
    ^ (v_{c-1} >> 1)), one 256-entry table per byte of the index."""
    cols = [1 << 31]
    for _ in range(31):
        cols.append(cols[-1] ^ (cols[-1] >> 1))
    t = np.zeros((4, 256), dtype=np.uint64)
    for byte in range(4):
        for v in range(256):
            x = 0
            for bit in range(8):
                if v >> bit & 1:
                    x ^= cols[8 * byte + bit]
            t[byte, v] = x
    return t


_PASCAL = _pascal_tables()


@numba.njit(cache=True, inline="always")
def _swap(v, k, m):
    """v with its bit groups under mask m and those k bits above them exchanged."""
    return ((v >> k) & m) | ((v & m) << k)


@numba.njit(cache=True, inline="always")
def _reverse32(v):
    """The 32 low bits of v in reverse order."""
    v = _swap(v, np.uint64(1), np.uint64(0x55555555))
    v = _swap(v, np.uint64(2), np.uint64(0x33333333))
    v = _swap(v, np.uint64(4), np.uint64(0x0F0F0F0F))
    v = _swap(v, np.uint64(8), np.uint64(0x00FF00FF))
    return ((v >> np.uint64(16)) | (v << np.uint64(16))) & _LOW


@numba.njit(cache=True, inline="always")
def _permute(v, seed):
    """The bijection behind `_owen`, on bit-reversed v: each step (adds, multiplications
    by odd numbers, x ^= x * even) leaves output bit b a function of input bits <= b."""
    v = (v + (seed & _LOW)) & _LOW
    v = (v * ((seed >> np.uint64(32)) | np.uint64(1))) & _LOW
    v ^= (v * np.uint64(0x6C50B47C)) & _LOW
    v ^= (v * np.uint64(0xB82F1E52)) & _LOW
    v ^= (v * np.uint64(0xC7AFE638)) & _LOW
    v = (v + (seed >> np.uint64(32))) & _LOW
    v ^= (v * np.uint64(0x8D22F6E6)) & _LOW
    return v


@numba.njit(cache=True, inline="always")
def _owen(v, seed):
    """A hash-based nested uniform scramble of the 32-bit fraction v: `_permute` on its
    bits reversed, so that after reversing back each bit of v is flipped by a hash of the
    bits above it, as Owen scrambling does."""
    return _reverse32(_permute(_reverse32(v), seed))


@numba.njit(cache=True, inline="always")
def _index(seed, pixel, sample, pair):
    """(key of the pixel's pair, the sample's shuffled index: nets stay nets)."""
    key = _mix(_mix(np.uint64(seed) * _G + np.uint64(pixel)) + np.uint64(pair) * _G)
    return key, _owen(np.uint64(sample) & _LOW, key)


@numba.njit(cache=True, inline="always")
def _x(key, j):
    """Scrambled van der Corput coordinate of index j: _owen(reverse(j)), one reversal
    pair saved."""
    return float(_reverse32(_permute(j, _mix(key + _G)))) * _SCALE


@numba.njit(cache=True, inline="always")
def _y(key, j):
    """Scrambled Sobol dimension 1 (the Pascal matrix) of index j."""
    y = (_PASCAL[0, j & np.uint64(255)] ^ _PASCAL[1, (j >> np.uint64(8)) & np.uint64(255)]
         ^ _PASCAL[2, (j >> np.uint64(16)) & np.uint64(255)]
         ^ _PASCAL[3, (j >> np.uint64(24)) & np.uint64(255)])
    return float(_owen(y, _mix(key + _G + _G))) * _SCALE


@numba.njit(cache=True, inline="always")
def sobol2(seed, pixel, sample, pair):
    """Pair `pair` of sample `sample` of the Sobol sampler (see the module docstring)."""
    key, j = _index(seed, pixel, sample, pair)
    return _x(key, j), _y(key, j)


@numba.njit(cache=True, inline="always")
def draw2(sampler, seed, pixel, sample, dim):
    """Dimensions dim and dim + 1 (dim even) of `sampler`, each in [0, 1)."""
    if sampler == SOBOL:
        return sobol2(seed, pixel, sample, dim >> 1)
    return uniform(seed, pixel, sample, dim), uniform(seed, pixel, sample, dim + 1)


@numba.njit(cache=True, inline="always")
def draw(sampler, seed, pixel, sample, dim):
    """Dimension dim of `sampler`, in [0, 1)."""
    if sampler == SOBOL:
        key, j = _index(seed, pixel, sample, dim >> 1)
        return _y(key, j) if dim & 1 else _x(key, j)
    return uniform(seed, pixel, sample, dim)


def used(scene, integrator):
    """Name of the sampler a render of `scene` with `integrator` draws from: the path
    integrator's is the scene's; Whitted always draws from the hash (independent), so its
    reference images stay as they are."""
    return scene.sampler if integrator == "path" else "independent"


def code(name):
    """The kernels' int for sampler `name`; a ValueError naming the choices."""
    return check_choice(SAMPLERS, name, "sampler")
