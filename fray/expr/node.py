"""Immutable, hash-consed expression DAG recorded by calling user functions.

A user's field, curve or texture is a plain Python function.  fray calls it
once with symbolic arguments (`Expr` variables); every arithmetic operation on
an `Expr` builds a new node instead of computing a number.  Identical
subexpressions are shared (hash-consing), constants are folded and trivial
identities simplified in the constructors, so the recorded DAG is small.

Nodes are interned in a weak table: a DAG that nobody references any more is
collected, so tracing many scenes never grows memory silently.
"""

from __future__ import annotations

import math
import weakref

from .ops import ARITY, COMMUTATIVE
from .ops import OPS as _ROWS

__all__ = ["Expr", "const", "var", "is_expr", "OPS", "TracedBoolError"]

OPS = ARITY  # op name -> arity, from the one table in `ops.py`


class TracedBoolError(TypeError):
    """A traced value was used where Python needs a real bool."""


_BOOL_MESSAGE = (
    "a traced fray expression has no truth value: Python's `if`, `and`, `or`, `not`, "
    "builtin min()/max() and chained comparisons cannot branch on it. Write the choice as "
    "data instead: fray.select(cond, a, b) for `a if cond else b`, fray.min/fray.max for "
    "min()/max(), fray.clamp for clamping."
)

_FLOAT_MESSAGE = (
    "a traced fray expression cannot become a Python number ({what}): functions of the "
    "`math` module, float(), int() and round() need real numbers. Use fray's own functions "
    "(fray.sin, fray.sqrt, fray.floor, ...), which work on numbers, arrays and traced values."
)

_table: weakref.WeakValueDictionary = weakref.WeakValueDictionary()


class Expr:
    """One node of a traced expression: `op` applied to `args` (and `value`)."""

    __slots__ = ("op", "args", "value", "_hash", "__weakref__")
    __array_ufunc__ = None  # make NumPy defer to Expr's reflected operators

    op: str
    args: tuple
    value: float | int | str | None

    def __new__(cls, op, args=(), value=None):
        key = (op, tuple(id(a) for a in args), value)
        node = _table.get(key)
        if node is not None:
            return node
        node = object.__new__(cls)
        node.op, node.args, node.value = op, tuple(args), value
        node._hash = hash(key)
        _table[key] = node
        return node

    def __hash__(self):
        return self._hash

    def __reduce__(self):
        return (Expr, (self.op, self.args, self.value))

    def __repr__(self):
        param = _ROWS[self.op].param
        if param == "float":
            return repr(self.value)
        if param == "name":
            return str(self.value)
        args = [repr(a) for a in self.args] + ([str(self.value)] if param else [])
        return f"{self.op}({', '.join(args)})"

    # -- Python protocol guards -------------------------------------------------
    def __bool__(self):
        raise TracedBoolError(_BOOL_MESSAGE)

    def __float__(self):
        raise TypeError(_FLOAT_MESSAGE.format(what="float() or a math function"))

    def __int__(self):
        raise TypeError(_FLOAT_MESSAGE.format(what="int()"))

    def __index__(self):
        raise TypeError(_FLOAT_MESSAGE.format(what="used as an index"))

    def __round__(self, ndigits=None):
        raise TypeError(_FLOAT_MESSAGE.format(what="round()"))

    def __iter__(self):
        raise TypeError("a traced scalar is not a vector: it cannot be unpacked or iterated")

    # -- arithmetic ------------------------------------------------------------
    def __add__(self, o):
        return NotImplemented if _operand(o) is None else make("add", self, o)

    def __radd__(self, o):
        return NotImplemented if _operand(o) is None else make("add", o, self)

    def __sub__(self, o):
        return NotImplemented if _operand(o) is None else make("sub", self, o)

    def __rsub__(self, o):
        return NotImplemented if _operand(o) is None else make("sub", o, self)

    def __mul__(self, o):
        return NotImplemented if _operand(o) is None else make("mul", self, o)

    def __rmul__(self, o):
        return NotImplemented if _operand(o) is None else make("mul", o, self)

    def __truediv__(self, o):
        return NotImplemented if _operand(o) is None else make("div", self, o)

    def __rtruediv__(self, o):
        return NotImplemented if _operand(o) is None else make("div", o, self)

    def __pow__(self, o):
        return power(self, o)

    def __rpow__(self, o):
        return power(o, self)

    def __neg__(self):
        return make("neg", self)

    def __pos__(self):
        return self

    def __abs__(self):
        return make("abs", self)

    def __mod__(self, o):
        a, b = lift(self), lift(o)
        return a - b * make("floor", a / b)

    def __rmod__(self, o):
        return lift(o).__mod__(self)

    def __lt__(self, o):
        return make("lt", self, o)

    def __le__(self, o):
        return make("le", self, o)

    def __gt__(self, o):
        return make("lt", o, self)

    def __ge__(self, o):
        return make("le", o, self)

    @property
    def is_const(self):
        return self.op == "const"


def is_expr(x) -> bool:
    return isinstance(x, Expr)


