"""numba interpreters for tapes: point values and interval bounds, chunk by chunk.

Each interpreter runs the tape instruction-major over a chunk of points, so the
cost of decoding an instruction is shared by the whole chunk.  They are
compiled once into the package cache and serve every field of every scene.

Semantics follow `scalar.py` exactly (min/max ignore NaN, comparisons give
1.0/0.0, powi is an integer power).  Intervals are conservative enclosures; an
interval with NaN bounds means "undefined everywhere in the box".
"""

import math

import numba
import numpy as np

from .noise import NOISE_BOUND, NOISE_LIPSCHITZ, perlin, perlin_grad
from .tape import OPCODES, Tape

__all__ = ["CHUNK", "run_points", "run_intervals", "eval_points", "eval_intervals"]

CHUNK = 128

CONST = OPCODES["const"]
VAR = OPCODES["var"]
ADD = OPCODES["add"]
SUB = OPCODES["sub"]
MUL = OPCODES["mul"]
DIV = OPCODES["div"]
NEG = OPCODES["neg"]
ABS = OPCODES["abs"]
SIGN = OPCODES["sign"]
SQRT = OPCODES["sqrt"]
EXP = OPCODES["exp"]
LOG = OPCODES["log"]
SIN = OPCODES["sin"]
COS = OPCODES["cos"]
TAN = OPCODES["tan"]
ATAN2 = OPCODES["atan2"]
POW = OPCODES["pow"]
POWI = OPCODES["powi"]
MIN = OPCODES["min"]
MAX = OPCODES["max"]
FLOOR = OPCODES["floor"]
LT = OPCODES["lt"]
LE = OPCODES["le"]
SELECT = OPCODES["select"]
NOISE = OPCODES["noise"]
NOISE_DX = OPCODES["noise_dx"]
NOISE_DY = OPCODES["noise_dy"]
NOISE_DZ = OPCODES["noise_dz"]

INF = np.inf
NAN = np.nan
TWO_PI = 2.0 * math.pi


@numba.njit(cache=True, inline="always", error_model="numpy")
def _fmin(a, b):
    if a != a:
        return b
    if b != b:
        return a
    return a if a < b else b


@numba.njit(cache=True, inline="always", error_model="numpy")
def _fmax(a, b):
    if a != a:
        return b
    if b != b:
        return a
    return a if a > b else b


@numba.njit(cache=True, inline="always", error_model="numpy")
def _powi(x, n):
    # exact repeated squaring, as NumPy does for integer exponents
    m = n if n >= 0 else -n
    r = 1.0
    p = x
    while m > 0:
        if m & 1:
            r *= p
        p *= p
        m >>= 1
    return r if n >= 0 else 1.0 / r


@numba.njit(cache=True, inline="always", error_model="numpy")
def _sign(x):
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return x  # 0 or NaN


@numba.njit(cache=True, error_model="numpy")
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
                    regs[d, k] = _powi(regs[a, k], e)
        elif op == MIN:
            for k in range(n):
                regs[d, k] = _fmin(regs[a, k], regs[b, k])
        elif op == MAX:
            for k in range(n):
                regs[d, k] = _fmax(regs[a, k], regs[b, k])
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
        elif op == SIN:
            for k in range(n):
                regs[d, k] = math.sin(regs[a, k])
        elif op == COS:
            for k in range(n):
                regs[d, k] = math.cos(regs[a, k])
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
                regs[d, k] = _sign(regs[a, k])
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
                    regs[d, k] = INF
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


# -- interval arithmetic ---------------------------------------------------------


@numba.njit(cache=True, inline="always", error_model="numpy")
def _imul(al, ah, bl, bh):
    if al != al or bl != bl:
        return NAN, NAN
    p1 = al * bl
    p2 = al * bh
    p3 = ah * bl
    p4 = ah * bh
    if p1 != p1 or p2 != p2 or p3 != p3 or p4 != p4:  # 0 * inf
        return -INF, INF
    return min(min(p1, p2), min(p3, p4)), max(max(p1, p2), max(p3, p4))


@numba.njit(cache=True, inline="always", error_model="numpy")
def _idiv(al, ah, bl, bh):
    if al != al or bl != bl:
        return NAN, NAN
    if bl > 0.0 or bh < 0.0:
        return _imul(al, ah, 1.0 / bh, 1.0 / bl)
    return -INF, INF


