"""Flatten a DAG into a tape: a linear list of (op, dst, a, b, c) over a few registers.

Opcodes and what a node's `value` means come from `ops.TABLE`.

The numba interpreters (`kernels.py`) run any tape, so a new field costs no
compilation.  Registers are reused once a value's last reader has run
(linear-scan allocation), so a 5,000-node field needs only as many registers
as values live at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .node import Expr, const, nodes_in_order
from .ops import OPCODES, OPS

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


def compile_tape(outputs, variables=("x", "y", "z")) -> Tape:
    """Compile expressions (or numbers) over the named variables into a tape."""
    outs = [o if isinstance(o, Expr) else const(o) for o in outputs]
    order = nodes_in_order(outs)
    index = {id(n): i for i, n in enumerate(order)}
    last_use = list(range(len(order)))
    for i, n in enumerate(order):
        for a in n.args:
            last_use[index[id(a)]] = i
    for o in outs:
        last_use[index[id(o)]] = len(order)  # outputs live to the end

    var_index = {v: i for i, v in enumerate(variables)}
    code = np.zeros((len(order), 5), dtype=np.int32)
    consts = np.zeros(len(order), dtype=np.float64)
    reg_of = [0] * len(order)
    free: list[int] = []
    nregs = 0
    for i, n in enumerate(order):
        srcs = [reg_of[index[id(a)]] for a in n.args]
        # free the registers whose last reader is this instruction, then reuse one
        for a in n.args:
            j = index[id(a)]
            if last_use[j] == i:
                last_use[j] = -1  # free once even if read twice
                free.append(reg_of[j])
        if free:
            dst = free.pop()
        else:
            dst = nregs
            nregs += 1
        reg_of[i] = dst
        code[i, 0] = OPCODES[n.op]
        code[i, 1] = dst
        code[i, 2:2 + len(srcs)] = srcs
        param = OPS[n.op].param
        if param == "name":
            if n.value not in var_index:
                raise ValueError(
                    f"the expression uses a variable {n.value!r}, expected only {variables}")
            code[i, 2] = var_index[n.value]
        elif param:  # a literal or an exponent
            consts[i] = n.value
    out_regs = np.array([reg_of[index[id(o)]] for o in outs], dtype=np.int32)
    return Tape(code, consts, max(nregs, 1), out_regs, tuple(variables))
