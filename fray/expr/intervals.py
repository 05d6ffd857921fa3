"""numba interval interpreter: conservative enclosures of a tape over boxes.

An interval with NaN bounds means "undefined everywhere in the box"; a partly
undefined operation widens its upper bound to +inf, since NaN counts as outside.
Every row of `ops.TABLE` needs a branch in `_interval_op` (the common ops also
have a fast path in `run_intervals`: an inline loop over the op's helper, which costs
~20 ns less per instruction than the same loop through `_op_lanes`: the marcher's calls
often have few lanes, where that set-up is most of an instruction's cost).
"""

import math

import numba
import numpy as np

from .noise import NOISE_BOUND, NOISE_LIPSCHITZ, perlin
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
from .trig import ERR, all_near, sincos, sincos_near

__all__ = ["run_intervals"]

INF = np.inf
NAN = np.nan
TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi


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
def _iadd(al, ah, bl, bh):
    rl = al + bl
    rh = ah + bh
    if rl != rl:  # inf - inf: unbounded, unless an operand is undefined
        rl = -INF if al == al and bl == bl else NAN
    if rh != rh:
        rh = INF if ah == ah and bh == bh else NAN
    return rl, rh


@numba.njit(cache=True, inline="always", error_model="numpy")
def _isub(al, ah, bl, bh):
    rl = al - bh
    rh = ah - bl
    if rl != rl:
        rl = -INF if al == al and bh == bh else NAN
    if rh != rh:
        rh = INF if ah == ah and bl == bl else NAN
    return rl, rh


@numba.njit(cache=True, inline="always", error_model="numpy")
def _iminmax(al, ah, bl, bh, upper):
    """fmax of the two intervals if `upper` (a constant at each call), else fmin."""
    if al != al:  # NaN is ignored, as np.fmin / np.fmax do
        return bl, bh
    if bl != bl:
        return al, ah
    if upper:
        return max(al, bl), max(ah, bh)
    return min(al, bl), min(ah, bh)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _iabs(al, ah):
    if al >= 0.0:
        return al, ah
    if ah <= 0.0:
        return -ah, -al
    if al != al:
        return NAN, NAN
    return 0.0, max(-al, ah)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _idiv(al, ah, bl, bh):
    if al != al or bl != bl:
        return NAN, NAN
    if bl > 0.0 or bh < 0.0:
        return _imul(al, ah, 1.0 / bh, 1.0 / bl)
    return -INF, INF


@numba.njit(cache=True, inline="always", error_model="numpy")
def _cos_extrema(lo, hi, v1, v2, slack):
    """The range of a cosine-shaped function over [lo, hi] (finite, hi - lo < 2 pi) from its
    end point values (each within ERR): widened outward by ERR, to 1 where 2k pi is inside,
    to -1 where (2k + 1) pi is.  The extremum tests look `slack` beyond each end, more than
    the rounding of their divisions and products (and of a caller's shift by pi/2), so
    that a peak is never missed; taking one that is just outside is only wider."""
    rl = max(min(v1, v2) - ERR, -1.0)
    rh = min(max(v1, v2) + ERR, 1.0)
    if np.ceil((lo - slack) / TWO_PI) * TWO_PI <= hi + slack:
        rh = 1.0
    if np.ceil((lo - slack - math.pi) / TWO_PI) * TWO_PI + math.pi <= hi + slack:
        rl = -1.0
    return rl, rh


@numba.njit(cache=True, inline="always", error_model="numpy")
def _isincos_ends(lo, hi, s1, c1, s2, c2):
    """Enclosures of sin and cos over a finite [lo, hi] from the end points' values.  sin
    x = cos(x - pi/2): its extrema are cos's, shifted; its end values are sin's own.  No
    branch: every case is made and the wide ones (>= 2 pi) replace them by selects."""
    slack = (abs(lo) + abs(hi) + 4.0) * 2.0**-50
    rsl, rsh = _cos_extrema(lo - HALF_PI, hi - HALF_PI, s1, s2, slack)
    rcl, rch = _cos_extrema(lo, hi, c1, c2, slack)
    wide = hi - lo >= TWO_PI
    rsl = -1.0 if wide else rsl
    rsh = 1.0 if wide else rsh
    rcl = -1.0 if wide else rcl
    rch = 1.0 if wide else rch
    return rsl, rsh, rcl, rch


