"""numba interpreters for tapes: point values and interval bounds, chunk by chunk.

Each interpreter runs the tape instruction-major over a chunk of points, so the
cost of decoding an instruction is shared by the whole chunk.  They are
compiled once into the package cache and serve every field of every scene.

Semantics follow the `numpy` column of `ops.TABLE` exactly (min/max ignore NaN,
comparisons give 1.0/0.0, powi is an integer power); every row of the table needs
a branch in `run_points`.  Intervals are conservative enclosures; an
interval with NaN bounds means "undefined everywhere in the box".
"""

import math

import numba
import numpy as np

from .intervals import run_intervals
from .noise import perlin, perlin_grad
from .opcodes import (  # numeric op codes, frozen into the kernels
    ABS,
    ADD,
    ATAN2,
    CONST,
    COS,
    DIV,
    EXP,
    FLOOR,
    LE,
    LOG,
    LT,
    MAX,
    MIN,
    MUL,
    NEG,
    NOISE,
    NOISE_DX,
    NOISE_DY,
    NOISE_DZ,
    POW,
    POWI,
    SELECT,
    SIGN,
    SIN,
    SINCOS,
    SQRT,
    SUB,
    TAN,
    VAR,
)
from .scalarmath import fmax, fmin, powi, sign
from .tape import Tape
from .trig import all_near, sincos, sincos_near

__all__ = ["CHUNK", "run_points", "run_intervals", "eval_points", "eval_intervals"]

CHUNK = 128


INF = np.inf
NAN = np.nan


@numba.njit(cache=True, inline="always", error_model="numpy")
def _sincos_rows(regs, a, ds, dc, n, both, want_cos):
    """sin of row a into row ds and, if `both`, cos into row dc (else ds gets cos if
    `want_cos`): one loop with no call when every lane is within trig.NEAR."""
    # two loops on purpose: a libm call anywhere in a loop keeps LLVM from vectorising it
    if all_near(regs, a, n):
        for k in range(n):
            s, c = sincos_near(regs[a, k])
            if both:
                regs[dc, k] = c
            regs[ds, k] = c if want_cos else s
    else:
        for k in range(n):
            s, c = sincos(regs[a, k])
            if both:
                regs[dc, k] = c
            regs[ds, k] = c if want_cos else s


# allocates nothing: no reference counting, which cost atomic increfs per instruction
# (the marcher calls it from its `_nrt=False` kernels; docs/architecture.md, round 2)
@numba.njit(cache=True, error_model="numpy", _nrt=False)
def run_points(code, consts, regs, inp, n):
    """Evaluate the tape on `n` points: inputs `inp[var, k]`, values left in `regs`."""
    for i in range(code.shape[0]):
        op = code[i, 0]
        d = code[i, 1]
        a = code[i, 2]
        b = code[i, 3]
        c = code[i, 4]
        if op == ADD:
            for k in range(n):
                regs[d, k] = regs[a, k] + regs[b, k]
        elif op == MUL:
            for k in range(n):
                regs[d, k] = regs[a, k] * regs[b, k]
        elif op == SUB:
            for k in range(n):
                regs[d, k] = regs[a, k] - regs[b, k]
        elif op == VAR:
            for k in range(n):
                regs[d, k] = inp[a, k]
        elif op == CONST:
            v = consts[i]
            for k in range(n):
                regs[d, k] = v
        elif op == POWI:
            e = int(consts[i])
            if e == 2:
                for k in range(n):
                    regs[d, k] = regs[a, k] * regs[a, k]
            else:
                for k in range(n):
                    regs[d, k] = powi(regs[a, k], e)
        elif op == MIN:
            for k in range(n):
                regs[d, k] = fmin(regs[a, k], regs[b, k])
        elif op == MAX:
            for k in range(n):
                regs[d, k] = fmax(regs[a, k], regs[b, k])
        elif op == DIV:
            for k in range(n):
                regs[d, k] = regs[a, k] / regs[b, k]
        elif op == NEG:
            for k in range(n):
                regs[d, k] = -regs[a, k]
        elif op == ABS:
            for k in range(n):
                regs[d, k] = abs(regs[a, k])
        elif op == SQRT:
            for k in range(n):
                x = regs[a, k]
                regs[d, k] = math.sqrt(x) if x >= 0.0 else NAN
        elif op == SINCOS:  # two outputs: sin into d, cos into b
            # (`compile_tape` never writes an instruction's output over its operand)
            _sincos_rows(regs, a, d, b, n, True, False)
        elif op == SIN or op == COS:
            _sincos_rows(regs, a, d, d, n, False, op == COS)
        elif op == EXP:
            for k in range(n):
                regs[d, k] = math.exp(regs[a, k])
        elif op == LOG:
            for k in range(n):
                x = regs[a, k]
                if x > 0.0:
                    regs[d, k] = math.log(x)
                elif x == 0.0:
                    regs[d, k] = -INF
                else:
                    regs[d, k] = NAN
        elif op == SELECT:
            for k in range(n):
                regs[d, k] = regs[b, k] if regs[a, k] != 0.0 else regs[c, k]
        elif op == LT:
            for k in range(n):
                regs[d, k] = 1.0 if regs[a, k] < regs[b, k] else 0.0
        elif op == LE:
            for k in range(n):
                regs[d, k] = 1.0 if regs[a, k] <= regs[b, k] else 0.0
        elif op == SIGN:
            for k in range(n):
                regs[d, k] = sign(regs[a, k])
        elif op == FLOOR:
            for k in range(n):
                regs[d, k] = np.floor(regs[a, k]) if math.isfinite(regs[a, k]) else regs[a, k]
        elif op == TAN:
            for k in range(n):
                regs[d, k] = math.tan(regs[a, k])
        elif op == ATAN2:
            for k in range(n):
                regs[d, k] = math.atan2(regs[a, k], regs[b, k])
        elif op == POW:
            for k in range(n):
                x = regs[a, k]
                y = regs[b, k]
                if x < 0.0 and y != np.floor(y):
                    regs[d, k] = NAN
                elif x == 0.0 and y < 0.0:
                    # as NumPy: -0.0 to an odd negative integer is -inf
                    odd = y == np.floor(y) and y % 2.0 == 1.0
                    regs[d, k] = -INF if odd and math.copysign(1.0, x) < 0.0 else INF
                else:
                    regs[d, k] = x**y
        elif op == NOISE:
            for k in range(n):
                regs[d, k] = perlin(regs[a, k], regs[b, k], regs[c, k])
        elif op == NOISE_DX or op == NOISE_DY or op == NOISE_DZ:
            axis = op - NOISE_DX
            for k in range(n):
                g = perlin_grad(regs[a, k], regs[b, k], regs[c, k])
                regs[d, k] = g[axis]


