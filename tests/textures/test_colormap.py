"""Colour maps hit their stops exactly, interpolate between them, and refuse bad stops."""

import numpy as np
import pytest

from fray.textures import blend, color_map, pigment_map
from fray.textures.texture import evaluate

STOPS = [(0.0, (1.0, 0.0, 0.0)), (0.25, (0.0, 1.0, 0.0)), (0.25, (0.2, 0.2, 0.9)),
         (0.7, (0.3, 0.6, 0.1)), (1.0, (0.0, 0.0, 1.0))]


def _at(tex, t):
    """The texture with the pattern value t supplied as the point's x."""
    p = np.zeros((len(t), 3))
    p[:, 0] = t
    return evaluate(tex, p, channels=3)


@pytest.mark.parametrize("smooth", [False, True])
def test_stops_are_hit_exactly(smooth):
    tex = color_map(lambda x, y, z: x, STOPS, smooth)
    values = [0.0, 0.7, 1.0]
    got = _at(tex, values)
    want = np.array([STOPS[0][1], STOPS[3][1], STOPS[4][1]])
    assert np.array_equal(got, want)
    # a hard edge (two stops at 0.25) takes the second colour from the edge on
    assert np.array_equal(_at(tex, [0.25])[0], STOPS[2][1])


def test_linear_between_stops_and_clamped_outside():
    tex = color_map(lambda x, y, z: x, [(0.2, (0.0, 0.0, 0.0)), (0.6, (1.0, 0.5, 0.0))])
    got = _at(tex, [0.4, -3.0, 5.0])
    assert np.allclose(got, [[0.5, 0.25, 0.0], [0, 0, 0], [1.0, 0.5, 0.0]])


def test_pigment_map_blends_textures():
    red = color_map(lambda x, y, z: 0.0 * x, [(0.0, (1.0, 0.0, 0.0))])
    tex = pigment_map(lambda x, y, z: x, [(0.0, red), (1.0, (0.0, 0.0, 1.0))])
    assert np.allclose(_at(tex, [0.5]), [[0.5, 0.0, 0.5]])
    mix = blend(lambda x, y, z: x, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    assert np.allclose(_at(mix, [0.3]), [[0.3, 0.3, 0.3]])


@pytest.mark.parametrize("stops, message", [
    ([(0.5, (1, 0, 0)), (0.2, (0, 1, 0))], "sorted"),
    ([(0.0, (1, 0, 0)), (1.5, (0, 1, 0))], r"in \[0, 1\]"),
    ([(-0.1, (1, 0, 0))], r"in \[0, 1\]"),
    ([(0.0, (1, 0))], "colour"),
    ([(0.0, (1, float("nan"), 0))], "colour"),
    ([], "at least one"),
])
def test_bad_stops_raise_one_clear_error(stops, message):
    with pytest.raises(ValueError, match=message):
        color_map(lambda x, y, z: x, stops)
