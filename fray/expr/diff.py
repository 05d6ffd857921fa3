"""Exact derivatives of traced expressions, built as new DAG nodes.

Forward-mode differentiation done once, symbolically, on the DAG: the result
is an ordinary expression that shares its subexpressions with the original, so
a (value, gradient) tape costs little more than the value alone, and the
interval interpreter bounds the gradient with no extra code.
"""

from __future__ import annotations

from .node import Expr, const, make, nodes_in_order

__all__ = ["derivative", "gradient"]

_ZERO = None


def _d(node: Expr, da: list, wrt: str):
    op, args = node.op, node.args
    zero = const(0.0)
    if op == "const":
        return zero
    if op == "var":
        return const(1.0) if node.value == wrt else zero
    a = args[0] if args else None
    b = args[1] if len(args) > 1 else None
    if op == "add":
        return da[0] + da[1]
    if op == "sub":
        return da[0] - da[1]
    if op == "mul":
        return da[0] * b + a * da[1]
    if op == "div":
        return (da[0] - node * da[1]) / b
    if op == "neg":
        return -da[0]
    if op == "abs":
        return make("sign", a) * da[0]
    if op in ("sign", "floor", "lt", "le"):
        return zero
    if op == "sqrt":
        # 0 where sqrt(a) = 0: the kink of sqrt(max(q, 0)^2 ...) in box distances
        return make("select", make("lt", 0.0, node), da[0] / (2.0 * node), 0.0)
    if op == "exp":
        return node * da[0]
    if op == "log":
        return da[0] / a
    if op == "sin":
        return make("cos", a) * da[0]
    if op == "cos":
        return -make("sin", a) * da[0]
    if op == "tan":
        return (1.0 + node * node) * da[0]
    if op == "atan2":  # atan2(y, x)
        y, x = a, b
        return (x * da[0] - y * da[1]) / (x * x + y * y)
    if op == "powi":
        n = node.value
        return (n * make("powi", a, value=n - 1)) * da[0]
    if op == "pow":
        # d(a^b) = a^b (b' log a + b a'/a); the b' term vanishes for constant b
        term = b * make("pow", a, b - 1.0) * da[0]
        if not (da[1].is_const and da[1].value == 0.0):
            term = term + node * make("log", a) * da[1]
        return term
    if op == "min":
        return make("select", make("le", a, b), da[0], da[1])
    if op == "max":
        return make("select", make("le", b, a), da[0], da[1])
    if op == "select":
        return make("select", args[0], da[1], da[2])
    if op == "noise":
        x, y, z = args
        g = [make(f"noise_d{c}", x, y, z) for c in "xyz"]
        return g[0] * da[0] + g[1] * da[1] + g[2] * da[2]
    if op.startswith("noise_d"):
        raise NotImplementedError("second derivatives of noise are not supported")
    raise NotImplementedError(f"no derivative rule for op {op!r}")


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
        else:
            memo[id(node)] = _d(node, da, wrt)
    res = [memo[id(o)] for o in outs]
    return res[0] if single else res


def gradient(expr, names=("x", "y", "z")):
    """The gradient of a scalar expression with respect to the named variables."""
    return [derivative(expr, n) for n in names]
