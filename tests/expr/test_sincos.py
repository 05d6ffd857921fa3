"""The fused SINCOS tape instruction: the same values and enclosures as SIN and COS apart.

The tape compiler turns a sin and a cos of one argument into one two-output
instruction (the screw's torsion); both interpreters must give bit for bit what the
two single ops give, and the interval enclosures must hold every sampled value (of the
true sin and cos, long-double references, and of libm's, each within `trig.ERR`).
"""

import math

import numpy as np

import fray
from fray.expr import opcodes
from fray.expr.kernels import eval_intervals, eval_points, run_intervals
from fray.expr.tape import compile_tape
from fray.expr.trace import X, Y, Z
from fray.expr.trig import ERR

_sin = np.frompyfunc(math.sin, 1, 1)  # libm's values (within 1 ulp <= ERR / 4 of the truth)
_cos = np.frompyfunc(math.cos, 1, 1)


def _true(f, x):
    """f(x) in long double (x87: 64-bit mantissa, libm's sinl / cosl), as float64 pairs
    would lose it: the reference the interpreters' values are held to."""
    return f(np.asarray(x, dtype=np.longdouble))


def _intervals(n=3000, seed=4):
    """Narrow, wide, extremum-crossing, huge, degenerate and non-finite intervals."""
    rng = np.random.default_rng(seed)
    lo = rng.uniform(-10.0, 10.0, n)
    width = rng.choice([0.0, 1e-12, 1e-6, 1e-3, 0.3, 2.0, 6.0, 6.3, 20.0], n)
    q = n // 5  # around the extrema k pi / 2: end points just either side, or on them
    lo[:q] = np.round(rng.uniform(-40.0, 40.0, q)) * (0.5 * np.pi) + rng.choice(
        [-1e-3, -1e-9, -1e-15, 0.0, 1e-15, 1e-9], q)
    lo[q:2 * q] = rng.uniform(-1e6, 1e6, q)  # large: ulp(lo) ~ 1e-10
    lo[2 * q:3 * q] = rng.choice([-1.0, 1.0], q) * 10.0 ** rng.uniform(8.0, 14.0, q)  # huge
    hi = lo + width
    hi[:q] = lo[:q] + rng.choice([0.0, 1e-15, 1e-9, 2e-3, 1.0], q)
    specials = np.array([
        [0.0, 0.0], [-0.0, 0.0], [1e300, 1e300], [-1e300, 1e300], [1e15, 1e15 + 7.0],
        [-np.inf, 0.0], [0.0, np.inf], [-np.inf, np.inf], [np.inf, np.inf],
        [np.nan, np.nan], [np.nan, 1.0], [1e22, 1e22], [5e-324, 1e-300]])
    lo[-len(specials):], hi[-len(specials):] = specials.T
    return lo, hi


def _fused_and_apart(e):
    both = compile_tape([fray.sin(e), fray.cos(e)])
    apart = compile_tape([fray.sin(e)]), compile_tape([fray.cos(e)])
    return both, apart


def test_the_compiler_fuses_a_sin_and_cos_of_one_argument_only():
    both, (s, c) = _fused_and_apart(1.4 * X)
    ops = list(both.code[:, 0])
    assert ops.count(opcodes.SINCOS) == 1
    assert opcodes.SIN not in ops and opcodes.COS not in ops
    assert opcodes.SINCOS not in s.code[:, 0] and opcodes.SINCOS not in c.code[:, 0]
    # different arguments stay apart; the screw's torsion fuses its one pair
    other = compile_tape([fray.sin(X) + fray.cos(Y)])
    assert opcodes.SINCOS not in other.code[:, 0]
    p = 1.4 * Y
    screw = fray.max(abs(X * fray.cos(p) + Z * fray.sin(p)) - 1.0,
                     abs(-X * fray.sin(p) + Z * fray.cos(p)) - 1.0)
    tape = compile_tape([screw])
    assert list(tape.code[:, 0]).count(opcodes.SINCOS) == 1
    assert opcodes.SIN not in tape.code[:, 0] and opcodes.COS not in tape.code[:, 0]


def test_fused_points_are_the_single_ops_bit_for_bit():
    lo, _ = _intervals()
    e = 0.5 * X + 1.0
    both, (s, c) = _fused_and_apart(e)
    P = np.stack([lo, lo, lo])
    got = eval_points(both, P)
    np.testing.assert_array_equal(got[0], eval_points(s, P)[0])
    np.testing.assert_array_equal(got[1], eval_points(c, P)[0])
    x = 0.5 * lo + 1.0
    fin = np.isfinite(x)
    assert (np.abs(got[0][fin] - _true(np.sin, x[fin])) <= ERR).all()
    assert (np.abs(got[1][fin] - _true(np.cos, x[fin])) <= ERR).all()
    assert np.isnan(got[:, ~fin]).all()