# -- batch drivers (used for bounds, normals and tests; the tracer fuses its own) --------


# The batch kernels take their registers from the caller, one block per thread (thread w
# evaluates chunks w, w + nw, ...): a cached kernel that allocates makes its load import
# numba's array modules (~17 ms of an implicit render's start-up, notes of startup5).
@numba.njit(cache=True, parallel=True, error_model="numpy")
def _eval_points_batch(code, consts, outs, inp, out, regs_all, buf_all):
    nvars = inp.shape[0]
    npts = inp.shape[1]
    nw = regs_all.shape[0]
    nchunks = (npts + CHUNK - 1) // CHUNK
    for w in numba.prange(nw):
        regs = regs_all[w]
        buf = buf_all[w]
        for ci in range(w, nchunks, nw):
            s = ci * CHUNK
            n = min(CHUNK, npts - s)
            for v in range(nvars):
                for k in range(n):
                    buf[v, k] = inp[v, s + k]
            run_points(code, consts, regs, buf, n)
            for j in range(outs.shape[0]):
                for k in range(n):
                    out[j, s + k] = regs[outs[j], k]


@numba.njit(cache=True, parallel=True, error_model="numpy")
def _eval_intervals_batch(code, consts, outs, inlo, inhi, outlo, outhi, regs_all, buf_all):
    nvars = inlo.shape[0]
    npts = inlo.shape[1]
    nw = regs_all.shape[0]
    nchunks = (npts + CHUNK - 1) // CHUNK
    for w in numba.prange(nw):
        lo = regs_all[w, 0]
        hi = regs_all[w, 1]
        blo = buf_all[w, 0]
        bhi = buf_all[w, 1]
        for ci in range(w, nchunks, nw):
            s = ci * CHUNK
            n = min(CHUNK, npts - s)
            for v in range(nvars):
                for k in range(n):
                    blo[v, k] = inlo[v, s + k]
                    bhi[v, k] = inhi[v, s + k]
            run_intervals(code, consts, lo, hi, blo, bhi, n)
            for j in range(outs.shape[0]):
                for k in range(n):
                    outlo[j, s + k] = lo[outs[j], k]
                    outhi[j, s + k] = hi[outs[j], k]


def _inputs(tape: Tape, values) -> np.ndarray:
    arr = np.ascontiguousarray(np.asarray(values, dtype=np.float64))
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.shape[0] != len(tape.variables):
        raise ValueError(f"expected {len(tape.variables)} input rows, got {arr.shape[0]}")
    return arr


def _threads(npts):
    """Register blocks for a batch of npts: one per thread, no more than chunks."""
    return max(1, min(numba.get_num_threads(), -(-npts // CHUNK)))


def eval_points(tape: Tape, values) -> np.ndarray:
    """Values of the tape's outputs at points: `values` is (nvars, n); returns (nouts, n)."""
    inp = _inputs(tape, values)
    out = np.empty((len(tape.outs), inp.shape[1]))
    nw = _threads(inp.shape[1])
    _eval_points_batch(tape.code, tape.consts, tape.outs, inp, out,
                       np.zeros((nw, tape.nregs, CHUNK)),
                       np.zeros((nw, max(inp.shape[0], 1), CHUNK)))
    return out


def eval_intervals(tape: Tape, lo, hi):
    """Enclosures of the outputs over boxes: `lo`, `hi` are (nvars, n); returns (lo, hi)."""
    ilo, ihi = _inputs(tape, lo), _inputs(tape, hi)
    olo = np.empty((len(tape.outs), ilo.shape[1]))
    ohi = np.empty_like(olo)
    nw = _threads(ilo.shape[1])
    _eval_intervals_batch(tape.code, tape.consts, tape.outs, ilo, ihi, olo, ohi,
                          np.zeros((nw, 2, tape.nregs, CHUNK)),
                          np.zeros((nw, 2, max(ilo.shape[0], 1), CHUNK)))
    return olo, ohi