def const(v) -> Expr:
    v = float(v)
    return Expr("const", (), v)


def var(name: str) -> Expr:
    return Expr("var", (), name)


def lift(x) -> Expr:
    if isinstance(x, Expr):
        return x
    if isinstance(x, bool | int | float) or hasattr(x, "__float__"):
        try:
            return const(float(x))
        except TypeError:
            pass
    raise TypeError(
        f"cannot combine a traced fray expression with {type(x).__name__!r}: "
        "only numbers and other traced values can meet inside a traced function"
    )


def _fold(op, vals, value=None):
    """Evaluate `op` on constants, with the same semantics as the kernels."""
    from .scalar import apply_scalar

    return apply_scalar(op, vals, value)


def power(a, b):
    """a ** b: integer constant exponents become `powi` (faster, defined for a < 0)."""
    b_is_num = not isinstance(b, Expr) or b.is_const
    if b_is_num:
        bv = b.value if isinstance(b, Expr) else float(b)
        if float(bv).is_integer() and abs(bv) <= 64:
            return make("powi", a, value=int(bv))
    return make("pow", a, b)


def _operand(x):
    """An operand of an arithmetic dunder, or None to return NotImplemented (so a Vec
    or a Curve on the other side handles `expr * vec` itself)."""
    if isinstance(x, Expr | bool | int | float) or (
            hasattr(x, "__float__") and not hasattr(x, "__len__")):
        return x
    return None


def make(op, *args, value=None) -> Expr:
    """Build a node, folding constants and applying local simplifications."""
    args = tuple(lift(a) for a in args)
    arity = ARITY.get(op)
    if arity != len(args):
        raise ValueError(f"unknown op {op!r}" if arity is None
                         else f"{op} takes {arity} arguments, got {len(args)}")
    if args and all(a.is_const for a in args):
        return const(_fold(op, [a.value for a in args], value))
    simplified = _simplify(op, args, value)
    if simplified is not None:
        return simplified
    if op in COMMUTATIVE and args[0].is_const and not args[1].is_const:
        args = (args[1], args[0])  # canonical order: constants last, shares more nodes
    return Expr(op, args, value)


def _is(a: Expr, v: float) -> bool:
    return a.is_const and a.value == v


def _simplify(op, args, value):
    if op == "add":
        a, b = args
        if _is(b, 0.0):
            return a
        if _is(a, 0.0):
            return b
        if b.op == "neg":
            return make("sub", a, b.args[0])
    elif op == "sub":
        a, b = args
        if _is(b, 0.0):
            return a
        if _is(a, 0.0):
            return make("neg", b)
        if a is b:
            return const(0.0)
    elif op == "mul":
        a, b = args
        for x, y in ((a, b), (b, a)):
            if _is(x, 1.0):
                return y
            if _is(x, 0.0):
                return const(0.0)
            if _is(x, -1.0):
                return make("neg", y)
        if a is b:
            return make("powi", a, value=2)
    elif op == "div":
        a, b = args
        if _is(b, 1.0):
            return a
        if b.is_const and b.value != 0.0:
            return make("mul", a, 1.0 / b.value)
    elif op == "neg":
        (a,) = args
        if a.op == "neg":
            return a.args[0]
    elif op == "powi":
        (a,) = args
        if value == 1:
            return a
        if value == 0:
            return const(1.0)
        if a.op == "powi" and a.value * value <= 64:
            return make("powi", a.args[0], value=a.value * value)
    elif op == "pow":
        a, b = args
        if _is(b, 0.5):
            return make("sqrt", a)
    elif op in ("min", "max"):
        a, b = args
        if a is b:
            return a
    elif op == "select":
        c, a, b = args
        if c.is_const:
            return a if c.value != 0.0 else b
        if a is b:
            return a
    elif op == "abs":
        (a,) = args
        if a.op in ("abs", "sqrt", "exp") or (a.op == "powi" and a.value % 2 == 0):
            return a
    return None


def nodes_in_order(outputs) -> list[Expr]:
    """Every node reachable from `outputs`, children before parents (iterative DFS)."""
    order, seen = [], set()
    stack = [(o, False) for o in reversed(outputs)]
    while stack:
        node, expanded = stack.pop()
        if expanded:
            order.append(node)
            continue
        if id(node) in seen:
            continue
        seen.add(id(node))
        stack.append((node, True))
        for a in reversed(node.args):
            if id(a) not in seen:
                stack.append((a, False))
    return order


def substitute(outputs, mapping: dict) -> list[Expr]:
    """Replace variables (by name) with expressions: the DAG form of F(M^-1 x)."""
    memo: dict[int, Expr] = {}
    for node in nodes_in_order(outputs):
        if node.op == "var" and node.value in mapping:
            memo[id(node)] = lift(mapping[node.value])
        elif not node.args:
            memo[id(node)] = node
        else:
            memo[id(node)] = make(node.op, *(memo[id(a)] for a in node.args), value=node.value)
    return [memo[id(o)] for o in outputs]


# math constants used by several modules
PI = math.pi
