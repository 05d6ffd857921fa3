"""The Field wrapper: calls on numbers, arrays and traced values; metadata; immutability."""

import numpy as np
import pytest

import fray
import fray.fields as ff
from fray import expr as fe
from fray.expr import Expr, compile_tape
from fray.expr.kernels import eval_points


def test_calls_on_numbers_arrays_vectors_and_traced_values():
    f = ff.sphere(radius=1.0)
    assert f(3.0, 0.0, 0.0) == 2.0
    P = np.array([[0.0, 2.0], [0.0, 0.0], [0.0, 0.0]])
    np.testing.assert_array_equal(f(P), [-1.0, 1.0])
    np.testing.assert_array_equal(f(P[0], P[1], P[2]), [-1.0, 1.0])
    assert f(fe.Vec(0.0, 2.0, 0.0)) == 1.0
    assert isinstance(f(fe.X, fe.Y, fe.Z), Expr)
    assert f.expr is f.expr  # traced once
    assert eval_points(compile_tape([f.expr]), P)[0].tolist() == [-1.0, 1.0]


def test_wraps_any_function():
    f = ff.Field(lambda x, y, z: fe.max(fe.abs(x) - 1, fe.abs(z) - 1), name="bbox")
    assert f.name == "bbox" and f.bounds is None
    assert f(0.5, 7.0, 0.0) == -0.5
    assert ff.as_field(f) is f
    g = ff.as_field(lambda x, y, z: x)
    assert isinstance(g, ff.Field) and g(2, 0, 0) == 2
    with pytest.raises(TypeError):
        ff.Field(3.0)
    with pytest.raises(TypeError):
        ff.as_field("sphere")


def test_metadata_is_checked_and_immutable():
    f = ff.Field(lambda x, y, z: x, bounds=((0, 0, 0), (1, 1, 1)))
    assert f.bounds == ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    with pytest.raises(AttributeError):
        f.bounds = None
    with pytest.raises(AttributeError):
        f.anything = 1
    flat = ((0, 0, 0), (1, 0, 1))  # one rule for every box: lo < hi on each axis
    for bad in [((0, 0), (1, 1)), ((1, 0, 0), (0, 1, 1)), ((0, 0, np.inf), (1, 1, 1)), 3, flat]:
        with pytest.raises(ValueError):
            ff.Field(lambda x, y, z: x, bounds=bad)
        with pytest.raises(ValueError):
            fray.implicit(lambda x, y, z: x, bounds=bad)
    g = f.with_bounds(None).renamed("g")
    assert (g.bounds, g.name) == (None, "g")
    assert f.bounds is not None  # the original is unchanged
    assert g.fn is f.fn


def test_names_nest_but_stay_short():
    f = ff.sphere(radius=1.0)
    for _ in range(50):
        f = f | ff.sphere(radius=0.5).translate((1, 0, 0))
    assert len(f.name) <= 120
    assert "sphere" in repr(ff.sphere(radius=1.0))


def test_traced_field_errors_name_the_construct():
    def bad(x, y, z):
        return x if x < 0 else y  # Python branching on a traced value

    with pytest.raises(TypeError, match="select"):
        _ = ff.Field(bad).expr


def _zoo():
    s, b = ff.sphere(radius=1.0), ff.box((-1, -0.5, -0.5), (1, 0.5, 0.5), 0.1)
    return {
        "screw": ff.torsion(1.4, ff.extruded_square()),
        "blend": ff.blend(ff.quadric_cylinder("x"), ff.quadric_cylinder("y"), 1.7),
        "paper blend": ff.paper_blend(ff.quadric_cylinder("x"), ff.quadric_cylinder("y"), 1.7),
        "bump": ff.bump_union(s, b.translate((1, 0, 0)), 0.3),
        "gauss": ff.gauss_intersection(s, b, 0.2),
        "smooth": ff.smooth_difference(b, s.scale(0.6), 0.2),
        "exp": ff.exp_union(s, b.rotate("y", 30), 0.2),
        "r alpha": ff.r_intersection(s, b, 0.4),
        "bend taper": b.bend(0.4).taper(0.2, "x"),
        "repeat": ff.cone((0, 0, 0), 0.4, (0, 1, 0), 0.1).repeat((1.5, 0, 1.5), count=2),
        "elongate shell": ff.torus(1, 0.2).elongate((0.5, 0, 0)).shell(0.05),
        "noise": s.displace(fe.noise, 0.2).offset(0.1),
        "deform": b.deform(lambda x, y, z: (x + 0.2 * fe.sin(2 * y), y, z + 0.1 * x * y)),
        "ellipsoid": ff.ellipsoid((1, 0.5, 0.3)).twist(0.5, "x"),
    }


@pytest.mark.parametrize("name", sorted(_zoo()))
def test_tape_matches_numpy_for_every_kind_of_field(name):
    f = _zoo()[name]
    P = np.random.default_rng(2).uniform(-2, 2, size=(3, 3000))
    with np.errstate(all="ignore"):
        want = np.broadcast_to(f(P), (3000,))
    got = eval_points(compile_tape([f.expr]), P)[0]
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-12)