@numba.njit(cache=True, inline="always", error_model="numpy")
def _icos(lo, hi):
    if lo != lo:
        return NAN, NAN
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi - lo >= TWO_PI:
        return -1.0, 1.0
    c1 = math.cos(lo)
    c2 = math.cos(hi)
    rl = min(c1, c2)
    rh = max(c1, c2)
    # a maximum at 2k*pi, a minimum at (2k+1)*pi inside [lo, hi]?
    k = np.ceil(lo / TWO_PI)
    if k * TWO_PI <= hi:
        rh = 1.0
    k = np.ceil((lo - math.pi) / TWO_PI)
    if k * TWO_PI + math.pi <= hi:
        rl = -1.0
    return rl, rh


@numba.njit(cache=True, inline="always", error_model="numpy")
def _ipowi(lo, hi, e):
    if lo != lo:
        return NAN, NAN
    if e == 0:
        return 1.0, 1.0
    m = e if e > 0 else -e
    a = _powi(lo, m)
    b = _powi(hi, m)
    if m % 2 == 1 or lo >= 0.0:
        pl, ph = a, b
    elif hi <= 0.0:
        pl, ph = b, a
    else:
        pl, ph = 0.0, max(a, b)
    if e > 0:
        return pl, ph
    return _idiv(1.0, 1.0, pl, ph)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _ilog(lo, hi):
    if lo != lo or hi < 0.0:
        return NAN, NAN
    rl = math.log(lo) if lo > 0.0 else -INF
    rh = math.log(hi) if hi > 0.0 else -INF
    if lo < 0.0:  # partly undefined: see SQRT
        rh = INF
    return rl, rh


@numba.njit(cache=True, inline="always", error_model="numpy")
def _iexp(lo, hi):
    return math.exp(lo), math.exp(hi)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _ipow(al, ah, bl, bh):
    if al != al or bl != bl:
        return NAN, NAN
    if bl == bh and bl == np.floor(bl) and abs(bl) <= 1024:
        return _ipowi(al, ah, int(bl))
    # non-integer exponent: defined only for a >= 0, as exp(b log a)
    if ah < 0.0:
        return NAN, NAN
    ll, lh = _ilog(max(al, 0.0), ah)
    ml, mh = _imul(ll, lh, bl, bh)
    rl, rh = _iexp(ml, mh)
    if al < 0.0:  # partly undefined: see SQRT
        rh = INF
    return rl, rh


@numba.njit(cache=True, inline="always", error_model="numpy")
def _iatan2(yl, yh, xl, xh):
    if yl != yl or xl != xl:
        return NAN, NAN
    if xh < 0.0 and yl <= 0.0 <= yh:  # straddles the branch cut
        return -math.pi, math.pi
    if xl <= 0.0 <= xh and yl <= 0.0 <= yh:  # contains the origin
        return -math.pi, math.pi
    a1 = math.atan2(yl, xl)
    a2 = math.atan2(yl, xh)
    a3 = math.atan2(yh, xl)
    a4 = math.atan2(yh, xh)
    return min(min(a1, a2), min(a3, a4)), max(max(a1, a2), max(a3, a4))


@numba.njit(cache=True, inline="always", error_model="numpy")
def _inoise(xl, xh, yl, yh, zl, zh, grad_axis):
    if xl != xl or yl != yl or zl != zl:
        return NAN, NAN
    rx = 0.5 * (xh - xl)
    ry = 0.5 * (yh - yl)
    rz = 0.5 * (zh - zl)
    r = math.sqrt(rx * rx + ry * ry + rz * rz)
    if grad_axis < 0:
        bound = NOISE_BOUND
        if not math.isfinite(r) or r * NOISE_LIPSCHITZ >= 2.0 * bound:
            return -bound, bound
        v = perlin(xl + rx, yl + ry, zl + rz)
        return max(v - NOISE_LIPSCHITZ * r, -bound), min(v + NOISE_LIPSCHITZ * r, bound)
    # the gradient of noise is bounded by its Lipschitz constant
    return -NOISE_LIPSCHITZ, NOISE_LIPSCHITZ


