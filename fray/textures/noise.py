"""Fractal noises built from fray's Perlin noise: fBm, turbulence, vector noise, Worley.

Everything here is ordinary fray ops (`fray.noise`, floor, min, sin ...), so the same
function runs on floats, on arrays, and traced on the tape, and derivatives are exact
(the noise op has an exact gradient). Defaults are POV-Ray's turbulence defaults:
octaves 6, lambda (lacunarity) 2, omega (gain) 0.5. Each octave is shifted by a
seed-dependent offset, so octaves do not share lattice points (where Perlin noise is 0)
and a seed picks a different but reproducible noise.

Ranges: |noise| <= NOISE_BOUND (1.1; sampled maximum about 1.0); fBm and turbulence are
sums of octaves weighted gain**i, so |fbm| <= NOISE_BOUND * (1 - gain**octaves) /
(1 - gain) (`fbm_bound`); Worley distances are in [0, sqrt(3)] for F1.
"""

from __future__ import annotations

import math

import numpy as np

from ..expr import abs as fabs
from ..expr import floor, fract, max, min, noise, sin, sqrt
from ..expr.noise import NOISE_BOUND

__all__ = ["noise3", "noise2", "fbm", "turbulence", "vnoise", "worley", "fbm_bound",
           "NOISE_BOUND", "OCTAVES", "LACUNARITY", "GAIN"]

OCTAVES = 6  # POV-Ray's turbulence defaults
LACUNARITY = 2.0
GAIN = 0.5


def _offset(seed, i):
    """A fixed, irrational-looking shift of octave i for `seed` (no lattice alignment)."""
    rng = np.random.default_rng([abs(int(seed)), int(i) + 16, 7919])
    return tuple(float(v) for v in rng.uniform(-97.0, 97.0, 3))


def noise3(x, y, z, seed=0):
    """Perlin gradient noise in [-1.1, 1.1] (about [-1, 1]), mean 0; seed shifts it."""
    if seed:
        ox, oy, oz = _offset(seed, -1)
        return noise(x + ox, y + oy, z + oz)
    return noise(x, y, z)


def noise2(x, y, seed=0):
    """2D Perlin noise: the 3D noise on a plane between lattice layers (z = 0.5)."""
    return noise3(x, y, 0.5, seed)


def fbm_bound(octaves=OCTAVES, gain=GAIN) -> float:
    """Bound on |fbm| and on turbulence for these parameters."""
    return NOISE_BOUND * sum(gain ** i for i in range(int(octaves)))


def _octaves(x, y, z, octaves, lacunarity, gain, seed, shape):
    if octaves < 1 or int(octaves) != octaves:
        raise ValueError(f"octaves must be a positive integer, got {octaves!r}")
    total = 0.0
    f, a = 1.0, 1.0
    for i in range(int(octaves)):
        ox, oy, oz = _offset(seed, i)
        total = total + a * shape(noise(f * x + ox, f * y + oy, f * z + oz))
        f *= lacunarity
        a *= gain
    return total


def fbm(x, y, z, octaves=OCTAVES, lacunarity=LACUNARITY, gain=GAIN, seed=0):
    """Fractional Brownian motion: sum of gain**i * noise(lacunarity**i * p), mean 0."""
    return _octaves(x, y, z, octaves, lacunarity, gain, seed, lambda n: n)


def turbulence(x, y, z, octaves=OCTAVES, lacunarity=LACUNARITY, gain=GAIN, seed=0):
    """Perlin's turbulence: the fBm of |noise|, >= 0 (creases where noise crosses 0)."""
    return _octaves(x, y, z, octaves, lacunarity, gain, seed, fabs)


def vnoise(x, y, z, octaves=OCTAVES, lacunarity=LACUNARITY, gain=GAIN, seed=0):
    """A vector of three independent fBms, for warping a point (POV-Ray's turbulence
    keyword displaces the point this way before the pattern is read)."""
    return tuple(fbm(x, y, z, octaves, lacunarity, gain, seed=seed * 3 + k + 1)
                 for k in range(3))


def _hash(cx, cy, cz, k):
    """A pseudo-random number in [0, 1) of an integer cell, from fray ops only (the
    classic fract(sin(dot) * 43758.5453) hash; exact in float64 for cells < 1e4)."""
    a = (127.1, 269.5, 113.5)[k]
    b = (311.7, 183.3, 271.9)[k]
    c = (74.7, 246.1, 124.6)[k]
    return fract(sin(cx * a + cy * b + cz * c) * 43758.5453)


def worley(x, y, z, seed=0, second=False):
    """Worley (cellular) noise: distance from p to the nearest of one random feature
    point per unit cell (F1, in [0, sqrt(3)]); `second=True` gives F2 - F1 (cell edges,
    0 on the borders between cells). Written with floor, min and max over the 27
    neighbouring cells, so it runs on the tape like any field."""
    if seed:
        ox, oy, oz = _offset(seed, -2)
        x, y, z = x + ox, y + oy, z + oz
    fx, fy, fz = floor(x), floor(y), floor(z)
    f1 = f2 = 9.0
    for i in (-1, 0, 1):
        for j in (-1, 0, 1):
            for k in (-1, 0, 1):
                cx, cy, cz = fx + i, fy + j, fz + k
                dx = cx + _hash(cx, cy, cz, 0) - x
                dy = cy + _hash(cx, cy, cz, 1) - y
                dz = cz + _hash(cx, cy, cz, 2) - z
                d = dx * dx + dy * dy + dz * dz
                if second:
                    f2 = min(f2, max(f1, d))
                f1 = min(f1, d)
    if second:
        return sqrt(f2) - sqrt(f1)
    return sqrt(f1)


SQRT3 = math.sqrt(3.0)
