"""POV-Ray's color_map and pigment_map: a pattern's value -> colour by sorted stops.

`color_map(pattern, stops)` is a texture: at each point it reads the pattern and
interpolates between the two stops around its value, linearly or smoothly (Hermite).
A stop's entry may itself be a texture (`pigment_map`), so maps nest, and `blend`
mixes two textures by a pattern. Stops are validated once, when the map is made: sorted
values in [0, 1] and colours of three finite numbers. Interpolation is written so a
value equal to a stop gives that stop's colour exactly (a * (1 - s) + b * s with s = 0
or 1), and values below the first or above the last stop take its colour.
"""

from __future__ import annotations

import math
import numbers

from ..expr import clamp, lt, select
from .texture import call

__all__ = ["color_map", "pigment_map", "blend", "layer", "check_stops"]


def _is_colour(c) -> bool:
    try:
        vals = tuple(c)
    except TypeError:
        return False
    return len(vals) == 3 and all(isinstance(v, numbers.Real) and math.isfinite(v)
                                  for v in vals)


def check_stops(stops, textures=False, what="color_map"):
    """The stops as [(value, entry)], after checking them; one clear ValueError otherwise:
    values must be finite, in [0, 1] and sorted (equal neighbours make a hard edge);
    entries colours of 3 finite numbers (or textures/scalars when `textures`)."""
    try:
        items = [(v, c) for v, c in stops]
    except (TypeError, ValueError):
        raise ValueError(f"{what}: stops must be (value, colour) pairs, got {stops!r}") from None
    if not items:
        raise ValueError(f"{what}: needs at least one stop")
    prev = -math.inf
    for i, (v, c) in enumerate(items):
        if not isinstance(v, numbers.Real) or not math.isfinite(v) or not 0.0 <= v <= 1.0:
            raise ValueError(f"{what}: stop {i} has value {v!r}, expected a number in [0, 1]")
        if v < prev:
            raise ValueError(f"{what}: stops must be sorted by value; stop {i} ({v}) comes "
                             f"after {prev}")
        prev = v
        ok = _is_colour(c) or (textures and (callable(c) or isinstance(c, numbers.Real)))
        if not ok:
            kind = "a colour or a texture" if textures else "a colour (r, g, b)"
            raise ValueError(f"{what}: stop {i} ({v}) has {c!r}, expected {kind}")
    return [(float(v), c) for v, c in items]


def _channels(e):
    return tuple(e) if isinstance(e, tuple | list) or hasattr(e, "__iter__") else (e, e, e)


def _lerp(a, b, s):
    return tuple(ai * (1.0 - s) + bi * s for ai, bi in zip(a, b, strict=True))


def _interpolate(t, entries, values, smooth):
    """The map at value t: the segment holding t, chosen by select from the last one
    back, so that t on a stop lands at the start of the next segment (s = 0)."""
    out = entries[-1]
    for k in range(len(values) - 2, -1, -1):
        v0, v1 = values[k], values[k + 1]
        if v1 <= v0:
            continue  # a hard edge: the next segment starts here
        s = clamp((t - v0) / (v1 - v0), 0.0, 1.0)
        if smooth:
            s = s * s * (3.0 - 2.0 * s)
        seg = _lerp(entries[k], entries[k + 1], s)
        below = lt(t, v1)
        out = tuple(select(below, a, b) for a, b in zip(seg, out, strict=True))
    return out


def _map(pattern, stops, smooth, textures, what):
    items = check_stops(stops, textures, what)
    values = [v for v, _ in items]
    if not callable(pattern):
        raise TypeError(f"{what}: the pattern must be a function of (x, y, z)")

    def tex(x, y, z, uv=None, normal=None):
        t = call(pattern, x, y, z, uv, normal)
        entries = [_channels(call(c, x, y, z, uv, normal)) for _, c in items]
        if len(items) == 1:
            return entries[0]
        return _interpolate(t, entries, values, smooth)

    tex.__qualname__ = f"{what}({getattr(pattern, '__name__', 'pattern')})"
    return tex


def color_map(pattern, stops, smooth=False):
    """A colour texture: `pattern` (a function of the point, values in [0, 1]) through
    stops [(value, (r, g, b)), ...] sorted by value; `smooth` eases between stops."""
    return _map(pattern, stops, smooth, False, "color_map")


def pigment_map(pattern, stops, smooth=False):
    """Like `color_map`, but each stop is a texture (or a colour): the textures are
    evaluated at the point and blended by the pattern (POV-Ray's pigment_map)."""
    return _map(pattern, stops, smooth, True, "pigment_map")


def blend(pattern, a, b, smooth=False):
    """Texture `a` where the pattern is 0, `b` where it is 1, mixed in between."""
    return pigment_map(pattern, [(0.0, a), (1.0, b)], smooth)


def layer(bottom, top, alpha):
    """`top` over `bottom` with coverage `alpha` (a number or a scalar texture), like
    POV-Ray's layered textures with filter/transmit: bottom * (1 - a) + top * a."""

    def tex(x, y, z, uv=None, normal=None):
        a = call(alpha, x, y, z, uv, normal)
        lo = _channels(call(bottom, x, y, z, uv, normal))
        hi = _channels(call(top, x, y, z, uv, normal))
        return _lerp(lo, hi, a)

    return tex