@numba.njit(cache=True, inline="always", error_model="numpy")
def _interval_op(op, ci, lo, hi, a, b, c, k):
    """Enclosure of one instruction's result at lane k (the less common ops)."""
    if True:
        if True:
            al = lo[a, k]
            ah = hi[a, k]
            bl = lo[b, k]
            bh = hi[b, k]
            if op == ADD:
                rl = al + bl
                rh = ah + bh
                if rl != rl:
                    rl = -INF if al == al and bl == bl else NAN
                if rh != rh:
                    rh = INF if ah == ah and bh == bh else NAN
            elif op == MUL:
                rl, rh = _imul(al, ah, bl, bh)
            elif op == SUB:
                rl = al - bh
                rh = ah - bl
                if rl != rl:
                    rl = -INF if al == al and bh == bh else NAN
                if rh != rh:
                    rh = INF if ah == ah and bl == bl else NAN
            elif op == POWI:
                rl, rh = _ipowi(al, ah, int(ci))
            elif op == MIN:
                if al != al:
                    rl, rh = bl, bh
                elif bl != bl:
                    rl, rh = al, ah
                else:
                    rl = min(al, bl)
                    rh = min(ah, bh)
            elif op == MAX:
                if al != al:
                    rl, rh = bl, bh
                elif bl != bl:
                    rl, rh = al, ah
                else:
                    rl = max(al, bl)
                    rh = max(ah, bh)
            elif op == DIV:
                rl, rh = _idiv(al, ah, bl, bh)
            elif op == NEG:
                rl = -ah
                rh = -al
            elif op == ABS:
                if al >= 0.0:
                    rl, rh = al, ah
                elif ah <= 0.0:
                    rl, rh = -ah, -al
                elif al != al:
                    rl, rh = NAN, NAN
                else:
                    rl, rh = 0.0, max(-al, ah)
            elif op == SQRT:
                if al != al or ah < 0.0:
                    rl, rh = NAN, NAN
                else:
                    rl = math.sqrt(max(al, 0.0))
                    # partly undefined: NaN counts as outside (+inf), so the box may
                    # hold an undefined-to-inside boundary that must not be skipped
                    rh = math.sqrt(ah) if al >= 0.0 else INF
            elif op == SIN:
                rl, rh = _icos(al - 0.5 * math.pi, ah - 0.5 * math.pi)
            elif op == COS:
                rl, rh = _icos(al, ah)
            elif op == EXP:
                rl, rh = _iexp(al, ah)
            elif op == LOG:
                rl, rh = _ilog(al, ah)
            elif op == SELECT:
                cl = al
                ch = ah
                bl2 = lo[c, k]
                bh2 = hi[c, k]
                if cl != cl:
                    rl, rh = NAN, NAN
                elif cl > 0.0 or ch < 0.0:  # condition certainly true (non-zero)
                    rl, rh = bl, bh
                elif ch == 0.0:  # certainly false
                    rl, rh = bl2, bh2
                else:
                    rl = _fmin(bl, bl2)
                    rh = _fmax(bh, bh2)
            elif op == LT:
                if al != al or bl != bl:
                    rl, rh = 0.0, 1.0
                elif ah < bl:
                    rl, rh = 1.0, 1.0
                elif al >= bh:
                    rl, rh = 0.0, 0.0
                else:
                    rl, rh = 0.0, 1.0
            elif op == LE:
                if al != al or bl != bl:
                    rl, rh = 0.0, 1.0
                elif ah <= bl:
                    rl, rh = 1.0, 1.0
                elif al > bh:
                    rl, rh = 0.0, 0.0
                else:
                    rl, rh = 0.0, 1.0
            elif op == SIGN:
                rl = _sign(al)
                rh = _sign(ah)
            elif op == FLOOR:
                rl = np.floor(al) if math.isfinite(al) else al
                rh = np.floor(ah) if math.isfinite(ah) else ah
            elif op == TAN:
                if al != al:
                    rl, rh = NAN, NAN
                elif not (math.isfinite(al) and math.isfinite(ah)) or ah - al >= math.pi:
                    rl, rh = -INF, INF
                else:
                    # a pole at pi/2 + j*pi inside [al, ah]?
                    j = np.ceil((al - 0.5 * math.pi) / math.pi)
                    if j * math.pi + 0.5 * math.pi <= ah:
                        rl, rh = -INF, INF
                    else:
                        rl = math.tan(al)
                        rh = math.tan(ah)
            elif op == ATAN2:
                rl, rh = _iatan2(al, ah, bl, bh)
            elif op == POW:
                rl, rh = _ipow(al, ah, bl, bh)
            elif op == NOISE:
                rl, rh = _inoise(al, ah, bl, bh, lo[c, k], hi[c, k], -1)
            else:  # NOISE_DX, NOISE_DY, NOISE_DZ
                rl, rh = _inoise(al, ah, bl, bh, lo[c, k], hi[c, k], op - NOISE_DX)
    return rl, rh



