"""Every row of the op table through every evaluator.

The numba interpreters are explicit if/elif chains that cannot be generated from
`ops.TABLE`, so these tests run a one-op tape per row in each of them (points,
intervals) and compare with the row's NumPy semantic; the derivative rule is
checked against central differences.  A row added without a branch, a semantic
or a rule fails here.
"""

import numpy as np
import pytest

from fray.expr import opcodes
from fray.expr.diff import derivative
from fray.expr.kernels import eval_points, run_intervals, run_points
from fray.expr.node import Expr, make, nodes_in_order
from fray.expr.ops import OPCODES, TABLE, TAPE_ONLY
from fray.expr.scalar import apply_numpy, apply_scalar
from fray.expr.tape import compile_tape
from fray.expr.trace import X, Y, Z

# the values each parameter-carrying op is tried with (powi 2 has fast paths)
PARAMS = {"const": [1.5, -0.25], "var": ["x", "y", "z"], "powi": [2, 3, 0, -1, -2]}
CASES = [(op, v) for op in TABLE for v in PARAMS.get(op.name, [None])]
IDS = [f"{op.name}-{v}" if v is not None else op.name for op, v in CASES]


def _inputs(n=256, seed=0):
    """Random points, integer points (zeros, ties, integer exponents) and non-finite ones."""
    rng = np.random.default_rng(seed)
    special = np.array([0.0, -0.0, 1.0, -1.0, np.inf, -np.inf, np.nan])
    return np.concatenate([
        rng.uniform(-3.0, 3.0, (3, n)),
        np.round(rng.uniform(-3.0, 3.0, (3, n))),
        rng.choice(special, (3, n)),
    ], axis=1)


def _tape(op, value):
    """`op` on variables 0..arity-1, into a register no other instruction writes."""
    n = op.arity
    code = np.zeros((n + 1, 5), dtype=np.int32)
    consts = np.zeros(n + 1)
    for v in range(n):
        code[v] = (OPCODES["var"], v, v, 0, 0)
    code[n, :2] = (OPCODES[op.name], n)
    code[n, 2:2 + n] = range(n)
    if op.param == "name":
        code[n, 2] = "xyz".index(value)
    elif op.param:
        consts[n] = value
    return code, consts


def _want(op, value, P):
    """The row's NumPy semantic, the oracle."""
    if op.param == "name":
        return P["xyz".index(value)]
    return np.broadcast_to(apply_numpy(op.name, list(P[:op.arity]), value), P.shape[1:])


def _node(op, value):
    return Expr(op.name, (X, Y, Z)[:op.arity], value)  # raw: no folding or simplification


def test_opcode_constants_are_the_table():
    names = {k: v for k, v in vars(opcodes).items() if k.isupper() and isinstance(v, int)}
    tape_only = {name.upper(): i for name, i in TAPE_ONLY.items()}
    assert names == {op.name.upper(): i for i, op in enumerate(TABLE)} | tape_only
    assert OPCODES == {op.name: i for i, op in enumerate(TABLE)}
    assert sorted(TAPE_ONLY.values()) == list(range(len(TABLE), len(TABLE) + len(TAPE_ONLY)))
    # the interpreters pick the gradient axis as `op - NOISE_DX`
    assert (opcodes.NOISE_DY, opcodes.NOISE_DZ) == (opcodes.NOISE_DX + 1, opcodes.NOISE_DX + 2)


def test_every_row_has_semantics_and_test_values():
    assert [op.name for op in TABLE if op.numpy is None] == ["var"]
    assert {op.name for op in TABLE if op.param} == set(PARAMS)
    # none but the noise gradients may lack a derivative rule (no second derivatives)
    assert [op.name for op in TABLE if op.derivative is None] == [
        "noise_dx", "noise_dy", "noise_dz"]


@pytest.mark.parametrize(("op", "value"), CASES, ids=IDS)
def test_point_interpreter_matches_numpy(op, value):
    P = _inputs()
    n = P.shape[1]
    code, consts = _tape(op, value)
    regs = np.full((op.arity + 1, n), np.nan)  # a missing branch leaves NaN
    run_points(code, consts, regs, P, n)
    got, want = regs[op.arity], _want(op, value, P)
    assert np.isfinite(want).any()
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=0.0)


