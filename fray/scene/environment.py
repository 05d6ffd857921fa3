"""An HDR environment map: the background radiance of every direction, from a lat-long
image (an EXR, or an array), scaled by `strength` and turned about the vertical axis by
`rotation` degrees.

Lat-long convention (y up): pixel column u in [0, 1) is the azimuth, the image's centre
column looking along -z and u growing towards +x; row v in [0, 1) is the polar angle
from straight up (v = 0, the top row) to straight down. A positive `rotation` turns
the map counter-clockwise seen from above (the -z column moves towards -x).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from .values import MAX_BRIGHTNESS, check_number

__all__ = ["Environment", "environment"]

MAX_PIXELS = 64_000_000  # as the renderer's image limit


@dataclass(frozen=True, eq=False)
class Environment:
    """`pixels` (H, W, 3) float32 linear RGB in lat-long layout (module docstring)."""

    pixels: np.ndarray = field(repr=False)
    strength: float = 1.0
    rotation: float = 0.0  # degrees about +y
    source: str = ""

    def __post_init__(self):
        p = np.asarray(self.pixels, dtype=np.float32)
        if p.ndim != 3 or p.shape[2] != 3 or p.shape[0] < 1 or p.shape[1] < 1:
            raise ValueError(f"environment map must be an (H, W, 3) image, got shape {p.shape}")
        if p.shape[0] * p.shape[1] > MAX_PIXELS:
            raise ValueError(f"environment map of {p.shape[1]}x{p.shape[0]} pixels is too large")
        if not np.isfinite(p).all() or (p < 0).any():
            raise ValueError(f"environment map {self.source or '(array)'} has negative or "
                             "non-finite pixels")
        p.setflags(write=False)
        object.__setattr__(self, "pixels", p)
        object.__setattr__(self, "strength", check_number(
            self.strength, "environment strength", 0.0, MAX_BRIGHTNESS))
        object.__setattr__(self, "rotation", check_number(
            self.rotation, "environment rotation", -1e6, 1e6))


def environment(image, strength=1.0, rotation=0.0) -> Environment:
    """The background from a lat-long HDR image: a path to an EXR (its R, G, B) or an
    (H, W, 3) array. Use as ``Scene(..., background=environment("sky.exr"))``; the path
    integrator samples it as a light, the Whitted integrator shows it as background."""
    source = ""
    if isinstance(image, str | os.PathLike):
        from ..io.exr import read_exr

        source = os.fspath(image)
        channels, _ = read_exr(source)
        missing = [c for c in "RGB" if c not in channels]
        if missing:
            raise ValueError(f"environment map {source} has no channel {', '.join(missing)}")
        image = np.stack([np.asarray(channels[c], dtype=np.float32) for c in "RGB"], axis=-1)
    return Environment(np.asarray(image, dtype=np.float32), strength, rotation, source)
