"""POV-Ray's patterns as functions of the point: wood, marble, granite, agate, checker,
bricks, gradients, onion, leopard, waves, ripples, cells.

A pattern maps a point to a number, mostly in [0, 1] like POV-Ray's, for a colour map
(`colormap.color_map`) to turn into a colour. Rings and stripes use POV-Ray's default
waves (triangle for wood and marble, ramp elsewhere); `turbulence=` displaces the point
by vector fBm first, as POV-Ray's turbulence keyword does. All are plain fray ops, so
they run on numbers, arrays and the tape alike.
"""

from __future__ import annotations

import math

from ..expr import abs as fabs
from ..expr import atan2, clamp, cos, floor, fract, lt, mod, sin, sqrt
from . import noise as nz

__all__ = ["ramp", "triangle", "warp", "wood", "marble", "granite", "agate", "checker",
           "bricks", "gradient", "radial", "spherical", "onion", "leopard", "waves",
           "ripples", "cells", "crackle"]

TAU = 2.0 * math.pi


def ramp(t):
    """POV-Ray's ramp_wave: fract(t), 0 -> 1 then jumps back."""
    return fract(t)


def triangle(t):
    """POV-Ray's triangle_wave: 0 at integers, 1 halfway, continuous."""
    return 1.0 - fabs(2.0 * fract(t) - 1.0)


def warp(x, y, z, turbulence=0.0, octaves=nz.OCTAVES, lacunarity=nz.LACUNARITY,
         gain=nz.GAIN, seed=0):
    """The point displaced by `turbulence` times a vector fBm (unchanged for 0)."""
    if not turbulence:
        return x, y, z
    dx, dy, dz = nz.vnoise(x, y, z, octaves, lacunarity, gain, seed)
    return x + turbulence * dx, y + turbulence * dy, z + turbulence * dz


def wood(x, y, z, turbulence=0.0, octaves=3, seed=0):
    """Concentric rings about the z axis, one per unit radius (triangle wave)."""
    x, y, z = warp(x, y, z, turbulence, octaves, seed=seed)
    return triangle(sqrt(x * x + y * y))


def marble(x, y, z, turbulence=1.0, octaves=nz.OCTAVES, seed=0):
    """Bands along x, pushed about by turbulence (POV-Ray's marble: x + turb * T(p))."""
    return triangle(x + turbulence * nz.turbulence(x, y, z, octaves, seed=seed))


def granite(x, y, z, octaves=nz.OCTAVES, seed=0):
    """POV-Ray's granite: turbulence of the point scaled 4x, clipped to [0, 1]."""
    return clamp(nz.turbulence(4.0 * x, 4.0 * y, 4.0 * z, octaves, seed=seed), 0.0, 1.0)


def agate(x, y, z, turbulence=1.0, octaves=nz.OCTAVES, seed=0):
    """Agate's wavy layers along z: 0.5 + 0.5 sin(2 pi (z + turb * turbulence(p)))."""
    t = z + turbulence * nz.turbulence(x, y, z, octaves, seed=seed)
    return 0.5 + 0.5 * sin(TAU * t)


def checker(x, y, z, size=1.0):
    """0 or 1 on alternate cubes of side `size` (POV-Ray's checker)."""
    s = floor(x / size) + floor(y / size) + floor(z / size)
    return mod(s, 2.0)


def bricks(x, y, z, size=(8.0, 3.0, 4.5), mortar=0.5):
    """POV-Ray's brick: 1 on the mortar, 0 on the bricks; every other course is shifted
    by half a brick (in x and in z), like a wall."""
    bx, by, bz = size
    row = floor(y / by)
    odd = mod(row, 2.0)
    xs = x + odd * (bx * 0.5)
    zs = z + odd * (bz * 0.5)
    h = mortar * 0.5
    mx = lt(mod(xs, bx), h) + lt(bx - h, mod(xs, bx))
    my = lt(mod(y, by), h) + lt(by - h, mod(y, by))
    mz = lt(mod(zs, bz), h) + lt(bz - h, mod(zs, bz))
    return clamp(mx + my + mz, 0.0, 1.0)


def gradient(x, y, z, axis=(0.0, 1.0, 0.0)):
    """POV-Ray's linear gradient: ramp of the coordinate along `axis` (0 -> 1 per unit)."""
    ax, ay, az = axis
    return ramp(ax * x + ay * y + az * z)


def radial(x, y, z):
    """The angle about the y axis as 0 -> 1 (POV-Ray's radial), 0 along +z."""
    return ramp(atan2(x, z) / TAU)


def spherical(x, y, z, radius=1.0):
    """1 at the centre falling linearly to 0 at `radius` and beyond."""
    return clamp(1.0 - sqrt(x * x + y * y + z * z) / radius, 0.0, 1.0)


def onion(x, y, z):
    """Concentric spheres, one per unit radius (ramp)."""
    return ramp(sqrt(x * x + y * y + z * z))


def leopard(x, y, z):
    """Regular spots: ((sin x + sin y + sin z) / 3)^2, in [0, 1]."""
    s = (sin(x) + sin(y) + sin(z)) / 3.0
    return s * s


_CENTRES = ((0.31, -0.17, 0.63), (-0.55, 0.48, -0.12), (0.12, 0.71, -0.58),
            (-0.29, -0.66, 0.41), (0.77, 0.05, -0.36))


def waves(x, y, z, frequency=1.0, centres=_CENTRES):
    """Concentric cosine waves from a few centres, averaged, in [0, 1] (POV-Ray's waves
    draws its centres from noise; these are fixed, so the pattern is reproducible)."""
    s = 0.0
    for cx, cy, cz in centres:
        r = sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2)
        s = s + cos(TAU * frequency * r)
    return 0.5 + 0.5 * s / len(centres)


def ripples(x, y, z, frequency=1.0, centres=_CENTRES):
    """Like `waves` but with POV-Ray's ripples profile: ramps of the distance."""
    s = 0.0
    for cx, cy, cz in centres:
        s = s + fract(frequency * sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2))
    return s / len(centres)


def cells(x, y, z, seed=0):
    """Worley F1 distance clipped to [0, 1]: dark at random feature points (spots)."""
    return clamp(nz.worley(x, y, z, seed), 0.0, 1.0)


def crackle(x, y, z, seed=0):
    """POV-Ray's crackle: F2 - F1 of Worley noise, 0 on cell borders, rising inside."""
    return clamp(nz.worley(x, y, z, seed, second=True), 0.0, 1.0)


