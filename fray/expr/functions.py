"""fray's polymorphic math: each function works on numbers, NumPy arrays and traced values.

A scene written with these runs unchanged on floats (to test it), on arrays (to
plot it) and under tracing (to render it).  On traced values they record a DAG
node; otherwise they compute with the op's NumPy semantics (`ops.TABLE`, via `scalar.py`).
"""

from __future__ import annotations

import builtins

import numpy as np

from .node import Expr, make, power
from .scalar import apply_numpy

__all__ = [
    "sqrt", "exp", "log", "sin", "cos", "tan", "atan2", "pow", "min", "max", "abs",
    "sign", "floor", "fract", "mod", "clamp", "mix", "smoothstep", "select", "noise",
    "lt", "le", "gt", "ge", "logical_and", "logical_or", "logical_not", "hypot", "square",
    "step",
]


def _traced(*xs):
    return builtins.any(isinstance(x, Expr) for x in xs)


def _result(r):
    r = np.asarray(r)
    return float(r) if r.ndim == 0 else r


def _unary(op):
    def f(x):
        if isinstance(x, Expr):
            return make(op, x)
        return _result(apply_numpy(op, [x]))

    f.__name__ = op
    f.__doc__ = f"{op}(x) on numbers, arrays or traced values."
    return f


sqrt = _unary("sqrt")
exp = _unary("exp")
log = _unary("log")
sin = _unary("sin")
cos = _unary("cos")
tan = _unary("tan")
sign = _unary("sign")
floor = _unary("floor")


def abs(x):  # noqa: A001 - deliberately mirrors the builtin
    """|x|; also what Python's builtin abs() does on a traced value."""
    if isinstance(x, Expr):
        return make("abs", x)
    return _result(apply_numpy("abs", [x]))


def _binary(op, a, b):
    if _traced(a, b):
        return make(op, a, b)
    return _result(apply_numpy(op, [a, b]))


def atan2(y, x):
    """Angle of (x, y) in (-pi, pi]."""
    return _binary("atan2", y, x)


def pow(a, b):  # noqa: A001
    """a ** b.  Integer exponents work for negative a; others give NaN there."""
    if _traced(a, b):
        return power(a, b)
    return _result(apply_numpy("pow", [a, b]))


def min(a, b, *rest):  # noqa: A001
    """Smallest argument (the union of fields); NaN arguments are ignored."""
    r = _binary("min", a, b)
    for c in rest:
        r = _binary("min", r, c)
    return r


def max(a, b, *rest):  # noqa: A001
    """Largest argument (the intersection of fields); NaN arguments are ignored."""
    r = _binary("max", a, b)
    for c in rest:
        r = _binary("max", r, c)
    return r


def lt(a, b):
    """1 where a < b else 0: a condition for `select`."""
    return _binary("lt", a, b)


def le(a, b):
    return _binary("le", a, b)


def gt(a, b):
    return _binary("lt", b, a)


def ge(a, b):
    return _binary("le", b, a)


def select(cond, a, b):
    """`a` where `cond` holds (is non-zero), else `b`: the traced form of `a if cond else b`."""
    if _traced(cond, a, b):
        return make("select", cond, a, b)
    return _result(apply_numpy("select", [cond, a, b]))


def logical_and(a, b):
    return min(a, b)


def logical_or(a, b):
    return max(a, b)


def logical_not(a):
    return 1.0 - a


def square(x):
    return x * x


def hypot(a, b):
    return sqrt(a * a + b * b)


def fract(x):
    """x - floor(x), in [0, 1)."""
    return x - floor(x)


def mod(x, y):
    """x modulo y with the sign of y (GLSL/POV-Ray style `x - y*floor(x/y)`)."""
    return x - y * floor(x / y)


def clamp(x, lo, hi):
    return min(max(x, lo), hi)


def mix(a, b, t):
    """Linear interpolation: a at t = 0, b at t = 1."""
    return a + (b - a) * t


def step(edge, x):
    """0 below `edge`, 1 from it on."""
    return le(edge, x)


def smoothstep(e0, e1, x):
    """Hermite ramp from 0 at e0 to 1 at e1."""
    t = clamp((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def noise(x, y, z):
    """Perlin gradient noise in about [-1, 1] (see `noise.py`)."""
    if _traced(x, y, z):
        return make("noise", x, y, z)
    return _result(apply_numpy("noise", [x, y, z]))
