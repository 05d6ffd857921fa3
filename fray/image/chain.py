"""Filter chains written as text, `name:arg,arg,key=value`, as `fray filter --op` takes
them: each spec becomes a function array -> array, and a chain is their composition.

One table, `OPS`, says for every name which function it calls and the parameters it
takes in order (with their types), so the parser, the error messages and the help text
all come from it.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import reduce

import numpy as np

from . import filters as F
from . import morphology as M
from .core import ImageError

__all__ = ["OPS", "parse_op", "parse_chain", "describe_ops"]


def _morph(fn):
    return lambda img, radius=1: fn(img, M.disc_se(radius))


# Parameter kinds: (type, lowest allowed, lowest included?)
POS_INT, NAT, POS, REAL = (int, 1, True), (int, 0, True), (float, 0.0, False), (float, None, 0)
# name -> (function(img, *params, mode=...), ((param, kind, default), ...), takes mode)
OPS: dict[str, tuple[Callable, tuple, bool]] = {
    "box": (F.box, (("size", POS_INT, 3),), True),
    "gaussian": (F.gaussian, (("sigma", POS, 1.0),), True),
    "binomial": (F.binomial, (("order", NAT, 4),), True),
    "unsharp": (F.unsharp, (("sigma", POS, 1.0), ("amount", REAL, 0.5)), True),
    "sobel": (lambda img, mode="reflect": F.gradient_magnitude(img, "sobel", mode), (), True),
    "scharr": (lambda img, mode="reflect": F.gradient_magnitude(img, "scharr", mode), (),
               True),
    "laplacian": (F.laplacian, (), True),
    "median": (F.median, (("size", POS_INT, 3),), True),
    "bilateral": (F.bilateral, (("sigma_space", POS, 2.0), ("sigma_range", POS, 0.1)),
                  True),
    "erode": (_morph(M.erode), (("radius", NAT, 1),), False),
    "dilate": (_morph(M.dilate), (("radius", NAT, 1),), False),
    "open": (_morph(M.opening), (("radius", NAT, 1),), False),
    "close": (_morph(M.closing), (("radius", NAT, 1),), False),
    "gradient": (_morph(M.morph_gradient), (("radius", NAT, 1),), False),
    "tophat": (_morph(M.tophat), (("radius", NAT, 1),), False),
}


def describe_ops() -> str:
    """One line listing every op with its parameters, for --help."""
    return "; ".join(f"{name}" + (":" + ",".join(p for p, _, _ in params) if params else "")
                     for name, (_, params, _) in OPS.items())


def _value(kind, text, what):
    typ, low, closed = kind
    noun = "a whole number" if typ is int else "a number"
    try:
        v = typ(text)
    except ValueError:
        raise ImageError(f"{what}: expected {noun}, got {text!r}") from None
    if typ is float and not np.isfinite(v):
        raise ImageError(f"{what}: expected a finite number, got {text!r}")
    if low is not None and (v < low or (v == low and not closed)):
        raise ImageError(f"{what}: must be {'>=' if closed else '>'} {low}, got {text}")
    return v


def parse_op(spec: str) -> Callable[[np.ndarray], np.ndarray]:
    """`name:arg,arg,mode=wrap` -> the function img -> filtered img (checked now, so a
    bad chain fails before any file is read)."""
    name, _, rest = spec.partition(":")
    name = name.strip().lower()
    if name not in OPS:
        raise ImageError(f"unknown filter op {name!r} in {spec!r}; ops: {', '.join(OPS)}")
    fn, params, takes_mode = OPS[name]
    args, kwargs = [], {}
    for item in [s.strip() for s in rest.split(",")] if rest.strip() else []:
        key, eq, val = item.partition("=")
        if eq:
            if key != "mode" or not takes_mode:
                raise ImageError(f"op {spec!r}: unknown option {key!r}"
                                 + (" (only mode=...)" if takes_mode else ""))
            if val not in F.BORDER_MODES:
                raise ImageError(f"op {spec!r}: mode must be one of "
                                 f"{', '.join(F.BORDER_MODES)}, got {val!r}")
            kwargs["mode"] = val
        else:
            args.append(item)
    if len(args) > len(params):
        raise ImageError(f"op {spec!r}: {name} takes at most {len(params)} parameter(s) "
                         f"({', '.join(p for p, _, _ in params) or 'none'}), got {len(args)}")
    values = [_value(kind, a, f"op {spec!r}, {p}")
              for (p, kind, _), a in zip(params[:len(args)], args, strict=True)]
    values += [default for _, _, default in params[len(values):]]
    return lambda img: fn(img, *values, **kwargs)


def parse_chain(specs) -> Callable[[np.ndarray], np.ndarray]:
    """The composition of the ops, first spec applied first."""
    fns = [parse_op(s) for s in specs]
    return lambda img: reduce(lambda acc, f: f(acc), fns, img)
