"""Property tests of the expression compiler on random expression DAGs.

Each random tree is built into one Python function with fray's polymorphic
math; the same function runs on NumPy arrays (the oracle) and under tracing
(the numba tapes), so any disagreement is the compiler's.  Points come from a
NumPy generator seeded by hypothesis: random points, unlike hypothesis'
favourite floats (0.0, 1.0), do not sit exactly on kinks.
"""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fray import expr as fe
from fray.expr import compile_tape, gradient, trace_scalar
from fray.expr.kernels import eval_intervals, eval_points
from fray.expr.ops import OPCODES, TABLE, TAPE_ONLY

SETTINGS = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

_LEAF = st.one_of(
    st.sampled_from(["x", "y", "z"]),
    st.floats(-3.0, 3.0, allow_nan=False, allow_infinity=False).map(lambda c: ("c", c)),
)


def _extend(ch):
    return st.one_of(
        st.tuples(st.sampled_from(["add", "sub", "mul", "div", "min", "max", "atan2", "powpos"]),
                  ch, ch),
        st.tuples(st.sampled_from(["neg", "abs", "sin", "cos", "exp", "dup"]), ch),
        st.tuples(st.just("sqrt"), ch, st.floats(0.1, 2.0)),
        st.tuples(st.just("powi"), ch, st.integers(-2, 3)),
        st.tuples(st.just("select"), ch, ch, ch, ch),
        st.tuples(st.just("noise"), ch, ch, ch),
    )


TREES = st.recursive(_LEAF, _extend, max_leaves=10)


def build(tree):
    """The tree as a function of (x, y, z) written with fray's functions."""
    fn = _build(tree)

    def safe(*p):
        # fray's functions give Python floats on numbers, and Python raises on
        # 0.0 / 0.0: constant subtrees are kept as np.float64 to follow NumPy (inf, NaN)
        v = fn(*p)
        return np.float64(v) if isinstance(v, float) else v

    return safe


def _build(tree):
    if isinstance(tree, str):
        i = "xyz".index(tree)
        return lambda *p: p[i]
    op, *args = tree
    if op == "c":
        c = np.float64(args[0])
        return lambda x, y, z: c
    if op == "sqrt":
        a, c = build(args[0]), args[1]
        return lambda *p: fe.sqrt(fe.abs(a(*p)) + c)
    if op == "powi":
        a, n = build(args[0]), args[1]
        return lambda *p: fe.pow(a(*p), n)
    a = build(args[0])
    unary = {
        "neg": lambda v: -v, "abs": fe.abs, "sin": fe.sin, "cos": fe.cos,
        "exp": lambda v: fe.exp(fe.clamp(v, -3.0, 3.0)),  # small arguments only
        "dup": lambda v: v * fe.sin(v) + v,  # one node read three times: a real DAG
    }
    if op in unary:
        u = unary[op]
        return lambda *p: u(a(*p))
    b = build(args[1])
    binary = {
        "add": lambda u, v: u + v, "sub": lambda u, v: u - v, "mul": lambda u, v: u * v,
        "div": lambda u, v: u / v, "min": fe.min, "max": fe.max, "atan2": fe.atan2,
        "powpos": lambda u, v: fe.pow(fe.abs(u) + 0.5, fe.clamp(v, -2.0, 2.0)),
    }
    if op in binary:
        g = binary[op]
        return lambda *p: g(a(*p), b(*p))
    c = build(args[2])
    if op == "noise":
        return lambda *p: fe.noise(a(*p), b(*p), c(*p))
    d = build(args[3])  # select
    return lambda *p: fe.select(fe.lt(a(*p), b(*p)), c(*p), d(*p))


def _trace(fn):
    with np.errstate(all="ignore"):
        return trace_scalar(fn)


def _numpy(fn, P):
    with np.errstate(all="ignore"):
        return np.broadcast_to(np.asarray(fn(P[0], P[1], P[2]), dtype=np.float64), P.shape[1:])


def _points(seed, n=256, scale=2.0):
    return np.random.default_rng(seed).uniform(-scale, scale, size=(3, n))


def _well_conditioned(fn, P, want):
    """Points where relative input changes of 1e-12 move the value by < 1e-10 (relative).

    Elsewhere (noise or sin of a huge argument, a select on the verge of
    switching) a one-ulp difference in how a subexpression is rounded (x**-4
    versus (x*x)**-2) is amplified past any fixed tolerance, in either evaluator.
    """
    ok = np.ones(P.shape[1], dtype=bool)
    rng = np.random.default_rng(1)
    for _ in range(3):
        moved = _numpy(fn, P * (1.0 + 1e-12 * rng.standard_normal(P.shape)))
        same = (np.isnan(moved) & np.isnan(want)) | (moved == want)
        with np.errstate(invalid="ignore"):  # inf - inf
            ok &= same | (np.abs(moved - want) <= 1e-10 * (1.0 + np.abs(want)))
    return ok


