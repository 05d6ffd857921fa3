"""Tracing: what users see when a function cannot be traced, and the DAG's invariants."""

import gc
import math

import numpy as np
import pytest

import fray
import fray.expr as fe
from fray.expr import compile_tape, gradient, trace_scalar, trace_vector
from fray.expr.kernels import eval_points
from fray.expr.node import _table, nodes_in_order


def test_python_if_on_traced_value_names_select():
    with pytest.raises(TypeError, match="select"):
        trace_scalar(lambda x, y, z: x if x > 0 else y)


def test_builtin_max_names_fray_max():
    with pytest.raises(TypeError, match="fray.max"):
        trace_scalar(lambda x, y, z: max(x, y))


def test_math_function_names_fray_functions():
    with pytest.raises(TypeError, match="fray.sin"):
        trace_scalar(lambda x, y, z: math.sin(x))


def test_error_names_the_function_and_its_file():
    def my_field(x, y, z):
        return x if x else y

    with pytest.raises(TypeError, match=r"my_field \(.*test_trace.py:\d+\)"):
        trace_scalar(my_field)


def test_non_scalar_result_is_rejected():
    with pytest.raises(TypeError, match="vector where a scalar"):
        trace_scalar(lambda x, y, z: fe.Vec(x, y, z))
    with pytest.raises(TypeError, match="str"):
        trace_scalar(lambda x, y, z: "inside")
    with pytest.raises(TypeError, match="2 components"):
        trace_vector(lambda x, y, z: (x, y))


def test_identical_subexpressions_are_shared():
    a = trace_scalar(lambda x, y, z: fe.sin(x * y) + fe.sin(x * y))
    assert a.op == "add" and a.args[0] is a.args[1]
    b = trace_scalar(lambda x, y, z: fe.sin(x * y))
    assert b is a.args[0]


def test_constants_fold_and_identities_simplify():
    e = trace_scalar(lambda x, y, z: (x * 1 + 0) * (2 + 3) - 0)
    assert repr(e) == "mul(x, 5.0)"
    assert trace_scalar(lambda x, y, z: fe.select(1.0, x, y)) is fe.trace.X


def test_intern_table_does_not_grow():
    def sphere(r):
        return lambda x, y, z: fe.sqrt(x * x + y * y + z * z) - r

    trace_scalar(sphere(1.0))
    gc.collect()
    before = len(_table)
    for k in range(50):
        trace_scalar(sphere(1.0 + k * 1e-9))  # a different constant every time
    gc.collect()
    assert len(_table) <= before + 5


def test_functions_run_on_numbers_and_arrays_too():
    f = lambda x, y, z: fray.max(abs(x) - 1, fray.sqrt(y * y + z * z) - 0.5)  # noqa: E731
    assert f(2.0, 0.0, 0.0) == 1.0
    xs = np.linspace(-2, 2, 7)
    np.testing.assert_allclose(f(xs, 0.0, 0.0), np.maximum(np.abs(xs) - 1, -0.5))


def test_5000_node_field_compiles_with_few_registers_and_evaluates(many_spheres):
    field, centers = many_spheres
    rng = np.random.default_rng(8)
    e = trace_scalar(field)
    assert len(nodes_in_order([e])) > 4000
    value = compile_tape([e])
    assert value.nregs < 40  # registers are reused: the marcher's tape stays small
    p = rng.uniform(-3, 3, (3, 200))
    dist = np.linalg.norm(p.T[:, None, :] - centers[None], axis=2)
    ref = np.min(dist, axis=1) - 0.2
    np.testing.assert_allclose(eval_points(value, p)[0], ref, rtol=1e-12, atol=1e-12)
    grad = eval_points(compile_tape(gradient(e)), p)
    nearest = centers[np.argmin(dist, axis=1)]
    radial = (p.T - nearest) / np.linalg.norm(p.T - nearest, axis=1)[:, None]
    np.testing.assert_allclose(grad.T, radial, atol=1e-9)
