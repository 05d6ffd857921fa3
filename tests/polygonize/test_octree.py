"""The lazy octree: development by need, memoisation, interval pruning, bad input."""

import numpy as np
import pytest

from fray import max as fmax
from fray.expr import compile_tape, trace_scalar
from fray.fields import sphere
from fray.polygonize import Octree, PolygonizeError, branch, polygonize, root_cube


def _sphere_tape():
    return compile_tape([trace_scalar(sphere((0, 0, 0), 1.0))])


def test_levels_are_developed_by_need_and_memoised():
    oc = Octree(_sphere_tape(), (-1.5, -1.5, -1.5), 3.0)
    assert oc.levels == []  # nothing developed yet
    l3 = branch(oc, 3)
    assert len(oc.levels) == 4
    assert branch(oc, 3) is l3 and branch(oc, 1) is oc.levels[1]
    assert len(oc.levels) == 4
    # a kept cell's children are exactly the next level's candidates
    l4 = branch(oc, 4)
    parents = {tuple(c) for c in (l4.idx // 2).tolist()}
    assert parents <= {tuple(c) for c in l3.idx.tolist()}
    # surface cells grow about 4x per level
    assert 3 < l4.count / l3.count < 5


@pytest.mark.parametrize("method", ["tetra", "cubes"])
def test_thin_plate_survives_interval_pruning_where_corner_signs_lose_it(method):
    box = ((-1.0, -1.0, -1.0), (1.0, 1.0, 1.0))
    depth = 6
    origin, side = root_cube(box, depth)
    h = side / 2**depth
    y0 = origin[1] + 37 * h + 0.3 * h  # holds a leaf lattice plane, none of the coarse ones
    t = 0.35 * h  # thinner than a leaf cell, far thinner than a start-level cell

    def plate(x, y, z):
        return fmax(abs(y - y0) - t, abs(x) - 0.6, abs(z) - 0.6)

    kept = polygonize(plate, depth=depth, bounds=box, method=method)
    lost = polygonize(plate, depth=depth, bounds=box, prune="corners", method=method)
    assert lost.is_empty
    assert not kept.is_empty
    # the two faces of the plate, 1.2 x 1.2 each, up to the leaf cells at its rim
    assert abs(kept.mesh().area() - 2 * 1.2**2) < 0.1


def test_no_surface_gives_an_empty_mesh_and_a_message():
    p = polygonize(lambda x, y, z: x * x + y * y + z * z + 1.0, depth=4,
                   bounds=((-1, -1, -1), (1, 1, 1)))
    assert p.is_empty and len(p.vertices) == 0
    assert "no surface" in p.message
    with pytest.raises(PolygonizeError, match="no surface"):
        p.mesh()


def test_a_depth_that_would_not_fit_is_refused_with_the_estimate():
    with pytest.raises(PolygonizeError, match=r"depth 12 would need about .* GiB"):
        polygonize(sphere((0, 0, 0), 1.0), depth=12, max_bytes=2**30)
    with pytest.raises(PolygonizeError, match="depth must be"):
        polygonize(sphere((0, 0, 0), 1.0), depth=40)


def test_fused_development_keeps_the_same_children_in_the_same_order():
    from fray.polygonize.octree import _OFFSETS, _may_cross
    from fray.polygonize.octree_kernels import children_may_cross

    tape = compile_tape([trace_scalar(lambda x, y, z: fmax(x * x + y * y - 0.5, abs(z) - 0.7))])
    oc = Octree(tape, (-1.0, -1.0, -1.0), 2.0, start=2)
    parent = branch(oc, 4)
    h = oc.side / 2**5
    cand = (2 * parent.idx[:, None, :] + _OFFSETS[None]).reshape(-1, 3)
    want = cand[_may_cross(tape, oc.origin + cand * h, h, "intervals")]
    got = children_may_cross(tape, oc.origin, h, parent.idx)
    assert len(got) > 0
    np.testing.assert_array_equal(got, want)
