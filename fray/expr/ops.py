"""The one table of DAG ops: name, opcode, arity, NumPy semantics, derivative rule, flags.

Every other list of ops is read from `TABLE`: the tape's opcodes (`tape.py`,
`opcodes.py`), constant folding and fray's functions on arrays (`scalar.py`),
differentiation (`diff.py`), the continuity test of the tracer (`JUMPS`).  The
numba interpreters (`kernels.py` points, `intervals.py` boxes) must stay explicit
`if/elif` chains, so `tests/expr/test_ops.py` runs every row through each of them.

Adding an op: one row here (its opcode is its position; append it), one constant in
`opcodes.py`, one branch in `kernels.run_points`, one in `intervals._interval_op`.

`TAPE_ONLY` ops are no DAG nodes: the tape compiler makes them from several nodes
(SINCOS: a sin and a cos of one argument, two outputs); their opcodes follow the table's.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .noise import noise_array, noise_grad_array

__all__ = ["Op", "TABLE", "OPS", "OPCODES", "TAPE_ONLY", "ARITY", "COMMUTATIVE", "JUMPS"]


@dataclass(frozen=True)
class Op:
    """One op.  `derivative(node, da, wrt)` gives d(node)/d(wrt) from the derivatives `da`
    of its arguments, as an expression or a number; None where there is none."""

    name: str
    arity: int
    numpy: Callable | None  # NumPy semantics on float64 arrays (a `param` last): the oracle
    derivative: Callable | None
    param: str | None = None  # what `Expr.value` holds: "float", "int" or a variable "name"
    jump: bool = False  # discontinuous somewhere: no mean-value bound on the field
    commutative: bool = False  # arguments may be reordered (to share more nodes)


def _make(op, *args, value=None):
    return _node().make(op, *args, value=value)


@functools.cache
def _node():
    """The node module, found when a rule first runs: node.py imports this table."""
    from . import node

    return node


def _powi(a, n):
    return a**n if n >= 0 else 1.0 / a ** (-n)


def _d_sqrt(n, da, wrt):
    # 0 where sqrt(a) = 0: the kink of sqrt(max(q, 0)^2 ...) in box distances
    return _make("select", _make("lt", 0.0, n), da[0] / (2.0 * n), 0.0)


def _d_atan2(n, da, wrt):  # atan2(y, x)
    y, x = n.args
    return (x * da[0] - y * da[1]) / (x * x + y * y)


def _d_powi(n, da, wrt):
    return (n.value * _make("powi", n.args[0], value=n.value - 1)) * da[0]


def _d_pow(n, da, wrt):
    # d(a^b) = a^b (b' log a + b a'/a); the b' term vanishes for constant b
    a, b = n.args
    term = b * _make("pow", a, b - 1.0) * da[0]
    if not (da[1].is_const and da[1].value == 0.0):
        term = term + n * _make("log", a) * da[1]
    return term


def _d_noise(n, da, wrt):
    g = [_make(name, *n.args) for name in ("noise_dx", "noise_dy", "noise_dz")]
    return g[0] * da[0] + g[1] * da[1] + g[2] * da[2]


def _zero(n, da, wrt):
    return 0.0


def _noise_grad(axis):
    return lambda x, y, z: noise_grad_array(x, y, z, axis)


# in opcode order: a row's opcode is its position, so new rows go at the end
TABLE = (
    Op("const", 0, lambda v: np.float64(v), _zero, param="float"),
    Op("var", 0, None, lambda n, da, wrt: 1.0 if n.value == wrt else 0.0, param="name"),
    Op("add", 2, np.add, lambda n, da, wrt: da[0] + da[1], commutative=True),
    Op("sub", 2, np.subtract, lambda n, da, wrt: da[0] - da[1]),
    Op("mul", 2, np.multiply, lambda n, da, wrt: da[0] * n.args[1] + n.args[0] * da[1],
       commutative=True),
    Op("div", 2, np.divide, lambda n, da, wrt: (da[0] - n * da[1]) / n.args[1]),
    Op("neg", 1, np.negative, lambda n, da, wrt: -da[0]),
    Op("abs", 1, np.abs, lambda n, da, wrt: _make("sign", n.args[0]) * da[0]),
    Op("sign", 1, np.sign, _zero, jump=True),
    Op("sqrt", 1, np.sqrt, _d_sqrt),
    Op("exp", 1, np.exp, lambda n, da, wrt: n * da[0]),
    Op("log", 1, np.log, lambda n, da, wrt: da[0] / n.args[0]),
    Op("sin", 1, np.sin, lambda n, da, wrt: _make("cos", n.args[0]) * da[0]),
    Op("cos", 1, np.cos, lambda n, da, wrt: -_make("sin", n.args[0]) * da[0]),
    Op("tan", 1, np.tan, lambda n, da, wrt: (1.0 + n * n) * da[0]),
    Op("atan2", 2, np.arctan2, _d_atan2, jump=True),  # the branch cut
    Op("pow", 2, np.power, _d_pow),
    Op("powi", 1, _powi, _d_powi, param="int"),  # integer exponent, exact for a < 0
    # NaN-ignoring: an undefined operand never hides a defined one
    Op("min", 2, np.fmin, lambda n, da, wrt: _make("select", _make("le", *n.args), *da),
       commutative=True),
    Op("max", 2, np.fmax,
       lambda n, da, wrt: _make("select", _make("le", n.args[1], n.args[0]), *da),
       commutative=True),
    Op("floor", 1, np.floor, _zero, jump=True),
    Op("lt", 2, lambda a, b: np.less(a, b).astype(np.float64), _zero, jump=True),
    Op("le", 2, lambda a, b: np.less_equal(a, b).astype(np.float64), _zero, jump=True),
    Op("select", 3, lambda c, a, b: np.where(c != 0.0, a, b),
       lambda n, da, wrt: _make("select", n.args[0], da[1], da[2]), jump=True),
    Op("noise", 3, noise_array, _d_noise),
    # second derivatives of noise are not supported
    Op("noise_dx", 3, _noise_grad(0), None),
    Op("noise_dy", 3, _noise_grad(1), None),
    Op("noise_dz", 3, _noise_grad(2), None),
)

OPS = {op.name: op for op in TABLE}
OPCODES = {op.name: i for i, op in enumerate(TABLE)}
# sincos: (op, dst of sin, a, dst of cos, 0), made by `tape.compile_tape`
TAPE_ONLY = {name: len(TABLE) + i for i, name in enumerate(("sincos",))}
ARITY = {op.name: op.arity for op in TABLE}
COMMUTATIVE = frozenset(op.name for op in TABLE if op.commutative)
JUMPS = frozenset(op.name for op in TABLE if op.jump)