@pytest.mark.parametrize(("op", "value"), CASES, ids=IDS)
def test_tape_compiler_keeps_the_op(op, value):
    P = _inputs(n=64, seed=1)
    got = eval_points(compile_tape([_node(op, value)]), P)[0]
    want = _want(op, value, P)
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=0.0)


@pytest.mark.parametrize(("op", "value"), CASES, ids=IDS)
def test_interval_interpreter_encloses_samples(op, value):
    rng = np.random.default_rng(2)
    n = 512
    lo = rng.uniform(-3.0, 3.0, (3, n))
    lo[:, : n // 4] = np.round(lo[:, : n // 4])  # boxes at integers, ties and zeros
    width = rng.choice([0.0, 1e-3, 0.5, 3.0], (3, n))
    hi = lo + width
    code, consts = _tape(op, value)
    rlo = np.full((op.arity + 1, n), np.nan)  # a missing branch leaves NaN: "undefined"
    rhi = np.full((op.arity + 1, n), np.nan)
    run_intervals(code, consts, rlo, rhi, lo, hi, n)
    ilo, ihi = rlo[op.arity], rhi[op.arity]
    defined = 0
    for u in np.concatenate([[0.0, 1.0], rng.uniform(0.0, 1.0, 14)]):
        v = _want(op, value, lo + u * (hi - lo))
        ok = ~np.isnan(v)
        if op.name == "pow":  # a < 0 is defined only at integer b: "undefined" (NaN) there
            ok &= ~(lo[0] + u * (hi[0] - lo[0]) < 0.0)
        defined += ok.sum()
        tol = np.where(np.isfinite(v), 1e-12 * (1.0 + np.abs(v)), 0.0)
        inside = (ilo <= v + tol) & (v - tol <= ihi)
        assert inside[ok].all(), (lo[:, ok & ~inside][:, :3], v[ok & ~inside][:3])
    assert defined > 0


@pytest.mark.parametrize(("op", "value"), CASES, ids=IDS)
def test_constant_folding_is_the_numpy_semantic(op, value):
    if op.arity == 0:
        return
    args = [0.75, -1.25, 2.0][:op.arity]
    want = float(apply_numpy(op.name, args, value))
    assert apply_scalar(op.name, args, value) == pytest.approx(want, nan_ok=True)
    folded = make(op.name, *args, value=value)
    assert folded.is_const
    assert folded.value == pytest.approx(want, nan_ok=True)


def _numeric(exprs, P):
    """Evaluate expressions on arrays through the NumPy semantics only."""
    memo = {}
    for node in nodes_in_order(exprs):
        if node.op == "var":
            memo[id(node)] = P["xyz".index(node.value)]
        else:
            memo[id(node)] = apply_numpy(node.op, [memo[id(a)] for a in node.args], node.value)
    return [np.broadcast_to(memo[id(e)], P.shape[1:]) for e in exprs]


@pytest.mark.parametrize(("op", "value"), [c for c in CASES if c[0].derivative], ids=[
    i for i, c in zip(IDS, CASES, strict=True) if c[0].derivative])
def test_derivative_rule_matches_central_differences(op, value):
    e = _node(op, value)
    grad = [derivative(e, w) for w in "xyz"]
    P = np.random.default_rng(3).uniform(-3.0, 3.0, (3, 512))
    g = _numeric(grad, P)
    h = 1e-6
    (f0,) = _numeric([e], P)
    compared = 0
    for i in range(3):
        dp = np.zeros((3, 1))
        dp[i] = h
        (fp,), (fm,) = _numeric([e], P + dp), _numeric([e], P - dp)
        with np.errstate(invalid="ignore"):
            cd = (fp - fm) / (2 * h)
            # smooth here: forward and backward differences agree (no jump, no kink)
            smooth = np.isfinite(fp) & np.isfinite(fm) & np.isfinite(f0) & (
                np.abs((fp - f0) - (f0 - fm)) <= 1e-4 * h * (1.0 + np.abs(cd)))
        compared += smooth.sum()
        np.testing.assert_allclose(g[i][smooth], cd[smooth], rtol=1e-5, atol=1e-6)
    assert compared > 0
