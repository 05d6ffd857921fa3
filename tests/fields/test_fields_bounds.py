"""derive_bounds and image_bounds: conservative, reasonably tight, clear when impossible."""

import time

import numpy as np
import pytest

import fray.fields as ff
from fray import expr as fe

RNG = np.random.default_rng(17)


def capped_blend():
    """The paper's Fig. 5 blend, with the cylinders capped to |x|, |y| <= 2."""
    cx = ff.quadric_cylinder("x") & ff.slab("x", -2, 2)
    cy = ff.quadric_cylinder("y") & ff.slab("y", -2, 2)
    return ff.blend(cx, cy, 1.7)


CASES = {
    "sphere": ff.sphere(radius=1.0),
    "torus": ff.torus(1.0, 0.25),
    "moved box": ff.box((0, 0, 0), (1, 2, 0.5)).rotate((1, 1, 0), 40).translate((3, -2, 1)),
    "capped blend": capped_blend(),
    "paper blend": ff.threshold(ff.paper_blend(
        ff.quadric_cylinder("x") & ff.slab("x", -2, 2),
        ff.quadric_cylinder("y") & ff.slab("y", -2, 2), 1.7), 2.0),
    "smooth union": ff.smooth_union(ff.sphere((-1, 0, 0), 0.5), ff.sphere((1, 0.5, 0), 0.7), 0.5),
    "noisy sphere": ff.sphere(radius=1.0).displace(fe.noise, 0.3),
    # far from the axis, intervals of cos(p y) over big cells cannot exclude a twist: its
    # own bounds come from the forward map (see deform tests), here a smaller start cube
    "twisted box": ff.twist(ff.box((-0.3, -1.5, -0.6), (0.3, 1.5, 0.6)), 1.2).with_bounds(None),
    "R-union with bump": ff.bump_union(ff.sphere((-0.8, 0, 0), 1), ff.sphere((0.8, 0, 0), 1),
                                       0.3, 0.5, 0.5),
}


def dense_check(f, box, n=300_000):
    """Every sampled point with F <= 0, in and around the box, lies inside it."""
    lo, hi = np.array(box[0])[:, None], np.array(box[1])[:, None]
    ext = hi - lo
    Q = RNG.uniform(lo - 0.3 * ext, hi + 0.3 * ext, size=(3, n))
    with np.errstate(all="ignore"):
        inside = f(Q) <= 0
    assert inside.sum() > 100
    assert np.all((Q[:, inside] >= lo) & (Q[:, inside] <= hi))
    return Q[:, inside]


@pytest.mark.parametrize("name", sorted(CASES))
def test_derived_box_contains_the_solid(name):
    f = CASES[name]
    box = ff.derive_bounds(f, start=(-10, 10) if name == "twisted box" else (-1e3, 1e3))
    pts = dense_check(f, box)
    # and it is not absurdly loose: the sampled solid spans most of it
    span = pts.max(axis=1) - pts.min(axis=1)
    assert np.all(span >= 0.8 * (np.array(box[1]) - np.array(box[0])))


def test_tight_for_a_unit_sphere():
    lo, hi = ff.derive_bounds(ff.sphere(radius=1.0))
    assert np.all(np.array(lo) <= -1.0) and np.all(np.array(hi) >= 1.0)
    assert np.all(np.array(lo) >= -1.02) and np.all(np.array(hi) <= 1.02)


def test_accepts_exprs_functions_and_start_boxes():
    s = ff.sphere((5, 5, 5), 1.0)
    a = ff.derive_bounds(s.expr)
    b = ff.derive_bounds(s.fn, start=((0, 0, 0), (10, 10, 10)))
    np.testing.assert_allclose(a, b, atol=0.05)
    assert s.bounding_box() == s.bounds
    derived = s.with_bounds(None).bounding_box()
    np.testing.assert_allclose(derived, s.bounds, atol=0.05)


@pytest.mark.parametrize("f", [ff.infinite_cylinder(), ff.plane(), -ff.sphere(radius=1.0),
                               ff.extruded_square(),
                               ff.repeat(ff.sphere(radius=0.3), 2.0)])
def test_unbounded_fields_raise(f):
    with pytest.raises(ff.UnboundedFieldError, match="give it bounds=") as info:
        ff.derive_bounds(f)
    assert f.name in str(info.value)
    assert isinstance(info.value, ValueError)


def test_empty_field_raises():
    empty = ff.intersection(ff.sphere((-2, 0, 0), 0.5), ff.sphere((2, 0, 0), 0.5))
    with pytest.raises(ff.EmptyFieldError):
        ff.derive_bounds(empty)


def test_image_bounds_contain_the_image():
    def warp(x, y, z):
        return x + 0.3 * fe.sin(3 * y), y * fe.cos(x), z + x * y

    box = ((-1, -2, 0), (1.5, 1, 0.5))
    lo, hi = ff.image_bounds(warp, box)
    U = RNG.uniform(np.array(box[0])[:, None], np.array(box[1])[:, None], size=(3, 20000))
    img = np.stack([np.asarray(c) for c in warp(*U)])
    assert np.all(img >= np.array(lo)[:, None]) and np.all(img <= np.array(hi)[:, None])
    assert ff.image_bounds(lambda x, y, z: (1 / x, y, z), box) is None
    assert ff.image_bounds(warp, None) is None


def test_fast_enough():
    """A sanity bound only (timings belong in bench/): far under a second once warm."""
    for f in (CASES["torus"], CASES["capped blend"]):
        ff.derive_bounds(f)
        t = time.perf_counter()
        ff.derive_bounds(f)
        assert time.perf_counter() - t < 2.0
