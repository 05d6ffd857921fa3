"""Traced closures: record Python functions as expression DAGs and run them in numba.

`node` builds the DAG, `functions` and `vec` are what users call, `diff` gives
exact derivatives, `tape` flattens a DAG for the interpreters in `kernels`;
`ops` is the one table of ops all of them read.
"""

from .diff import derivative, gradient
from .functions import (
    abs,
    atan2,
    clamp,
    cos,
    exp,
    floor,
    fract,
    ge,
    gt,
    hypot,
    le,
    log,
    logical_and,
    logical_not,
    logical_or,
    lt,
    max,
    min,
    mix,
    mod,
    noise,
    pow,
    select,
    sign,
    sin,
    smoothstep,
    sqrt,
    square,
    step,
    tan,
)
from .node import Expr, TracedBoolError, const, is_expr, substitute, var
from .tape import Tape, compile_tape
from .trace import X, Y, Z, trace_scalar, trace_vector
from .vec import AX, AY, AZ, Vec, cross, dot, length, normalize, rotate

__all__ = [
    "Expr", "TracedBoolError", "const", "var", "is_expr", "substitute",
    "derivative", "gradient", "Tape", "compile_tape", "X", "Y", "Z",
    "trace_scalar", "trace_vector", "Vec", "AX", "AY", "AZ", "dot", "cross", "length",
    "normalize", "rotate",
    "abs", "atan2", "clamp", "cos", "exp", "floor", "fract", "ge", "gt", "hypot", "le",
    "log", "logical_and", "logical_not", "logical_or", "lt", "max", "min", "mix", "mod",
    "noise", "pow", "select", "sign", "sin", "smoothstep", "sqrt", "square", "step", "tan",
]