@numba.njit(cache=True, error_model="numpy")
def run_intervals(code, consts, lo, hi, inlo, inhi, n):
    """Evaluate enclosures of the tape over `n` boxes `[inlo[:, k], inhi[:, k]]`."""
    for i in range(code.shape[0]):
        op = code[i, 0]
        d = code[i, 1]
        a = code[i, 2]
        b = code[i, 3]
        c = code[i, 4]
        if op == VAR:
            for k in range(n):
                lo[d, k] = inlo[a, k]
                hi[d, k] = inhi[a, k]
        elif op == CONST:
            v = consts[i]
            for k in range(n):
                lo[d, k] = v
                hi[d, k] = v
        elif op == MUL:
            for k in range(n):
                rl, rh = _imul(lo[a, k], hi[a, k], lo[b, k], hi[b, k])
                lo[d, k] = rl
                hi[d, k] = rh
        elif op == POWI and consts[i] == 2.0:
            for k in range(n):
                al = lo[a, k]
                ah = hi[a, k]
                if al >= 0.0:
                    rl, rh = al * al, ah * ah
                elif ah <= 0.0:
                    rl, rh = ah * ah, al * al
                else:
                    rl, rh = 0.0, max(al * al, ah * ah)
                lo[d, k] = rl
                hi[d, k] = rh
        elif op == NEG:
            for k in range(n):
                rl = -hi[a, k]
                hi[d, k] = -lo[a, k]
                lo[d, k] = rl
        else:
            ci = consts[i]
            for k in range(n):
                rl, rh = _interval_op(op, ci, lo, hi, a, b, c, k)
                lo[d, k] = rl
                hi[d, k] = rh


# -- batch drivers (used for bounds, normals and tests; the tracer fuses its own) --------


@numba.njit(cache=True, parallel=True, error_model="numpy")
def _eval_points_batch(code, consts, nregs, outs, inp, out):
    nvars = inp.shape[0]
    npts = inp.shape[1]
    nchunks = (npts + CHUNK - 1) // CHUNK
    for ci in numba.prange(nchunks):
        s = ci * CHUNK
        n = min(CHUNK, npts - s)
        regs = np.empty((nregs, CHUNK))
        buf = np.empty((max(nvars, 1), CHUNK))
        for v in range(nvars):
            for k in range(n):
                buf[v, k] = inp[v, s + k]
        run_points(code, consts, regs, buf, n)
        for j in range(outs.shape[0]):
            for k in range(n):
                out[j, s + k] = regs[outs[j], k]


@numba.njit(cache=True, parallel=True, error_model="numpy")
def _eval_intervals_batch(code, consts, nregs, outs, inlo, inhi, outlo, outhi):
    nvars = inlo.shape[0]
    npts = inlo.shape[1]
    nchunks = (npts + CHUNK - 1) // CHUNK
    for ci in numba.prange(nchunks):
        s = ci * CHUNK
        n = min(CHUNK, npts - s)
        lo = np.zeros((nregs, CHUNK))
        hi = np.zeros((nregs, CHUNK))
        blo = np.empty((max(nvars, 1), CHUNK))
        bhi = np.empty((max(nvars, 1), CHUNK))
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


def eval_points(tape: Tape, values) -> np.ndarray:
    """Values of the tape's outputs at points: `values` is (nvars, n); returns (nouts, n)."""
    inp = _inputs(tape, values)
    out = np.empty((len(tape.outs), inp.shape[1]))
    _eval_points_batch(tape.code, tape.consts, tape.nregs, tape.outs, inp, out)
    return out


def eval_intervals(tape: Tape, lo, hi):
    """Enclosures of the outputs over boxes: `lo`, `hi` are (nvars, n); returns (lo, hi)."""
    ilo, ihi = _inputs(tape, lo), _inputs(tape, hi)
    olo = np.empty((len(tape.outs), ilo.shape[1]))
    ohi = np.empty_like(olo)
    _eval_intervals_batch(tape.code, tape.consts, tape.nregs, tape.outs, ilo, ihi, olo, ohi)
    return olo, ohi
