"""CSG by min/max and by Rvachev's R-functions: signs, metadata, Lipschitz factors."""

import functools
import math
import operator

import numpy as np
import pytest

import fray.fields as ff
from fray.expr import compile_tape, gradient
from fray.expr.kernels import eval_points

RNG = np.random.default_rng(11)
A = ff.sphere((-0.5, 0, 0), 1.0)
B = ff.sphere((0.5, 0, 0), 1.0)
P = RNG.uniform(-2.5, 2.5, size=(3, 20000))


def _in(f, P=P):
    return f(P) <= 0


def test_min_max_semantics_by_sign():
    a, b = _in(A), _in(B)
    np.testing.assert_array_equal(_in(ff.union(A, B)), a | b)
    np.testing.assert_array_equal(_in(ff.intersection(A, B)), a & b)
    np.testing.assert_array_equal(_in(ff.difference(A, B)), a & ~b)
    np.testing.assert_array_equal(_in(A | B), a | b)
    np.testing.assert_array_equal(_in(A & B), a & b)
    np.testing.assert_array_equal(_in(A - B), a & ~b)
    np.testing.assert_array_equal((-A)(P) < 0, ~(A(P) <= 0))


def test_variadic_and_plain_functions():
    C = ff.sphere((0, 1, 0), 0.5)
    np.testing.assert_array_equal(ff.union(A, B, C)(P), np.minimum(np.minimum(A(P), B(P)), C(P)))
    np.testing.assert_array_equal(ff.difference(A, B, C)(P),
                                  np.maximum(np.maximum(A(P), -B(P)), -C(P)))
    plain = lambda x, y, z: x  # noqa: E731  (a half-space x <= 0 as a bare function)
    np.testing.assert_array_equal((A | plain)(P), np.minimum(A(P), P[0]))
    np.testing.assert_array_equal((plain & A)(P), np.maximum(P[0], A(P)))
    np.testing.assert_array_equal((plain - A)(P), np.maximum(P[0], -A(P)))
    assert ff.union(A) is A
    with pytest.raises(ValueError):
        ff.union()
    with pytest.raises(TypeError):
        ff.union(A, 3.0)
    with pytest.raises(TypeError):
        A | 3.0  # noqa: B018


def test_bounds_propagate():
    u = A | B
    assert u.bounds == ((-1.5, -1.0, -1.0), (1.5, 1.0, 1.0))
    i = A & B
    assert i.bounds == ((-0.5, -1.0, -1.0), (0.5, 1.0, 1.0))
    assert (A - B).bounds == A.bounds
    assert (A | ff.plane()).bounds is None
    assert (A & ff.plane()).bounds == A.bounds
    assert (-A).bounds is None
    far = ff.sphere((5, 0, 0), 0.1)
    assert (A & far).bounds is None  # empty overlap: unknown rather than degenerate


@pytest.mark.parametrize("alpha", [0.0, 0.5, -0.5, 0.9, 1.0])
def test_r_functions_have_the_sign_of_min_and_max(alpha):
    a, b = A(P), B(P)
    ru = ff.r_union(A, B, alpha)(P)
    ri = ff.r_intersection(A, B, alpha)(P)
    rd = ff.r_difference(A, B, alpha)(P)
    clear = (np.abs(a) > 1e-9) & (np.abs(b) > 1e-9)
    np.testing.assert_array_equal(np.sign(ru[clear]), np.sign(np.minimum(a, b)[clear]))
    np.testing.assert_array_equal(np.sign(ri[clear]), np.sign(np.maximum(a, b)[clear]))
    np.testing.assert_array_equal(np.sign(rd[clear]), np.sign(np.maximum(a, -b)[clear]))


def test_r_union_is_the_papers_formula():
    a, b = A(P), B(P)
    np.testing.assert_allclose(ff.r_union(A, B)(P), a + b - np.sqrt(a * a + b * b), atol=1e-15)
    np.testing.assert_allclose(ff.r_intersection(A, B)(P), a + b + np.sqrt(a * a + b * b),
                               atol=1e-15)
    # alpha = 1 is exactly min / max
    np.testing.assert_allclose(ff.r_union(A, B, 1.0)(P), np.minimum(a, b), atol=1e-12)
    np.testing.assert_allclose(ff.r_intersection(A, B, 1.0)(P), np.maximum(a, b), atol=1e-12)
    with pytest.raises(ValueError):
        ff.r_union(A, B, -1.0)


def test_r_function_gradient_bound():
    for alpha in (0.0, 0.5, -0.5):
        assert ff.r_union(A, B, alpha).bounds == (A | B).bounds
    g = eval_points(compile_tape(gradient(ff.r_union(A, B).expr)), P)
    assert np.nanmax(np.linalg.norm(g, axis=0)) <= 2 + math.sqrt(2) + 1e-9
    # equal fields deep inside reach the bound 2 + sqrt 2
    same = ff.r_union(A, A)
    assert same(-0.5, 0, 0) == pytest.approx((2 + math.sqrt(2)) * -1.0)


def test_long_chains_of_unions_stay_flat():
    """reduce(operator.or_, parts) must not nest 1000 closures (Python's recursion limit)."""
    parts = [ff.sphere((i, 0, 0), 0.4) for i in range(1000)]
    u = functools.reduce(operator.or_, parts)
    assert u.bounds == ((-0.4, -0.4, -0.4), (999.4, 0.4, 0.4))
    Q = RNG.uniform(-1, 1000, size=(3, 500)) * np.array([[1], [0.001], [0.001]])
    got = eval_points(compile_tape([u.expr]), Q)[0]
    ref = np.min(np.linalg.norm(Q.T[:, None, :] - np.array([(i, 0, 0) for i in range(1000)]),
                                axis=2), axis=1) - 0.4
    np.testing.assert_allclose(got, ref, atol=1e-12)
    i = functools.reduce(operator.and_, parts[:300])
    assert len(i.name) <= 120
