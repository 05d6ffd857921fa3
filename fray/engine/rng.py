"""Counter-based random numbers: a hash of (seed, pixel, sample, dimension).

No state is shared between rays, so an image is bit-identical for any thread
count or ray order.
"""

import numba
import numpy as np

__all__ = ["uniform"]

_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_G = np.uint64(0x9E3779B97F4A7C15)


@numba.njit(cache=True, inline="always")
def _mix(z):
    z = (z ^ (z >> np.uint64(30))) * _M1
    z = (z ^ (z >> np.uint64(27))) * _M2
    return z ^ (z >> np.uint64(31))


@numba.njit(cache=True, inline="always")
def uniform(seed, pixel, sample, dim):
    """A float in [0, 1) determined by its four integer coordinates alone."""
    z = _mix(np.uint64(seed) * _G + np.uint64(pixel))
    z = _mix(z + np.uint64(sample) * _G)
    z = _mix(z + np.uint64(dim) * _G)
    return float(z >> np.uint64(11)) * (1.0 / 9007199254740992.0)
