"""fray.textures.noise and patterns against their documented properties: range, mean,
continuity, exact gradients vs finite differences, the energy fBm octaves add."""

import numpy as np
import pytest

from fray.expr import compile_tape, gradient
from fray.expr.kernels import eval_points
from fray.textures import fbm, fbm_bound, marble, noise3, turbulence, wood, worley
from fray.textures.noise import NOISE_BOUND
from fray.textures.texture import VARIABLES, evaluate, trace_texture

RNG = np.random.default_rng(5)
P = RNG.uniform(-20.0, 20.0, (40_000, 3))


def _values(fn, p=P):
    return evaluate(fn, p, channels=1)[:, 0]


def test_noise_in_documented_range_with_mean_zero():
    v = _values(noise3)
    assert np.all(np.abs(v) <= NOISE_BOUND)
    assert abs(v.mean()) < 0.01
    assert v.std() > 0.1


def test_fbm_and_turbulence_bounds_and_mean():
    f = _values(fbm)
    t = _values(turbulence)
    assert np.all(np.abs(f) <= fbm_bound()) and abs(f.mean()) < 0.01
    assert np.all(t >= 0.0) and np.all(t <= fbm_bound())


def test_worley_range():
    v = _values(worley, P[:4000])
    assert np.all(v >= 0.0) and np.all(v <= np.sqrt(3.0))
    e = _values(lambda x, y, z: worley(x, y, z, second=True), P[:4000])
    assert np.all(e >= -1e-12)


@pytest.mark.parametrize("fn", [noise3, fbm, worley, marble], ids=lambda f: f.__name__)
def test_continuous(fn):
    """A step of 1e-7 moves the value by at most (Lipschitz bound) * step."""
    p = P[:3000]
    d = RNG.normal(size=p.shape)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    h = 1e-7
    jump = np.abs(_values(fn, p + h * d) - _values(fn, p))
    assert jump.max() < 100.0 * h


@pytest.mark.parametrize("fn", [noise3, fbm, marble, wood], ids=lambda f: f.__name__)
def test_exact_gradient_matches_central_differences(fn):
    (e,) = trace_texture(fn, 1)
    tape = compile_tape(gradient(e), VARIABLES)
    p = P[:2000]
    inp = np.zeros((len(VARIABLES), len(p)))
    inp[:3] = p.T
    g = eval_points(tape, inp).T
    h = 1e-6
    fd = np.stack([(_values(fn, p + h * np.eye(3)[k]) - _values(fn, p - h * np.eye(3)[k]))
                   / (2 * h) for k in range(3)], axis=1)
    smooth = np.all(np.abs(fd) < 1e3, axis=1)  # skip kinks of the triangle wave
    close = np.abs(g - fd) < 1e-4 * (1.0 + np.abs(g))
    assert np.mean(np.all(close, axis=1)[smooth]) > 0.995


def test_gradient_continuous_across_lattice_planes():
    """No lattice artefacts: the exact gradient agrees on both sides of x = integer."""
    (e,) = trace_texture(noise3, 1)
    tape = compile_tape(gradient(e), VARIABLES)
    p = RNG.uniform(-5, 5, (500, 3))
    p[:, 0] = np.round(p[:, 0])
    out = []
    for s in (-1e-9, 1e-9):
        inp = np.zeros((len(VARIABLES), len(p)))
        inp[:3] = (p + [s, 0, 0]).T
        out.append(eval_points(tape, inp))
    assert np.max(np.abs(out[0] - out[1])) < 1e-6


def test_fbm_octaves_add_the_expected_energy():
    """Octaves are uncorrelated, so var(fBm) = var(noise) * sum gain^(2i)."""
    var0 = _values(noise3).var()
    for octaves, gain in ((2, 0.5), (6, 0.5), (4, 0.7)):
        v = _values(lambda x, y, z, o=octaves, g=gain: fbm(x, y, z, o, gain=g)).var()
        expected = var0 * sum(gain ** (2 * i) for i in range(octaves))
        assert v == pytest.approx(expected, rel=0.08)


def test_seeds_are_deterministic_and_distinct():
    a = _values(lambda x, y, z: fbm(x, y, z, seed=3), P[:500])
    b = _values(lambda x, y, z: fbm(x, y, z, seed=3), P[:500])
    c = _values(lambda x, y, z: fbm(x, y, z, seed=4), P[:500])
    assert np.array_equal(a, b) and not np.allclose(a, c)


def test_same_numbers_on_floats_and_on_the_tape():
    x, y, z = P[7]
    assert marble(x, y, z) == pytest.approx(_values(marble, P[7:8])[0], abs=1e-12)
