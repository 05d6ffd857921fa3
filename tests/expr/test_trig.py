"""fray.expr.trig: its constants re-derived, its error bound ERR held to long-double references.

The interpreters' sin and cos (points and interval ends) are `trig.sincos`; the interval
enclosures widen by ERR, so ERR must bound the error against the true sin and cos for
every argument: Cody-Waite range up to NEAR, libm above it, near multiples of pi/2, tiny
and subnormal arguments.  The references are numpy's long double (x87, 64-bit mantissa:
glibc's sinl / cosl, themselves within ~1e-19).
"""

import math
from decimal import Decimal, getcontext
from fractions import Fraction

import numpy as np
import pytest

import fray
from fray.expr import trig
from fray.expr.kernels import eval_intervals, eval_points, run_intervals, run_points
from fray.expr.tape import compile_tape
from fray.expr.trace import X

pytestmark = pytest.mark.skipif(np.finfo(np.longdouble).nmant < 63,
                                reason="needs an 80-bit long double for the references")
LD = np.longdouble


def _pi(digits=60):
    """pi by Machin's formula in decimal: independent of any float constant."""
    getcontext().prec = digits + 10

    def atan_inv(n):
        x = Decimal(1) / n
        total, term, k = x, x, 1
        while abs(term) > Decimal(10) ** -(digits + 5):
            term = -term * x * x
            k += 2
            total += term / k
        return total
    return Fraction(4 * (4 * atan_inv(5) - atan_inv(239)))


def _round_bits(v, bits):
    scale = Fraction(2) ** (bits - 1 - math.floor(math.log2(abs(float(v)))))
    return Fraction(round(v * scale)) / scale


def _chebyshev_fit(g, deg=5, r_max=0.7854):
    """The polynomial in z = r**2 through long-double g at Chebyshev nodes of [0, r_max**2],
    solved exactly in rationals, rounded to float64."""
    n = deg + 1
    z = [Fraction(0.5 * (1 - math.cos(math.pi * (i + 0.5) / n))) * Fraction(r_max) ** 2
         for i in range(n)]
    y = [Fraction(*g(LD(zi.numerator) / LD(zi.denominator)).as_integer_ratio()) for zi in z]
    rows = [[zi**j for j in range(n)] + [yi] for zi, yi in zip(z, y, strict=True)]
    for c in range(n):  # Gauss-Jordan, exact
        p = max(range(c, n), key=lambda i: abs(rows[i][c]))
        rows[c], rows[p] = rows[p], rows[c]
        for i in range(n):
            if i != c:
                f = rows[i][c] / rows[c][c]
                rows[i] = [a - f * b for a, b in zip(rows[i], rows[c], strict=True)]
    return tuple(float(rows[i][n] / rows[i][i]) for i in range(n))


def test_constants_are_rederived():
    half_pi = _pi() / 2
    p1 = _round_bits(half_pi, 30)
    p2 = _round_bits(half_pi - p1, 30)
    p3 = _round_bits(half_pi - p1 - p2, 53)
    assert (trig._P1, trig._P2, trig._P3) == (float(p1), float(p2), float(p3))
    # k * P1 and k * P2 exact for |k| < 2**23: 30 significant bits each
    for p in (p1, p2):
        assert (p * 2 ** (29 - math.floor(math.log2(abs(float(p)))))).denominator == 1
    assert abs(float(half_pi - p1 - p2 - p3)) < 1e-35
    assert trig.NEAR * 2 / math.pi + 1 < 2**23
    assert trig._TWO_OVER_PI == float(2 / _pi())

    def g_sin(z):
        r = np.sqrt(z)
        return (np.sin(r) - r) / (r * z)

    def g_cos(z):
        return (np.cos(np.sqrt(z)) - 1 + z / 2) / (z * z)
    assert trig._S == _chebyshev_fit(g_sin)
    assert trig._C == _chebyshev_fit(g_cos)


def _arguments(seed=7):
    rng = np.random.default_rng(seed)
    near_k = np.round(rng.uniform(-2.0**22 / 1.6, 2.0**22 / 1.6, 60000))
    ulps = rng.integers(-40, 41, 60000).astype(float)
    kpi = near_k * (np.pi / 2)
    kpi = kpi + ulps * np.spacing(kpi)  # a few ulps either side of k pi / 2
    small_k = np.arange(-2000, 2001) * (np.pi / 2)
    near_quarter = np.arange(-400, 401) * (np.pi / 4)  # the quadrant boundaries of k
    return np.concatenate([
        rng.uniform(-10.0, 10.0, 100000), rng.uniform(-trig.NEAR, trig.NEAR, 100000),
        kpi, small_k, np.nextafter(small_k, np.inf), np.nextafter(small_k, -np.inf),
        near_quarter, np.nextafter(near_quarter, np.inf), np.nextafter(near_quarter, -np.inf),
        rng.choice([-1.0, 1.0], 20000) * 10.0 ** rng.uniform(-320.0, 0.0, 20000),
        rng.choice([-1.0, 1.0], 20000) * 10.0 ** rng.uniform(6.6, 300.0, 20000),  # libm
        [trig.NEAR, -trig.NEAR, np.nextafter(trig.NEAR, np.inf), 5e-324, 0.0, -0.0, 1e300]])


