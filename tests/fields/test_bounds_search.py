"""derive_bounds' branch and bound: the screw's box without `bounds=` (issue 10)."""

import numpy as np
import pytest

import fray.fields as ff
from fray import cos, sin
from fray import max as fmax


def screw(x, y, z, p=1.4):
    """scenes/screw.py's field: a square twisted about y by p per unit height, |y| <= 2."""
    c, s = cos(p * y), sin(p * y)
    u, v = x * c + z * s, -x * s + z * c
    return fmax(fmax(abs(u) - 1, abs(v) - 1), abs(y) - 2.0)


def test_finds_the_screws_box():
    lo, hi = np.array(ff.derive_bounds(screw))
    # the twisted unit square reaches radius sqrt(2) at some height; |y| <= 2
    r = np.sqrt(2.0)
    assert np.all(lo <= [-r, -2, -r]) and np.all(hi >= [r, 2, r])
    assert np.all(lo >= [-r - 0.05, -2.05, -r - 0.05]) and np.all(hi <= [r + 0.05, 2.05, r + 0.05])
    # every sampled solid point lies inside (an independent check of the proof)
    q = np.random.default_rng(3).uniform(-3, 3, (3, 200_000))
    with np.errstate(all="ignore"):
        inside = screw(*q) <= 0
    assert inside.sum() > 1000
    assert np.all((q[:, inside] >= lo[:, None]) & (q[:, inside] <= hi[:, None]))


def test_the_octree_alone_gives_up_on_it():
    """What the branch and bound is for: the uniform octree's cells stay loose."""
    from fray.expr import compile_tape, trace_scalar
    from fray.fields.bounds import _octree

    tape = compile_tape([trace_scalar(screw)])
    assert _octree(tape, np.full(3, -1e3), np.full(3, 1e3), 100_000, True) is None


@pytest.mark.parametrize("f", [ff.plane(), ff.infinite_cylinder()])
def test_truly_unbounded_still_raise(f):
    with pytest.raises(ff.UnboundedFieldError, match="give it bounds="):
        ff.derive_bounds(f)