def test_fused_enclosures_are_the_single_ops_and_hold_dense_samples():
    lo, hi = _intervals()
    both, (s, c) = _fused_and_apart(X)
    L, H = np.stack([lo] * 3), np.stack([hi] * 3)
    flo, fhi = eval_intervals(both, L, H)
    for j, single in enumerate((s, c)):  # the same enclosure, NaN where undefined
        slo, shi = eval_intervals(single, L, H)
        np.testing.assert_array_equal(flo[j], slo[0])
        np.testing.assert_array_equal(fhi[j], shi[0])
    nan = np.isnan(lo)
    assert np.isnan(flo[:, nan]).all() and np.isnan(fhi[:, nan]).all()
    # every interval that is not provably [-1, 1] by its width is sampled densely
    fin = np.isfinite(lo) & np.isfinite(hi)
    assert ((flo[:, ~fin & ~nan] == -1.0) & (fhi[:, ~fin & ~nan] == 1.0)).all()
    u = np.linspace(0.0, 1.0, 257)
    xs = lo[fin, None] + u * (hi[fin] - lo[fin])[:, None]
    xs[:, -1] = hi[fin]
    for j, (f, true) in enumerate(((_sin, np.sin), (_cos, np.cos))):
        for v in (f(xs).astype(float), _true(true, xs)):  # libm's, and the truth
            assert (flo[j, fin, None] <= v).all() and (v <= fhi[j, fin, None]).all()
    # and the point interpreter's own values at the samples (the marcher compares them)
    pts = eval_points(both, np.stack([xs.ravel()] * 3)).reshape(2, *xs.shape)
    assert (flo[:, fin, None] <= pts).all() and (pts <= fhi[:, fin, None]).all()
    # and as tight as the samples allow for narrow ones (but huge arguments: there the
    # rounded extremum test may say one is inside, which is wider, not wrong)
    for j, f in enumerate((_sin, _cos)):
        v = f(xs).astype(float)
        assert (flo[j, fin] <= v.min(axis=1)).all()
        tight = fin.copy()
        tight[fin] = (hi[fin] - lo[fin] < 1e-9) & (np.abs(lo[fin]) < 1e7)
        ends = np.stack([f(lo[tight]), f(hi[tight])]).astype(float)
        assert (np.abs(flo[j, tight] - ends.min(axis=0)) <= 1e-15).all()
        assert (np.abs(fhi[j, tight] - ends.max(axis=0)) <= 1e-15).all()


def test_sin_enclosure_end_points_are_sin_not_a_shifted_cos():
    # cos(lo - pi/2) rounds its argument: at lo ~ 1e6 it is off by ~1e-11; sin(lo) is not:
    # the ends are sin's, widened by ERR and no more (the values here are far from +-1)
    lo = np.array([1e6 + 0.1, 123456.789, 3.0, -2.5, 3e6, 5e6 + 0.3, 1e9 + 0.5])
    hi = lo + 1e-3
    tape = compile_tape([fray.sin(X)])
    rl = np.zeros((tape.nregs, len(lo)))
    rh = np.zeros_like(rl)
    L, H = np.stack([lo] * 3), np.stack([hi] * 3)
    run_intervals(tape.code, tape.consts, rl, rh, L, H, len(lo))
    ends = np.stack([_true(np.sin, lo), _true(np.sin, hi)])
    got_lo, got_hi = rl[tape.outs[0]], rh[tape.outs[0]]
    assert (got_lo <= ends.min(axis=0)).all() and (ends.max(axis=0) <= got_hi).all()
    assert (ends.min(axis=0) - got_lo <= 2 * ERR).all()
    assert (got_hi - ends.max(axis=0) <= 2 * ERR).all()


def test_fused_op_keeps_gradients_and_registers_right():
    # a sin and cos whose argument dies at the fused instruction, read again later
    p = 1.3 * Y + Z
    e = X * fray.cos(p) + fray.sin(p) * fray.sin(p) - fray.cos(p) * Z
    tape = compile_tape([e])
    ref = compile_tape([X * fray.cos(1.3 * Y + Z) + fray.sin(p) ** 2 - Z * fray.cos(p)])
    P = np.random.default_rng(5).uniform(-3.0, 3.0, (3, 300))
    np.testing.assert_allclose(eval_points(tape, P)[0], eval_points(ref, P)[0], rtol=1e-14)
    x, y, z = P
    want = x * np.cos(1.3 * y + z) + np.sin(1.3 * y + z) ** 2 - np.cos(1.3 * y + z) * z
    np.testing.assert_allclose(eval_points(tape, P)[0], want, rtol=1e-12, atol=1e-12)