def test_points_are_within_err_of_the_truth():
    x = _arguments()
    tapes = compile_tape([fray.sin(X)]), compile_tape([fray.cos(X)])
    for tape, f in zip(tapes, (np.sin, np.cos), strict=True):
        got = eval_points(tape, np.stack([x] * 3))[0]
        err = np.abs(got - f(x.astype(LD))).astype(float)
        assert err.max() <= trig.ERR
        # the bound's margin: measured ~2.1e-16 within NEAR, libm ~0.6e-16 above
        assert err[np.abs(x) <= trig.NEAR].max() <= 0.55 * trig.ERR
    sin = eval_points(tapes[0], np.array([[0.0, -0.0, np.inf, -np.inf, np.nan]] * 3))[0]
    assert math.copysign(1.0, sin[1]) == -1.0 and sin[0] == 0.0 and np.isnan(sin[2:]).all()


def test_fast_and_libm_paths_agree_bit_for_bit():
    # one lane above NEAR sends the whole chunk through `sincos` (a branch per lane):
    # the other lanes must come out exactly as the vectorised loop gives them
    x = np.random.default_rng(3).uniform(-100.0, 100.0, 64)
    tape = compile_tape([fray.sin(X), fray.cos(X)])
    out = {}
    for name, last in (("near", 1.0), ("far", 1e12)):
        xs = np.concatenate([x, [last]])
        inp = np.stack([xs] * 3)
        regs = np.zeros((tape.nregs, len(xs)))
        run_points(tape.code, tape.consts, regs, inp, len(xs))
        lo = np.zeros_like(regs)
        hi = np.zeros_like(regs)
        run_intervals(tape.code, tape.consts, lo, hi, inp, inp + 0.01, len(xs))
        out[name] = np.concatenate([regs[tape.outs, :64], lo[tape.outs, :64],
                                    hi[tape.outs, :64]])
    np.testing.assert_array_equal(out["near"], out["far"])


def test_enclosures_keep_exact_extrema_and_hold_the_points():
    tape_s, tape_c = compile_tape([fray.sin(X)]), compile_tape([fray.cos(X)])
    k = np.arange(-50, 51, dtype=float)
    for tape, peak, f in ((tape_s, np.pi / 2, np.sin), (tape_c, 0.0, np.cos)):
        for sign, off in ((1.0, 0.0), (-1.0, np.pi)):  # maxima, then minima
            c = peak + off + 2 * np.pi * k
            for w in (1e-12, 1e-6, 0.3):
                lo, hi = eval_intervals(tape, np.stack([c - w] * 3), np.stack([c + w] * 3))
                assert ((hi[0] if sign > 0 else -lo[0]) == 1.0).all()
                assert (np.abs(lo[0] if sign > 0 else hi[0]) < 1.0).all()
        # an interval just beside a peak stays below 1 (ERR, not the clamp, widened it)
        lo, hi = eval_intervals(tape, np.full((3, 1), peak + 0.1), np.full((3, 1), peak + 0.2))
        want = np.array([f(LD(peak + 0.2)), f(LD(peak + 0.1))], dtype=float)
        assert want[0] - trig.ERR <= lo[0, 0] < want[0] and want[1] < hi[0, 0] < 1.0
    # a degenerate interval at each point holds that point's value, fast path and libm's
    x = _arguments(seed=8)[::7]
    for tape in (tape_s, tape_c):
        P = np.stack([x] * 3)
        v = eval_points(tape, P)[0]
        lo, hi = eval_intervals(tape, P, P)
        fin = np.isfinite(x)
        assert (lo[0][fin] <= v[fin]).all() and (v[fin] <= hi[0][fin]).all()
        # tight within NEAR; above, the extremum tests' slack (|x| 2**-50) may take a
        # peak that is within it: wider, never wrong
        near = np.abs(x) <= trig.NEAR
        assert (hi[0][near] - lo[0][near] <= 2.001 * trig.ERR).all()  # (v + ERR) - (v - ERR)
