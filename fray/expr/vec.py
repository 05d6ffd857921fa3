"""Vec: a 3-vector whose components may be numbers, NumPy arrays or traced values.

The paper's curve and surface code never says what a point is made of; it only
adds, scales and rotates them.  Vec keeps that: the same expression builds a
point from floats, a whole grid of points from arrays, or a DAG under tracing.
"""

from __future__ import annotations

import math

import numpy as np

from . import functions as fn

__all__ = ["Vec", "dot", "cross", "length", "normalize", "rotate", "to_radians", "angle_radians",
           "as_vec3", "AX", "AY", "AZ"]


class Vec:
    __slots__ = ("x", "y", "z")
    __array_ufunc__ = None

    def __init__(self, x, y=None, z=None):
        if y is None and z is None:
            if isinstance(x, Vec):
                x, y, z = x.x, x.y, x.z
            else:
                x, y, z = x  # any 3-sequence or a (3, ...) array
        self.x, self.y, self.z = x, y, z

    @staticmethod
    def of(v) -> Vec:
        return v if isinstance(v, Vec) else Vec(v)

    def __iter__(self):
        return iter((self.x, self.y, self.z))

    def __len__(self):
        return 3

    def __getitem__(self, i):
        return (self.x, self.y, self.z)[i]

    def __repr__(self):
        return f"Vec({self.x!r}, {self.y!r}, {self.z!r})"

    def _zip(self, o, f):
        if not isinstance(o, Vec):
            try:
                o = Vec(o)
            except (TypeError, ValueError):
                return NotImplemented
        o = Vec.of(o)
        return Vec(f(self.x, o.x), f(self.y, o.y), f(self.z, o.z))

    def __add__(self, o):
        return self._zip(o, lambda a, b: a + b)

    __radd__ = __add__

    def __sub__(self, o):
        return self._zip(o, lambda a, b: a - b)

    def __rsub__(self, o):
        r = self.__neg__()._zip(o, lambda a, b: a + b)
        return r

    def __mul__(self, s):
        if isinstance(s, Vec):
            return self._zip(s, lambda a, b: a * b)
        if callable(s):  # a Curve or Surface: let it lift the product
            return NotImplemented
        return Vec(self.x * s, self.y * s, self.z * s)

    __rmul__ = __mul__

    def __truediv__(self, s):
        if isinstance(s, Vec):
            return self._zip(s, lambda a, b: a / b)
        return Vec(self.x / s, self.y / s, self.z / s)

    def __neg__(self):
        return Vec(-self.x, -self.y, -self.z)

    def __pos__(self):
        return self

    def dot(self, o):
        return dot(self, o)

    def cross(self, o):
        return cross(self, o)

    def length(self):
        return length(self)

    def normalize(self):
        return normalize(self)

    def rotate(self, axis, angle=None, *, radians=None):
        return rotate(self, axis, angle, radians=radians)

    def to_array(self) -> np.ndarray:
        """Components stacked on the last axis: (..., 3) float64."""
        x, y, z = np.broadcast_arrays(*(np.asarray(c, dtype=np.float64) for c in self))
        return np.stack([x, y, z], axis=-1)


def dot(a, b):
    a, b = Vec.of(a), Vec.of(b)
    return a.x * b.x + a.y * b.y + a.z * b.z


def cross(a, b):
    a, b = Vec.of(a), Vec.of(b)
    return Vec(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x)


def length(a):
    return fn.sqrt(dot(a, a))


def normalize(a):
    a = Vec.of(a)
    return a / length(a)


def rotate(v, axis, angle=None, *, radians=None):
    """Rotate v about `axis` (through the origin) by `angle` degrees (Rodrigues).

    Degrees, like every angle a scene types (POV-Ray's and Blender's habit);
    an angle computed in radians (phi of a revolution, rate times distance)
    goes in as `radians=`, unconverted, so no rounding is added to it.
    """
    radians = angle_radians(angle, radians, "rotate")
    v = Vec.of(v)
    k = Vec.of(axis)
    n = np.sqrt(float(k.x) ** 2 + float(k.y) ** 2 + float(k.z) ** 2) if _numeric(k) else None
    if n is not None:
        if n == 0.0:
            raise ValueError("rotate: the axis has zero length")
        k = k / n
    else:
        k = normalize(k)
    c, s = fn.cos(radians), fn.sin(radians)
    return v * c + cross(k, v) * s + k * (dot(k, v) * (1.0 - c))


def angle_radians(degrees, radians, who: str):
    """The one angle given (degrees positionally, or radians=), in radians."""
    if (degrees is None) == (radians is None):
        raise TypeError(f"{who} takes an angle in degrees or radians=, exactly one")
    return to_radians(degrees) if radians is None else radians


def to_radians(degrees):
    """degrees * (pi/180) on a number, an array or a traced value: math.radians' rounding,
    so 90 gives exactly pi/2."""
    return degrees * (math.pi / 180.0)


def as_vec3(p, what: str, scalar: bool = False) -> np.ndarray:
    """A finite numeric 3-vector as a (3,) float array, checked once at construction.

    Why one function: every constructor (knots, centres, axes, offsets) should
    reject the same bad input with the same message.  `scalar=True` lets a
    number stand for (n, n, n) (uniform scale factors, periods).
    """
    try:
        a = np.asarray(tuple(p) if isinstance(p, Vec) else p, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a 3-vector of numbers, got {p!r}") from None
    if scalar and a.shape == ():
        a = np.full(3, float(a))
    if a.shape != (3,) or not np.isfinite(a).all():
        raise ValueError(f"{what} must be a finite 3-vector, got {p!r}")
    return a


def _numeric(v: Vec) -> bool:
    return all(isinstance(c, int | float | np.floating | np.integer) for c in v)


AX = Vec(1.0, 0.0, 0.0)
AY = Vec(0.0, 1.0, 0.0)
AZ = Vec(0.0, 0.0, 1.0)
