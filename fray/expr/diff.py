"""Exact derivatives of traced expressions, built as new DAG nodes.

Forward-mode differentiation done once, symbolically, on the DAG: the result
is an ordinary expression that shares its subexpressions with the original, so
a (value, gradient) tape costs little more than the value alone, and the
interval interpreter bounds the gradient with no extra code.  The rule of each
op is the `derivative` column of `ops.TABLE`.
"""

from __future__ import annotations

from .node import Expr, const, lift, nodes_in_order
from .ops import OPS

__all__ = ["derivative", "gradient"]


def derivative(outputs, wrt: str):
    """d(outputs)/d(variable named `wrt`), for one expression or a list."""
    single = isinstance(outputs, Expr)
    outs = [outputs] if single else list(outputs)
    outs = [o if isinstance(o, Expr) else const(o) for o in outs]
    memo: dict[int, Expr] = {}
    for node in nodes_in_order(outs):
        da = [memo[id(a)] for a in node.args]
        if node.args and all(d.is_const and d.value == 0.0 for d in da):
            memo[id(node)] = const(0.0)  # constant w.r.t. `wrt`: skip the rule
            continue
        rule = OPS[node.op].derivative
        if rule is None:
            raise NotImplementedError(f"no derivative rule for op {node.op!r}")
        memo[id(node)] = lift(rule(node, da, wrt))
    res = [memo[id(o)] for o in outs]
    return res[0] if single else res


def gradient(expr, names=("x", "y", "z")):
    """The gradient of a scalar expression with respect to the named variables."""
    return [derivative(expr, n) for n in names]
