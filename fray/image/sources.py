"""Simple image sources: gradients (the paper's displacement maps), checker, stripes, disc.

Gradients follow GIMP's: a value t running from 0 at the start to 1 at the end, mapped
to colours c0 -> c1. `extend="clamp"` holds the end colours beyond, "repeat" starts
again, "none" extrapolates linearly, which is what a displacement map f(x) = a x needs.
"""

from __future__ import annotations

import math

from .. import expr as fx
from .core import ImageError, ImageFn, _is_rgb, _select, rgb

__all__ = ["linear_gradient", "radial_gradient", "checker", "stripes", "disc"]

_EXTEND = ("clamp", "repeat", "none")


def _ramp(t, c0, c1, extend):
    if extend not in _EXTEND:
        raise ImageError(f"gradient extend must be one of {_EXTEND}, got {extend!r}")
    if extend == "clamp":
        t = fx.clamp(t, 0.0, 1.0)
    elif extend == "repeat":
        t = fx.fract(t)
    if _is_rgb(c0) or _is_rgb(c1):
        return fx.mix(rgb(c0), rgb(c1), t)
    return fx.mix(c0, c1, t)


def linear_gradient(start=(-1.0, 0.0), end=(1.0, 0.0), c0=0.0, c1=1.0,
                    extend="clamp") -> ImageFn:
    """c0 at `start`, c1 at `end`, constant across the line between them. With the
    defaults and c0=-1, extend="none" it is the coordinate x itself."""
    (sx, sy), (ex, ey) = start, end
    dx, dy = ex - sx, ey - sy
    n2 = dx * dx + dy * dy
    if n2 == 0:
        raise ImageError("linear_gradient: start and end are the same point")
    _ramp(0.0, c0, c1, extend)  # check the arguments now, not at render time

    def img(x, y):
        return _ramp(((x - sx) * dx + (y - sy) * dy) / n2, c0, c1, extend)

    return img


def radial_gradient(centre=(0.0, 0.0), radius=1.0, c0=1.0, c1=0.0,
                    extend="clamp") -> ImageFn:
    """c0 at `centre`, c1 at distance `radius`: with the defaults, the weight 1 - r/R
    that turns the paper's linear-gradient rotation into a whirl."""
    if radius <= 0:
        raise ImageError(f"radial_gradient: radius must be positive, got {radius}")
    cx, cy = centre
    _ramp(0.0, c0, c1, extend)

    def img(x, y):
        px, py = x - cx, y - cy
        return _ramp(fx.sqrt(px * px + py * py) / radius, c0, c1, extend)

    return img


def checker(size=0.25, c0=0.0, c1=1.0) -> ImageFn:
    """Squares of side `size`, c1 on the one with its lower-left corner at the origin."""
    if size <= 0:
        raise ImageError(f"checker: size must be positive, got {size}")

    def img(x, y):
        odd = fx.mod(fx.floor(x / size) + fx.floor(y / size), 2.0)
        return _select(odd, c0, c1)

    return img


def stripes(period=0.25, angle=0.0, c0=0.0, c1=1.0, duty=0.5) -> ImageFn:
    """Bands of c1 (a fraction `duty` of each period) and c0, across the direction
    `angle` (degrees from the x axis)."""
    if period <= 0:
        raise ImageError(f"stripes: period must be positive, got {period}")
    ca, sa = math.cos(math.radians(angle)), math.sin(math.radians(angle))

    def img(x, y):
        return _select(fx.lt(fx.fract((x * ca + y * sa) / period), duty), c1, c0)

    return img


def disc(centre=(0.0, 0.0), radius=0.5, c_in=1.0, c_out=0.0, soft=0.0) -> ImageFn:
    """c_in inside the circle, c_out outside; `soft` > 0 blends across that width."""
    cx, cy = centre

    def img(x, y):
        px, py = x - cx, y - cy
        r = fx.sqrt(px * px + py * py)
        if soft <= 0:
            return _select(fx.lt(r, radius), c_in, c_out)
        return _ramp(fx.smoothstep(radius - soft, radius + soft, r), c_in, c_out, "none")

    return img
