"""Field: a function (x, y, z) -> scalar, negative inside, plus what is known about it.

The function stays an ordinary Python closure (the paper's style): calling a
Field runs it on numbers, NumPy arrays or traced values alike.  What the
renderer needs besides the function travels with it and is propagated by the
combinators: a box known to contain the solid {F <= 0} (`bounds`), where the
tracer isolates roots by interval arithmetic on the traced DAG (no distance
property is assumed, so any field renders).  Unknown is None, never a guess.
"""

from __future__ import annotations

import numpy as np

from fray.expr import Expr, trace_scalar
from fray.scene.transform import check_box, transform_box

__all__ = ["Field", "as_field", "Bounds", "box_union", "box_intersection", "box_affine"]

Bounds = tuple[tuple[float, float, float], tuple[float, float, float]]

_NAME_LIMIT = 120
_UNSET = object()


def _short(name: str) -> str:
    """Names nest (`union(a, twist(b))`); cap them so deep recursion stays cheap."""
    return name if len(name) <= _NAME_LIMIT else name[: _NAME_LIMIT - 3] + "..."


def _check_bounds(bounds) -> Bounds | None:
    return None if bounds is None else check_box(bounds)


def box_union(boxes) -> Bounds | None:
    """Smallest box holding every box; None if any is unknown (an unbounded part)."""
    boxes = list(boxes)
    if not boxes or any(b is None for b in boxes):
        return None
    lo = tuple(min(b[0][i] for b in boxes) for i in range(3))
    hi = tuple(max(b[1][i] for b in boxes) for i in range(3))
    return lo, hi


def box_intersection(boxes) -> Bounds | None:
    """Common part of the known boxes (unknown ones do not restrict); None if none known.

    An empty or flat overlap (an empty solid) also gives None: the box is then
    unknown rather than degenerate, and `derive_bounds` reports the emptiness.
    """
    known = [b for b in boxes if b is not None]
    if not known:
        return None
    lo = tuple(max(b[0][i] for b in known) for i in range(3))
    hi = tuple(min(b[1][i] for b in known) for i in range(3))
    if any(h <= l for l, h in zip(lo, hi, strict=True)):
        return None
    return lo, hi


def box_affine(box: Bounds | None, matrix, offset=(0.0, 0.0, 0.0)) -> Bounds | None:
    """Box around the image of `box` under p -> matrix @ p + offset (its 8 corners)."""
    if box is None:
        return None
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = matrix, offset
    lo, hi = transform_box(m, *box)
    return tuple(lo.tolist()), tuple(hi.tolist())


def as_field(f, what="a field") -> Field:
    """A Field from a Field or any callable of (x, y, z) (no bounds)."""
    if isinstance(f, Field):
        return f
    if callable(f):
        return Field(f)
    raise TypeError(f"{what} must be a function of (x, y, z) or a Field, got {type(f).__name__}")


