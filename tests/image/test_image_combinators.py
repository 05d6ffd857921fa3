"""Combinators against the analytic images they must equal (section 4 of the paper)."""

import math

import numpy as np
import pytest

import fray
import fray.image as fi

G = np.meshgrid(np.linspace(-1.3, 1.3, 41), np.linspace(-1.1, 1.1, 37))


def src(x, y):
    """An analytic RGB test image with no symmetry to hide a wrong transform."""
    return fi.rgb((fray.sin(3 * x + 1) + 0.3 * y, fray.cos(2 * y - 0.5 * x), x * y + 0.2 * x))


def values(img, x=G[0], y=G[1]):
    return np.stack(np.broadcast_arrays(*fi.rgb(img(x, y))), axis=-1)


def test_whirl_with_strength_zero_is_the_identity():
    assert np.array_equal(values(fi.whirl(src, 0.0, 0.8)), values(src))


def test_whirl_turns_the_centre_by_strength_and_leaves_outside_alone():
    w = fi.whirl(src, 90.0, 1.0)
    eps = 1e-9  # at radius eps the turn is 90 deg * (1 - eps)^2: reads src at (0, -eps)
    assert np.allclose(values(w, eps, 0.0), values(src, 0.0, -eps), atol=1e-12)
    x, y = 1.2, 0.7  # r > radius: untouched
    assert np.array_equal(values(w, x, y), values(src, x, y))


@pytest.mark.parametrize("a", [0.5, -0.3, 2.0])
def test_displace_by_a_linear_gradient_map_is_the_scaling_of_the_paper(a):
    ramp = fi.linear_gradient((-1, 0), (1, 0), -1.0, 1.0, extend="none")  # f(x) = x
    got = values(fi.displace(src, ramp, None, a))
    want = values(lambda x, y: src((1 + a) * x, y))
    assert np.allclose(got, want, rtol=0, atol=1e-12)


def test_linear_gradient_maps_on_both_axes_are_the_papers_rotation():
    a = 0.4
    gx = fi.linear_gradient((-1, 0), (1, 0), -1.0, 1.0, extend="none")
    gy = fi.linear_gradient((0, -1), (0, 1), -1.0, 1.0, extend="none")
    got = values(fi.displace(src, gy, fi.multiply(gx, -1.0), a))
    want = values(lambda x, y: src(x + a * y, y - a * x))
    assert np.allclose(got, want, atol=1e-12)


def test_rotate_by_90_four_times_is_the_identity_and_once_is_a_quarter_turn():
    r = src
    for _ in range(4):
        r = fi.rotate(r, 90)
    assert np.array_equal(values(r), values(src))
    assert np.array_equal(values(fi.rotate(src, 90)), values(lambda x, y: src(y, -x)))


def test_rotate_by_an_arbitrary_angle_about_a_centre():
    t = math.radians(30)
    c = (0.2, -0.1)

    def want(x, y):
        px, py = x - c[0], y - c[1]
        return src(math.cos(t) * px + math.sin(t) * py + c[0],
                   -math.sin(t) * px + math.cos(t) * py + c[1])

    assert np.allclose(values(fi.rotate(src, 30, c)), values(want), atol=1e-12)


def test_translate_and_scale():
    assert np.allclose(values(fi.translate(src, 0.3, -0.2)),
                       values(lambda x, y: src(x - 0.3, y + 0.2)), atol=1e-15)
    assert np.allclose(values(fi.scale(src, 2.0, 0.5)),
                       values(lambda x, y: src(x / 2, y * 2)), atol=1e-15)
    with pytest.raises(fi.ImageError):
        fi.scale(src, 0)


def test_composing_displacements_is_displacing_twice():
    d1 = fi.displacement(lambda x, y: y * y, lambda x, y: fray.sin(x), 0.3)
    d2 = fi.displacement(lambda x, y: x * y, None, (0.5, 0.0))
    twice = fi.warp(fi.warp(src, d1), d2)
    once = fi.warp(src, fi.compose(d1, d2))
    assert np.array_equal(values(twice), values(once))


def test_blend_mask_and_where():
    a, b = fi.constant((1.0, 0.0, 0.0)), fi.constant(0.5)
    assert np.allclose(values(fi.blend(a, b, 0.25), 0.0, 0.0), [0.875, 0.125, 0.125])
    half = fi.linear_gradient((-1, 0), (1, 0))  # 0 at x=-1, 1 at x=1
    assert np.allclose(values(fi.mask(a, half), 0.0, 0.0), [0.5, 0, 0])
    w = fi.where(lambda x, y: fray.expr.lt(x, 0.0), a, b)
    assert np.array_equal(values(w, -0.5, 0.0), [1.0, 0.0, 0.0])
    assert np.array_equal(values(w, 0.5, 0.0), [0.5, 0.5, 0.5])


def test_quantize_keeps_levels_and_like_gimp_has_no_zero_for_signed_maps():
    q = fi.quantize(lambda x, y: x, 8)
    v = q(np.linspace(-0.5, 1.5, 1001), 0.0)
    assert v.min() == 0.0 and v.max() == 1.0
    assert np.allclose(v * 255, np.round(v * 255), atol=1e-9)
    signed = fi.quantize(fi.constant(0.0), 8, -1.0, 1.0)
    assert signed(0.0, 0.0) == pytest.approx(1 / 255)  # 128/127.5 - 1, GIMP's mid grey
    with pytest.raises(fi.ImageError):
        fi.quantize(src, 0)


def test_sources_hit_their_colours():
    g = fi.linear_gradient((0, 0), (2, 0), 0.2, 0.8)
    assert g(0.0, 5.0) == pytest.approx(0.2) and g(2.0, -1.0) == pytest.approx(0.8)
    assert g(-3.0, 0.0) == pytest.approx(0.2)  # clamped
    rep = fi.linear_gradient((0, 0), (1, 0), extend="repeat")
    assert rep(1.25, 0.0) == pytest.approx(0.25)
    r = fi.radial_gradient((1, 1), 2.0)
    assert r(1.0, 1.0) == 1.0 and r(1.0, 2.0) == pytest.approx(0.5) and r(9.0, 9.0) == 0.0
    c = fi.checker(0.5, 0.0, 1.0)
    assert c(0.1, 0.1) == 1.0 and c(0.6, 0.1) == 0.0 and c(-0.1, -0.1) == 1.0
    d = fi.disc((0, 0), 0.5, 1.0, 0.0)
    assert d(0.49, 0.0) == 1.0 and d(0.51, 0.0) == 0.0
    s = fi.stripes(1.0, 0.0, 0.0, 1.0, duty=0.25)
    assert s(0.1, 3.0) == 1.0 and s(0.5, 3.0) == 0.0
    with pytest.raises(fi.ImageError):
        fi.linear_gradient(extend="bogus")
