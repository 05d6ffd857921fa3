"""Call user functions with symbolic arguments and check what comes back.

Tracing is where a scene's Python meets fray's compiler, so its errors name the
function and what was wrong with it, instead of a numba traceback later.
"""

from __future__ import annotations

import numbers

from .node import Expr, TracedBoolError, const
from .vec import Vec

__all__ = ["trace_scalar", "trace_vector", "X", "Y", "Z", "describe"]

X, Y, Z = (Expr("var", (), n) for n in "xyz")


def describe(fn) -> str:
    """`name (file:line)` of a function, for error messages."""
    code = getattr(fn, "__code__", None)
    name = getattr(fn, "__qualname__", None) or type(fn).__name__
    if code is None:
        return name
    return f"{name} ({code.co_filename}:{code.co_firstlineno})"


def _as_expr(v, fn, what):
    if isinstance(v, Expr):
        return v
    if isinstance(v, numbers.Real):
        return const(float(v))
    raise TypeError(f"{describe(fn)} returned {type(v).__name__} where {what} was expected")


def _call(fn, args):
    try:
        return fn(*args)
    except TracedBoolError as e:
        raise TracedBoolError(f"while tracing {describe(fn)}: {e}") from None
    except TypeError as e:
        if "traced fray expression" in str(e):
            raise TypeError(f"while tracing {describe(fn)}: {e}") from None
        raise


def trace_scalar(fn, args=(X, Y, Z)) -> Expr:
    """Trace a function returning one number (a field, a texture channel)."""
    v = _call(fn, args)
    if isinstance(v, Vec | tuple | list):
        raise TypeError(f"{describe(fn)} returned a vector where a scalar was expected")
    return _as_expr(v, fn, "a scalar")


def trace_vector(fn, args=(X, Y, Z)) -> tuple[Expr, Expr, Expr]:
    """Trace a function returning a 3-vector (a deformation, a curve, a surface)."""
    v = _call(fn, args)
    try:
        comps = tuple(v)
    except TypeError:
        raise TypeError(
            f"{describe(fn)} returned {type(v).__name__} where a 3-vector was expected"
        ) from None
    if len(comps) != 3:
        raise TypeError(f"{describe(fn)} returned {len(comps)} components, expected 3")
    return tuple(_as_expr(c, fn, "a vector component") for c in comps)