@numba.njit(cache=True, inline="always", error_model="numpy")
def _isincos_near(lo, hi):
    """`_isincos` for |lo|, |hi| <= NEAR (the callers check): no call, no branch, so the
    lane loop vectorises."""
    s1, c1 = sincos_near(lo)
    s2, c2 = sincos_near(hi)
    return _isincos_ends(lo, hi, s1, c1, s2, c2)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _isincos(lo, hi):
    """Enclosures (sin lo..hi, cos lo..hi) of any interval: NaN if undefined, [-1, 1] if
    unbounded; equal to `_isincos_near` bit for bit where that applies."""
    if lo != lo:
        return NAN, NAN, NAN, NAN
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return -1.0, 1.0, -1.0, 1.0
    s1, c1 = sincos(lo)
    s2, c2 = sincos(hi)
    return _isincos_ends(lo, hi, s1, c1, s2, c2)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _ipowi(lo, hi, e):
    if lo != lo:
        return NAN, NAN
    if e == 0:
        return 1.0, 1.0
    m = e if e > 0 else -e
    a = powi(lo, m)
    b = powi(hi, m)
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
                rl, rh = _iadd(al, ah, bl, bh)
            elif op == MUL:
                rl, rh = _imul(al, ah, bl, bh)
            elif op == SUB:
                rl, rh = _isub(al, ah, bl, bh)
            elif op == POWI:
                rl, rh = _ipowi(al, ah, int(ci))
            elif op == MIN:
                rl, rh = _iminmax(al, ah, bl, bh, False)
            elif op == MAX:
                rl, rh = _iminmax(al, ah, bl, bh, True)
            elif op == DIV:
                rl, rh = _idiv(al, ah, bl, bh)
            elif op == NEG:
                rl = -ah
                rh = -al
            elif op == ABS:
                rl, rh = _iabs(al, ah)
            elif op == SQRT:
                if al != al or ah < 0.0:
                    rl, rh = NAN, NAN
                else:
                    rl = math.sqrt(max(al, 0.0))
                    # partly undefined: NaN counts as outside (+inf), so the box may
                    # hold an undefined-to-inside boundary that must not be skipped
                    rh = math.sqrt(ah) if al >= 0.0 else INF
            elif op == SIN:
                rl, rh, _, _ = _isincos(al, ah)
            elif op == COS:
                _, _, rl, rh = _isincos(al, ah)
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
                elif cl == 0.0 and ch == 0.0:  # certainly false
                    rl, rh = bl2, bh2
                else:
                    rl = fmin(bl, bl2)
                    rh = fmax(bh, bh2)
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
                rl = sign(al)
                rh = sign(ah)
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
            elif op == NOISE_DX or op == NOISE_DY or op == NOISE_DZ:
                rl, rh = _inoise(al, ah, bl, bh, lo[c, k], hi[c, k], op - NOISE_DX)
            else:  # not an op: "undefined", which tests/expr/test_ops.py catches
                rl, rh = NAN, NAN
    return rl, rh



@numba.njit(cache=True, inline="always", error_model="numpy")
def _op_lanes(op, ci, lo, hi, a, b, c, d, n):
    """`_interval_op` over lanes 0..n-1 into register d.  Called with a constant `op`,
    the op's branch is chosen once per instruction instead of once per lane."""
    for k in range(n):
        rl, rh = _interval_op(op, ci, lo, hi, a, b, c, k)
        lo[d, k] = rl
        hi[d, k] = rh


@numba.njit(cache=True, inline="always", error_model="numpy")
def _sincos_rows(lo, hi, a, ds, dc, n, both, want_cos):
    """`_isincos` of row a: sin into row ds and, if `both`, cos into row dc (else ds gets
    cos if `want_cos`); one loop with no call when every end is within trig.NEAR."""
    # two loops on purpose: a libm call anywhere in a loop keeps LLVM from vectorising it
    if all_near(lo, a, n) and all_near(hi, a, n):
        for k in range(n):
            sl, sh, cl, ch = _isincos_near(lo[a, k], hi[a, k])
            if both:
                lo[dc, k] = cl
                hi[dc, k] = ch
            lo[ds, k] = cl if want_cos else sl
            hi[ds, k] = ch if want_cos else sh
    else:
        for k in range(n):
            sl, sh, cl, ch = _isincos(lo[a, k], hi[a, k])
            if both:
                lo[dc, k] = cl
                hi[dc, k] = ch
            lo[ds, k] = cl if want_cos else sl
            hi[ds, k] = ch if want_cos else sh


# allocates nothing: no reference counting, which cost atomic increfs per instruction
# (the marcher calls it from its `_nrt=False` kernels; docs/architecture.md, round 2)
@numba.njit(cache=True, error_model="numpy", _nrt=False)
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
        elif op == ADD:  # the most common ops, each with its own loop
            for k in range(n):
                rl, rh = _iadd(lo[a, k], hi[a, k], lo[b, k], hi[b, k])
                lo[d, k] = rl
                hi[d, k] = rh
        elif op == SUB:
            for k in range(n):
                rl, rh = _isub(lo[a, k], hi[a, k], lo[b, k], hi[b, k])
                lo[d, k] = rl
                hi[d, k] = rh
        elif op == MAX:
            for k in range(n):
                rl, rh = _iminmax(lo[a, k], hi[a, k], lo[b, k], hi[b, k], True)
                lo[d, k] = rl
                hi[d, k] = rh
        elif op == MIN:
            for k in range(n):
                rl, rh = _iminmax(lo[a, k], hi[a, k], lo[b, k], hi[b, k], False)
                lo[d, k] = rl
                hi[d, k] = rh
        elif op == ABS:
            for k in range(n):
                rl, rh = _iabs(lo[a, k], hi[a, k])
                lo[d, k] = rl
                hi[d, k] = rh
        elif op == SINCOS:  # two outputs: sin into d, cos into b
            # (`compile_tape` never writes an instruction's output over its operand)
            _sincos_rows(lo, hi, a, d, b, n, True, False)
        elif op == SIN or op == COS:
            _sincos_rows(lo, hi, a, d, d, n, False, op == COS)
        elif op == SELECT:
            _op_lanes(SELECT, consts[i], lo, hi, a, b, c, d, n)
        else:
            _op_lanes(op, consts[i], lo, hi, a, b, c, d, n)


