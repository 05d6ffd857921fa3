"""What a texture is: a plain Python function of the point, traced like a field.

A texture is any callable ``tex(x, y, z)`` returning a colour (3 values) or a scalar.
It may also accept the keywords ``uv`` (the surface parameters u, v) and ``normal``
(the object-space unit normal, a `Vec`); fray passes only the keywords it declares.
The point is in object space: the world hit point mapped back by the object's inverse
transform, so a texture sticks to a moving object. Tracing turns it into expressions
over the tape variables `VARIABLES`, evaluated at hit points by the same numba tape
interpreter as fields, so a new texture compiles nothing.
"""

from __future__ import annotations

import inspect
import numbers

import numpy as np

from ..expr import Vec, compile_tape, var
from ..expr.kernels import eval_points
from ..expr.trace import _as_expr, _call, describe

__all__ = ["VARIABLES", "call", "trace_texture", "evaluate", "is_texture", "transformed",
           "scaled", "rotated", "translated"]

VARIABLES = ("x", "y", "z", "u", "v", "nx", "ny", "nz")
_SYMBOLS = tuple(var(n) for n in VARIABLES)


def is_texture(value) -> bool:
    """A Material field holds a texture when it is callable (constants are numbers or
    colour tuples)."""
    return callable(value)


def _wants(fn, name) -> bool:
    try:
        params = inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False
    return name in params or any(p.kind is p.VAR_KEYWORD for p in params.values())


def call(tex, x, y, z, uv=None, normal=None):
    """tex(x, y, z), passing `uv` and `normal` only to a texture that declares them. A
    constant (number or colour) is returned as is, so combinators take both."""
    if not callable(tex):
        return tex
    kw = {}
    if uv is not None and _wants(tex, "uv"):
        kw["uv"] = uv
    if normal is not None and _wants(tex, "normal"):
        kw["normal"] = normal
    return tex(x, y, z, **kw)


def trace_texture(tex, channels: int, what: str = "texture"):
    """The expressions of a texture's channels: `channels` is 3 (a colour) or 1; a
    scalar texture where a colour is expected is taken as grey. Raises TypeError naming
    the texture (and `what`, e.g. the material field) on a wrong channel count."""
    x, y, z, u, v, nx, ny, nz = _SYMBOLS
    out = _call(lambda *a: call(tex, *a, uv=(u, v), normal=Vec(nx, ny, nz)), (x, y, z))
    if isinstance(out, Vec | tuple | list | np.ndarray):
        comps = list(out)
    else:
        comps = [out]
    if channels == 3 and len(comps) == 1:
        comps = comps * 3
    if len(comps) != channels:
        raise TypeError(f"{what}: {describe(tex)} returned {len(comps)} channels, "
                        f"expected {channels}")
    for c in comps:
        if not isinstance(c, numbers.Real) and not hasattr(c, "op"):
            raise TypeError(f"{what}: {describe(tex)} returned a {type(c).__name__}")
    return [_as_expr(c, tex, "a texture channel") for c in comps]


def evaluate(tex, points, uv=None, normal=None, channels=None):
    """A texture at (n, 3) points through the tape interpreter, as (n, channels): the
    evaluator the renderer uses, for tests, benchmarks and previews."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    n = len(p)
    inp = np.zeros((len(VARIABLES), n))
    inp[0:3] = p.T
    if uv is not None:
        inp[3:5] = np.asarray(uv, dtype=np.float64).reshape(-1, 2).T
    if normal is not None:
        inp[5:8] = np.asarray(normal, dtype=np.float64).reshape(-1, 3).T
    if channels is None:
        probe = trace_texture(tex, 1) if _is_scalar(tex) else trace_texture(tex, 3)
    else:
        probe = trace_texture(tex, channels)
    return eval_points(compile_tape(probe, VARIABLES), inp).T


def _is_scalar(tex) -> bool:
    try:
        trace_texture(tex, 1)
    except TypeError:
        return False
    return True


def transformed(tex, m):
    """`tex` moved by the 4x4 affine `m` (POV-Ray's texture { ... scale/rotate/translate }):
    the result reads `tex` at m^-1 p, and the normal by m's transpose."""
    inv = np.linalg.inv(np.asarray(m, dtype=np.float64))
    mt = np.asarray(m, dtype=np.float64)[:3, :3].T

    def moved(x, y, z, uv=None, normal=None):
        q = [inv[i, 0] * x + inv[i, 1] * y + inv[i, 2] * z + inv[i, 3] for i in range(3)]
        nrm = None
        if normal is not None:
            n = Vec(normal)
            nrm = Vec(*(mt[i, 0] * n.x + mt[i, 1] * n.y + mt[i, 2] * n.z for i in range(3)))
        return call(tex, *q, uv, nrm)

    moved.__qualname__ = f"transformed({getattr(tex, '__qualname__', 'texture')})"
    return moved


def scaled(tex, s):
    """`tex` scaled by s (a number or 3 factors) about the origin."""
    from ..scene.transform import scaling

    return transformed(tex, scaling(s))


def rotated(tex, axis, degrees):
    """`tex` rotated by `degrees` about `axis`."""
    from ..scene.transform import rotation

    return transformed(tex, rotation(axis, degrees))


def translated(tex, v):
    """`tex` moved by v."""
    from ..scene.transform import translation

    return transformed(tex, translation(v))