@SETTINGS
@given(TREES, st.integers(0, 2**32 - 1))
def test_tape_value_equals_numpy(tree, seed):
    fn = build(tree)
    P = _points(seed)
    got = eval_points(compile_tape([_trace(fn)]), P)[0]
    want = _numpy(fn, P)
    ok = _well_conditioned(fn, P, want)
    np.testing.assert_array_equal(np.isnan(got[ok]), np.isnan(want[ok]))
    np.testing.assert_allclose(got[ok], want[ok], rtol=1e-9, atol=1e-12)


@SETTINGS
@given(TREES, st.integers(0, 2**32 - 1))
def test_gradient_equals_central_differences(tree, seed):
    fn = build(tree)
    e = _trace(fn)
    P = _points(seed, n=128)
    g = eval_points(compile_tape(gradient(e)), P)
    f0 = _numpy(fn, P)
    for i in range(3):
        def diff(h, i=i):
            dp = np.zeros((3, 1))
            dp[i] = h
            return (_numpy(fn, P + dp) - _numpy(fn, P - dp)) / (2 * h)

        d1, d2 = diff(2e-5), diff(1e-5)
        # smooth and resolved at this point: the two step sizes agree (a kink or a
        # jump inside the stencil makes them disagree); their gap estimates the
        # error of d2 (noise is only C2, so Richardson extrapolation would not help)
        ok = np.isfinite(d1) & np.isfinite(d2) & (np.abs(d1 - d2) <= 1e-5 * (1 + np.abs(d2)))
        ok &= (np.abs(d2) < 1e6) & (np.abs(g[i]) < 1e6) & (np.abs(f0) < 1e4)  # moderate scales
        err = np.abs(g[i] - d2)
        tol = 1e-6 * (1 + np.abs(d2)) + 4 * np.abs(d1 - d2)
        assert np.all(err[ok] <= tol[ok]), (P[:, ok][:, err[ok] > tol[ok]], g[i][ok], d2[ok])


@SETTINGS
@given(TREES, st.integers(0, 2**32 - 1))
def test_interval_encloses_sampled_values(tree, seed):
    fn = build(tree)
    tape = compile_tape([_trace(fn)])
    rng = np.random.default_rng(seed)
    c = rng.uniform(-2, 2, size=3)
    r = np.exp(rng.uniform(np.log(1e-3), np.log(0.5), size=3))
    lo, hi = c - r, c + r
    ilo, ihi = eval_intervals(tape, lo[:, None], hi[:, None])
    ilo, ihi = ilo[0, 0], ihi[0, 0]
    corners = np.array([[(hi if (k >> j) & 1 else lo)[j] for j in range(3)] for k in range(8)]).T
    P = np.concatenate([rng.uniform(lo[:, None], hi[:, None], size=(3, 400)), corners,
                        c[:, None]], axis=1)
    v = eval_points(tape, P)[0]
    v = v[~np.isnan(v)]
    if v.size == 0:
        return
    assert not (np.isnan(ilo) or np.isnan(ihi)), f"interval undefined, values {v[:4]}"
    tol = np.where(np.isinf(v), 0.0, 1e-9 * (1 + np.abs(v)))
    assert np.all(v >= ilo - tol), (ilo, v.min())
    assert np.all(v <= ihi + tol), (ihi, v.max())


def _operands(row):
    """(registers an instruction reads, registers it writes)."""
    op, d, a, b, c = (int(v) for v in row)
    if op == OPCODES["var"]:  # a is the variable's index, no register
        return (), (d,)
    if op == OPCODES["const"]:
        return (), (d,)
    if op == TAPE_ONLY["sincos"]:  # sin into d, cos into b
        return (a,), (d, b)
    return (a, b, c)[:TABLE[op].arity], (d,)  # a table op's code is its row


@SETTINGS
@given(TREES)
def test_no_instruction_writes_over_its_own_operand(tree):
    # an output over an operand sends the interpreters' lane loops to the scalar path
    # (LLVM's overlap check fails): ~2x slower, the values the same
    e = _trace(build(tree))
    for tape in (compile_tape([e]), compile_tape(gradient(e))):
        for row in tape.code:
            reads, writes = _operands(row)
            assert not set(reads) & set(writes), row
            assert len(set(writes)) == len(writes), row
            assert all(0 <= r < tape.nregs for r in (*reads, *writes)), row
