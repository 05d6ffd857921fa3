"""Flatten a DAG into a tape: a linear list of (op, dst, a, b, c) over a few registers.

Opcodes and what a node's `value` means come from `ops.TABLE`.

The numba interpreters (`kernels.py`) run any tape, so a new field costs no
compilation.  Registers are reused once a value's last reader has run
(linear-scan allocation), so a 5,000-node field needs only as many registers
as values live at once; but never as the output of that reader itself.  An
instruction that wrote over one of its own operands (d == a) made LLVM's runtime
overlap check send the interpreters' lane loop down its scalar path: with
distinct registers the same tapes run ~2x faster (`bench/tape_speed.py`).
A sin and a cos of one argument share one SINCOS instruction (two outputs).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .node import Expr, const, nodes_in_order
from .ops import OPCODES, OPS, TAPE_ONLY

__all__ = ["Tape", "OPCODES", "compile_tape"]


@dataclass(frozen=True, eq=False)
class Tape:
    """A compiled expression list.  `code[i] = (op, dst, a, b, c)`; `consts[i]` its literal."""

    code: np.ndarray  # (n, 5) int32
    consts: np.ndarray  # (n,) float64
    nregs: int
    outs: np.ndarray  # (k,) int32 registers holding the outputs
    variables: tuple[str, ...]

    @property
    def size(self) -> int:
        return len(self.code)


def _sincos_pairs(order, index) -> dict[int, int]:
    """{position of the later node: position of the earlier} for each sin and cos of one
    argument: the pair becomes one SINCOS instruction at the earlier one's place (one
    range reduction, and LLVM turns its sin and cos into one libm `sincos`)."""
    first: dict[tuple[str, int], int] = {}
    pairs: dict[int, int] = {}
    for i, n in enumerate(order):
        if n.op in ("sin", "cos"):
            arg = index[id(n.args[0])]
            other = first.pop(("cos" if n.op == "sin" else "sin", arg), None)
            if other is not None:  # popped: each node joins at most one pair
                pairs[i] = other
            else:
                first.setdefault((n.op, arg), i)
    return pairs


def compile_tape(outputs, variables=("x", "y", "z")) -> Tape:
    """Compile expressions (or numbers) over the named variables into a tape."""
    outs = [o if isinstance(o, Expr) else const(o) for o in outputs]
    order = nodes_in_order(outs)
    index = {id(n): i for i, n in enumerate(order)}
    fused = _sincos_pairs(order, index)
    partner = {j: i for i, j in fused.items()}  # earlier -> later
    last_use = list(range(len(order)))
    for i, n in enumerate(order):
        for a in n.args:  # a fused node reads its argument at its partner's place
            last_use[index[id(a)]] = max(last_use[index[id(a)]], fused.get(i, i))
    for o in outs:
        last_use[index[id(o)]] = len(order)  # outputs live to the end

    var_index = {v: i for i, v in enumerate(variables)}
    code = np.zeros((len(order) - len(fused), 5), dtype=np.int32)
    consts = np.zeros(len(code), dtype=np.float64)
    reg_of = [0] * len(order)
    free: list[int] = []
    nregs = 0

    def new_register():
        nonlocal nregs
        if free:
            return free.pop()
        nregs += 1
        return nregs - 1

    row = 0
    for i, n in enumerate(order):
        if i in fused:  # made with its partner
            continue
        srcs = [reg_of[index[id(a)]] for a in n.args]
        reg_of[i] = new_register()  # before freeing the operands: never one of them
        dying = []  # the registers whose last reader is this instruction
        for a in n.args:
            j = index[id(a)]
            if last_use[j] == i:
                last_use[j] = -1  # free once even if read twice
                dying.append(reg_of[j])
        code[row, 0] = OPCODES[n.op]
        code[row, 1] = reg_of[i]
        code[row, 2:2 + len(srcs)] = srcs
        if i in partner:  # (SINCOS, sin's register, a, cos's register, 0)
            j = partner[i]
            reg_of[j] = new_register()
            sin_reg, cos_reg = (reg_of[i], reg_of[j]) if n.op == "sin" else (reg_of[j], reg_of[i])
            code[row] = (TAPE_ONLY["sincos"], sin_reg, srcs[0], cos_reg, 0)
        free.extend(dying)  # free for later instructions (after a SINCOS's second output)
        param = OPS[n.op].param
        if param == "name":
            if n.value not in var_index:
                raise ValueError(
                    f"the expression uses a variable {n.value!r}, expected only {variables}")
            code[row, 2] = var_index[n.value]
        elif param:  # a literal or an exponent
            consts[row] = n.value
        row += 1
    out_regs = np.array([reg_of[index[id(o)]] for o in outs], dtype=np.int32)
    return Tape(code, consts, max(nregs, 1), out_regs, tuple(variables))