class Field:
    """An implicit field F(x, y, z), negative inside; immutable.

    `bounds` is a box ((x0, y0, z0), (x1, y1, z1)) containing the whole solid
    {F <= 0}, or a function of no arguments computing it on first use (the
    combinators pass those, so building a big scene stays cheap); None when
    unknown.  Wrapping a Field takes only its function.  Operators: `a | b`
    union, `a & b` intersection, `a - b` difference, `-a` complement.
    """

    __slots__ = ("_fn", "_bounds", "_bounds_fn", "_name", "_expr", "_parts")

    def __init__(self, fn, bounds=None, name=None):
        if isinstance(fn, Field):
            fn = fn._fn
        if not callable(fn):
            raise TypeError(f"a Field wraps a function of (x, y, z), got {type(fn).__name__}")
        if name is None:
            name = getattr(fn, "__name__", None) or type(fn).__name__
        set_ = object.__setattr__
        set_(self, "_fn", fn)
        lazy = callable(bounds)
        set_(self, "_bounds", _UNSET if lazy else _check_bounds(bounds))
        set_(self, "_bounds_fn", bounds if lazy else None)
        set_(self, "_name", _short(str(name)))
        set_(self, "_expr", None)
        set_(self, "_parts", None)  # (op, fields) of a variadic union/intersection

    def __setattr__(self, key, value):
        raise AttributeError("a Field is immutable: use with_bounds(), renamed() "
                             "or the combinators to make a new one")

    # -- the function ------------------------------------------------------------
    def __call__(self, x, y=None, z=None):
        """F at (x, y, z); also F(p) for a Vec, a 3-sequence or a (3, ...) array."""
        if y is None and z is None:
            x, y, z = x
        return self._fn(x, y, z)

    @property
    def fn(self):
        return self._fn

    @property
    def bounds(self) -> Bounds | None:
        if self._bounds is _UNSET:
            object.__setattr__(self, "_bounds", _check_bounds(self._bounds_fn()))
            object.__setattr__(self, "_bounds_fn", None)
        return self._bounds

    @property
    def name(self) -> str:
        return self._name

    @property
    def expr(self) -> Expr:
        """The traced DAG of F over the variables x, y, z (traced once, then cached)."""
        if self._expr is None:
            object.__setattr__(self, "_expr", trace_scalar(self._fn))
        return self._expr

    def __repr__(self):
        return f"Field({self._name}, bounds={self.bounds})"

    # -- new fields with other metadata --------------------------------------------
    def _copy(self, **kw):
        own = self._bounds_fn if self._bounds is _UNSET else self._bounds
        f = Field(self._fn, kw.get("bounds", own), kw.get("name", self._name))
        object.__setattr__(f, "_expr", self._expr)
        return f

    def with_bounds(self, bounds) -> Field:
        """The same field with a box known to contain its solid (None: unknown)."""
        return self._copy(bounds=bounds)

    def renamed(self, name: str) -> Field:
        return self._copy(name=name)

    def bounding_box(self, start=(-1e3, 1e3)) -> Bounds:
        """`bounds` if known, else a box derived by interval arithmetic (may raise)."""
        if self.bounds is not None:
            return self.bounds
        from .bounds import derive_bounds

        return derive_bounds(self, start=start, name=self._name)

    # -- CSG operators ---------------------------------------------------------------
    def __or__(self, other):
        from .csg import union

        return union(self, other) if callable(other) else NotImplemented

    def __ror__(self, other):
        from .csg import union

        return union(other, self) if callable(other) else NotImplemented

    def __and__(self, other):
        from .csg import intersection

        return intersection(self, other) if callable(other) else NotImplemented

    def __rand__(self, other):
        from .csg import intersection

        return intersection(other, self) if callable(other) else NotImplemented

    def __sub__(self, other):
        from .csg import difference

        return difference(self, other) if callable(other) else NotImplemented

    def __rsub__(self, other):
        from .csg import difference

        return difference(other, self) if callable(other) else NotImplemented

    def __neg__(self):
        from .csg import complement

        return complement(self)

    # -- deformations (see deform.py) ------------------------------------------------
    def translate(self, v) -> Field:
        from .deform import translate

        return translate(self, v)

    def rotate(self, axis, degrees) -> Field:
        from .deform import rotate

        return rotate(self, axis, degrees)

    def scale(self, s) -> Field:
        from .deform import scale

        return scale(self, s)

    def twist(self, rate, axis="y") -> Field:
        from .deform import twist

        return twist(self, rate, axis)

    def bend(self, curvature) -> Field:
        from .deform import bend

        return bend(self, curvature)

    def taper(self, rate, axis="y") -> Field:
        from .deform import taper

        return taper(self, rate, axis)

    def elongate(self, h) -> Field:
        from .deform import elongate

        return elongate(self, h)

    def repeat(self, period, count=None) -> Field:
        from .deform import repeat

        return repeat(self, period, count)

    def shell(self, thickness) -> Field:
        from .deform import shell

        return shell(self, thickness)

    def displace(self, g, amount=1.0) -> Field:
        from .deform import displace

        return displace(self, g, amount)

    def offset(self, d) -> Field:
        from .deform import offset

        return offset(self, d)

    def threshold(self, level, inverse=False) -> Field:
        from .deform import threshold

        return threshold(self, level, inverse)

    def deform(self, forward_map, iterations=8) -> Field:
        from .deform import deform

        return deform(self, forward_map, iterations)
