"""The recursive mesh idiom: (vertices, faces) pairs folded with reduce."""

import math
from functools import reduce

import numpy as np
import pytest

from fray.geometry.combine import EMPTY, sierpinski, sierpyr1, sp, tetra, to_mesh
from fray.geometry.mesh import Mesh

UNIT = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]


def test_sp_concatenates_and_reindexes():
    a, b = tetra(UNIT), tetra(np.array(UNIT) + 5)
    v, f = sp(a, b)
    assert v.shape == (8, 3) and f.shape == (8, 3)
    np.testing.assert_array_equal(f[4:], b[1] + 4)
    m = to_mesh((v, f), flat=False)
    ref = Mesh.concat(to_mesh(a, flat=False), to_mesh(b, flat=False))
    np.testing.assert_array_equal(m.faces, ref.faces)
    v0, f0 = sp(EMPTY, a)  # the fold's start value is neutral
    np.testing.assert_array_equal(f0, a[1])


@pytest.mark.parametrize("order", [[0, 1, 2, 3], [0, 2, 1, 3]])
def test_tetra_winds_outward_whatever_the_point_order(order):
    m = to_mesh(tetra([UNIT[i] for i in order]))
    assert m.volume() == pytest.approx(1 / 6)


def test_tetra_rejects_flat_or_bad_points():
    with pytest.raises(ValueError, match="coplanar"):
        tetra([(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0)])
    with pytest.raises(ValueError, match="4 finite"):
        tetra(UNIT[:3])


def test_the_papers_recursion_doubles_the_size_per_level():
    lp = [np.array(p) for p in UNIT]
    v, f = sierpyr1(2, lp)
    assert len(f) == 4 * 4**2 and len(v) == 4 * 4**2
    np.testing.assert_allclose(v.max(axis=0), [4, 4, 4])


@pytest.mark.parametrize("n", [0, 1, 3, 5])
def test_sierpinski_volume_area_and_bounds(n):
    size = 2.0
    m = sierpinski(n, size)
    v_full = size**3 / (6 * math.sqrt(2))
    assert m.n_faces == 4 ** (n + 1)
    assert m.volume() == pytest.approx(v_full / 2**n, rel=1e-9)  # 4^n copies at 1/8 each
    assert m.area() == pytest.approx(math.sqrt(3) * size**2, rel=1e-9)  # area is invariant
    lo, hi = m.bounds()
    np.testing.assert_allclose(hi - lo, [size, size * math.sqrt(3) / 2,
                                         size * math.sqrt(2 / 3)], atol=1e-12)


def test_sierpinski_is_faceted_and_matches_reduce_over_meshes():
    m = sierpinski(2)
    assert m.n_vertices == 3 * m.n_faces  # flat: each face its own corners
    assert len(np.unique(m.faces)) == m.n_vertices
    lp = [p / 4 for p in np.array([[0, 0, 0], [1, 0, 0], [0.5, math.sqrt(3) / 2, 0],
                                   [0.5, math.sqrt(3) / 6, math.sqrt(2 / 3)]])]
    pieces = [to_mesh(sierpyr1(1, [p + lp[k] for p in lp])) for k in range(4)]
    assert reduce(lambda a, b: a + b, pieces).volume() == pytest.approx(m.volume())


def test_sierpinski_bad_input():
    with pytest.raises(ValueError, match="level"):
        sierpinski(-1)
    with pytest.raises(ValueError, match="level"):
        sierpinski(2.5)
    with pytest.raises(ValueError, match="size"):
        sierpinski(2, 0.0)
