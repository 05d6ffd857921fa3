"""`engine.vecmath` against numpy and against the laws of reflection and refraction.

The kernels' images depend on each helper's exact order of operations, so the simple
ones are checked to the last bit against the same sums written out in Python floats."""

import math

import numpy as np
import pytest

from fray.engine import vecmath as vm

RNG = np.random.default_rng(3)
VECS = [tuple(float(x) for x in RNG.normal(size=3)) for _ in range(20)]
PAIRS = list(zip(VECS[:10], VECS[10:], strict=True))


@pytest.mark.parametrize("a, b", PAIRS)
def test_arithmetic_is_bitwise_the_written_out_sums(a, b):
    assert vm.dot(a, b) == (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2]
    assert vm.add(a, b) == (a[0] + b[0], a[1] + b[1], a[2] + b[2])
    assert vm.sub(a, b) == (a[0] - b[0], a[1] - b[1], a[2] - b[2])
    assert vm.neg(a) == (-a[0], -a[1], -a[2])
    assert vm.scale(a, b[0]) == (a[0] * b[0], a[1] * b[0], a[2] * b[0])
    assert vm.div(a, b[0]) == (a[0] / b[0], a[1] / b[0], a[2] / b[0])
    n = math.sqrt((a[0] * a[0] + a[1] * a[1]) + a[2] * a[2])
    assert vm.length(a) == n
    assert vm.normalize(a) == (a[0] / n, a[1] / n, a[2] / n)
    assert vm.cross(a, b) == tuple(np.cross(a, b))


@pytest.mark.parametrize("a, b", PAIRS)
def test_against_numpy(a, b):
    np.testing.assert_allclose(vm.dot(a, b), np.dot(a, b), rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(vm.length(a), np.linalg.norm(a), rtol=1e-15)
    np.testing.assert_allclose(vm.normalize(a), np.array(a) / np.linalg.norm(a),
                               rtol=1e-15, atol=1e-16)
    c = vm.cross(a, b)
    np.testing.assert_allclose([np.dot(c, a), np.dot(c, b)], 0.0, atol=1e-14)


def test_normalize_or_falls_back():
    g = (0.0, 0.0, 1.0)
    assert vm.normalize_or((3.0, 0.0, 4.0), g, 1e-12) == (0.6, 0.0, 0.8)
    assert vm.normalize_or((1e-13, 0.0, 0.0), g, 1e-12) == g
    assert vm.normalize_or((math.nan, 0.0, 0.0), g, 0.0) == g
    assert vm.normalize_or((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0) == (0.0, 0.0, 0.0)


def test_face_forward_turns_against_the_direction():
    n, d = (0.0, 1.0, 0.0), (0.3, 0.5, 0.0)
    assert vm.face_forward(n, d) == (-0.0, -1.0, -0.0)
    assert vm.face_forward(n, vm.neg(d)) == n


def _setup(a):
    """A unit direction, a unit normal against it, and cos_i = -(n . d)."""
    d = np.array(vm.normalize(a))
    n = np.array(vm.normalize(VECS[-1]))
    if np.dot(n, d) > 0:
        n = -n
    return d, n, -float(np.dot(n, d))


@pytest.mark.parametrize("a", VECS[:8])
def test_reflect_keeps_the_angle_and_the_plane(a):
    d, n, cos_i = _setup(a)
    r = np.array(vm.reflect(tuple(d), tuple(n), cos_i))
    np.testing.assert_allclose(np.linalg.norm(r), 1.0, rtol=1e-14)
    np.testing.assert_allclose(np.dot(r, n), cos_i, atol=1e-14)  # angle out = angle in
    np.testing.assert_allclose(np.dot(np.cross(d, n), r), 0.0, atol=1e-14)
    np.testing.assert_allclose(r, d - 2 * np.dot(d, n) * n, atol=1e-14)


@pytest.mark.parametrize("a", VECS[:8])
@pytest.mark.parametrize("eta", [1 / 1.5, 1.3])
def test_refract_obeys_snell(a, eta):
    d, n, cos_i = _setup(a)
    sin2_t = eta * eta * (1 - cos_i * cos_i)
    if sin2_t >= 1:
        pytest.skip("total internal reflection")
    cos_t = math.sqrt(1 - sin2_t)
    t = np.array(vm.refract(tuple(d), tuple(n), eta, cos_i, cos_t))
    np.testing.assert_allclose(np.linalg.norm(t), 1.0, rtol=1e-14)
    np.testing.assert_allclose(-np.dot(t, n), cos_t, atol=1e-14)
    sin_i = np.linalg.norm(np.cross(d, n))
    np.testing.assert_allclose(np.linalg.norm(np.cross(t, n)), eta * sin_i, atol=1e-14)
    np.testing.assert_allclose(np.dot(np.cross(d, n), t), 0.0, atol=1e-14)  # one plane


def test_load3_and_store3_address_columns():
    table = np.arange(20.0).reshape(2, 10)
    assert vm.load3(table, 1, 4) == (14.0, 15.0, 16.0)
    vm.store3(table, 0, 7, (-1.0, -2.0, -3.0))
    np.testing.assert_array_equal(table[0, 7:], [-1, -2, -3])
