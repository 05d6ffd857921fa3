"""Functional images: an image is a plain function (x, y) -> colour, and these
combinators build new ones from old, like the paper's closures (Elliott's Pan).

A colour is a number (grey) or a 3-sequence / `fray.Vec` (linear RGB). Coordinates are
the image plane's: x to the right, y up; `render_image` maps the pixels onto a window
of it (by default y in [-1, 1]). Everything here is written with fray's math, so an
image runs on floats, on NumPy arrays of sample positions and under tracing alike.

Warps are the paper's displacement maps made first-class: a warp is a function
(x, y) -> (x', y') telling the target pixel where to read the source, so
`displace(img, mx, my, a)` is `warp(img, displacement(mx, my, a))` and composing
displacements is composing warps.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from .. import expr as fx
from ..expr.vec import Vec

__all__ = [
    "ImageFn", "Warp", "ImageError", "rgb", "warp", "compose", "translate", "rotate",
    "scale", "whirl", "displacement", "displace", "blend", "mask", "multiply", "add",
    "quantize", "quantize_warp", "constant", "where",
]

ImageFn = Callable  # (x, y) -> grey | (r, g, b)
Warp = Callable  # (x, y) -> (x', y'): where the target pixel reads the source


class ImageError(ValueError):
    """An image function, raster or image module that cannot be rendered."""


def rgb(c):
    """A colour as a Vec: a grey value is repeated on the three channels."""
    if isinstance(c, Vec):
        return c
    if isinstance(c, tuple | list):
        if len(c) != 3:
            raise ImageError(f"a colour has 1 or 3 channels, got {len(c)}")
        return Vec(*c)
    return Vec(c, c, c)


def _is_rgb(c) -> bool:
    return isinstance(c, Vec | tuple | list)


def _lift(c):
    """Colour constants as images: a callable stays, anything else is a constant image."""
    return c if callable(c) else constant(c)


def constant(c) -> ImageFn:
    """The image that is `c` everywhere."""
    c = rgb(c) if _is_rgb(c) else float(c)

    def img(x, y):
        return c

    return img


# -- warps: where does the target pixel read? --------------------------------------------


def warp(img: ImageFn, w: Warp) -> ImageFn:
    """The target reads `img` at w(x, y): the primitive behind every geometric combinator."""

    def out(x, y):
        u, v = w(x, y)
        return img(u, v)

    return out


def compose(*warps: Warp) -> Warp:
    """One warp doing `warps` in order: warp(warp(img, a), b) == warp(img, compose(a, b)).

    (The target applies the last one first: b moves the target's point, a moves that.)"""

    def w(x, y):
        for f in reversed(warps):
            x, y = f(x, y)
        return x, y

    return w


def _cos_sin(degrees: float) -> tuple[float, float]:
    """cos and sin of an angle in degrees, exact for multiples of 90 (so four quarter
    turns give back the very same coordinates)."""
    d = float(degrees) % 360.0
    if d % 90.0 == 0.0:
        return {0.0: (1.0, 0.0), 90.0: (0.0, 1.0), 180.0: (-1.0, 0.0), 270.0: (0.0, -1.0)}[d]
    r = math.radians(d)
    return math.cos(r), math.sin(r)


def translate(img: ImageFn, dx: float, dy: float) -> ImageFn:
    """Move the image by (dx, dy)."""
    return warp(img, lambda x, y: (x - dx, y - dy))


def rotate(img: ImageFn, degrees: float, centre=(0.0, 0.0)) -> ImageFn:
    """Turn the image counter-clockwise by `degrees` about `centre`."""
    c, s = _cos_sin(degrees)
    cx, cy = centre

    def w(x, y):
        px, py = x - cx, y - cy
        return c * px + s * py + cx, c * py - s * px + cy  # the inverse rotation

    return warp(img, w)


def scale(img: ImageFn, sx: float, sy: float | None = None) -> ImageFn:
    """Enlarge the image by sx across and sy (default sx) up, about the origin."""
    sy = sx if sy is None else sy
    if sx == 0 or sy == 0:
        raise ImageError("scale: a factor of 0 collapses the image")
    return warp(img, lambda x, y: (x / sx, y / sy))


def whirl(img: ImageFn, strength: float, radius: float, centre=(0.0, 0.0)) -> ImageFn:
    """Twist the image about `centre`: `strength` degrees at the centre, falling to 0 at
    `radius` as (1 - r/radius)^2, untouched outside. The closed-form twin of the
    paper's displacement-map whirl (scenes/whirl.py builds that one)."""
    if radius <= 0:
        raise ImageError(f"whirl: radius must be positive, got {radius}")
    k = math.radians(float(strength))
    cx, cy = centre

    def w(x, y):
        px, py = x - cx, y - cy
        t = fx.max(1.0 - fx.sqrt(px * px + py * py) / radius, 0.0)
        a = k * t * t
        c, s = fx.cos(a), fx.sin(a)
        return c * px + s * py + cx, c * py - s * px + cy

    return warp(img, w)


def displacement(map_x: ImageFn | None, map_y: ImageFn | None, amount=1.0) -> Warp:
    """The paper's (GIMP's) displacement map as a warp: the target (x, y) reads the
    source at (x + ax * map_x(x, y), y + ay * map_y(x, y)). Maps are grey images of
    signed values; `amount` is a number or a pair (ax, ay); a None map leaves its axis."""
    ax, ay = (amount, amount) if isinstance(amount, int | float) else amount

    def w(x, y):
        u = x if map_x is None else x + ax * map_x(x, y)
        v = y if map_y is None else y + ay * map_y(x, y)
        return u, v

    return w


def displace(img: ImageFn, map_x: ImageFn | None, map_y: ImageFn | None,
             amount=1.0) -> ImageFn:
    """`img` displaced by the maps (see `displacement`): a linear gradient map f(x) = x
    on the x axis gives the paper's scaling x -> (1 + a) x."""
    return warp(img, displacement(map_x, map_y, amount))


def quantize_warp(w: Warp, bits: int = 8, bound: float = 1.0) -> Warp:
    """The warp stored as GIMP stores a displacement map: its displacement w(p) - p in
    `bits` bits per axis over [-bound, bound] (the map's amount). Composing such maps is
    where the paper's 8-bit collapse comes from."""
    levels = _levels(bits)

    def out(x, y):
        u, v = w(x, y)
        return (x + _quantize1(u - x, levels, -bound, bound),
                y + _quantize1(v - y, levels, -bound, bound))

    return out


# -- pointwise combinators ---------------------------------------------------------------


def _mix(a, b, t):
    if _is_rgb(a) or _is_rgb(b):
        return fx.mix(rgb(a), rgb(b), t)
    return fx.mix(a, b, t)


def blend(a, b, t=0.5) -> ImageFn:
    """Linear blend of images (or colours) a and b: a at t = 0, b at t = 1; `t` is a
    number or a grey image."""
    a, b, t = _lift(a), _lift(b), _lift(t)
    return lambda x, y: _mix(a(x, y), b(x, y), t(x, y))


def mask(img, m, background=0.0) -> ImageFn:
    """`img` where the grey mask `m` is 1, `background` where it is 0 (blended between)."""
    return blend(background, img, m)


def _pointwise(op, imgs):
    imgs = [_lift(i) for i in imgs]

    def out(x, y):
        vals = [i(x, y) for i in imgs]
        if any(_is_rgb(v) for v in vals):
            vals = [rgb(v) for v in vals]
        r = vals[0]
        for v in vals[1:]:
            r = op(r, v)
        return r

    return out


def _select(cond, a, b):
    """`a` where cond is non-zero, else `b`, channel by channel and exactly."""
    if _is_rgb(a) or _is_rgb(b):
        return Vec(*(fx.select(cond, p, q) for p, q in zip(rgb(a), rgb(b), strict=True)))
    return fx.select(cond, a, b)


def where(cond, a, b) -> ImageFn:
    """`a` where the grey image `cond` is non-zero, else `b`: a hard mask, no blending."""
    cond, a, b = _lift(cond), _lift(a), _lift(b)
    return lambda x, y: _select(cond(x, y), a(x, y), b(x, y))


def multiply(*imgs) -> ImageFn:
    """Pointwise product (GIMP's multiply layer mode; a map weighted by another)."""
    return _pointwise(lambda a, b: a * b, imgs)


def add(*imgs) -> ImageFn:
    """Pointwise sum."""
    return _pointwise(lambda a, b: a + b, imgs)


def _quantize1(v, levels, lo, hi):
    q = fx.floor(fx.clamp((v - lo) / (hi - lo), 0.0, 1.0) * levels + 0.5)
    return lo + q * ((hi - lo) / levels)


def _levels(bits) -> float:
    if not 1 <= int(bits) <= 24:
        raise ImageError(f"quantize: bits must be in 1..24, got {bits}")
    return float(2 ** int(bits) - 1)


def quantize(img: ImageFn, bits: int = 8, lo: float = 0.0, hi: float = 1.0) -> ImageFn:
    """Store the image in `bits` bits per channel over [lo, hi], as GIMP does at every
    step: values are clamped and rounded to the nearest of 2^bits levels. A signed
    displacement map uses lo=-1, hi=1, where, as in GIMP, 0 is not a level."""
    levels = _levels(bits)

    def out(x, y):
        v = img(x, y)
        if _is_rgb(v):
            return Vec(*(_quantize1(c, levels, lo, hi) for c in rgb(v)))
        return _quantize1(v, levels, lo, hi)

    return out
