"""The paper's recursive mesh idiom: meshes as (vertices, faces) pairs added with `reduce`.

Section 3.1 builds a Sierpinski pyramid by folding `sp`, the element-wise sum
of (vertices, faces) pairs, over the four recursive copies.  Plain
concatenation is not enough once faces are vertex indices, so `sp` shifts the
second pair's faces past the first pair's vertices.
"""

from __future__ import annotations

import math
from functools import reduce

import numpy as np

from .mesh import Mesh

__all__ = ["EMPTY", "sp", "tetra", "sierpyr1", "sierpinski", "to_mesh"]

EMPTY = (np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))  # the fold's start value


def sp(a, b):
    """'Add' two (vertices, faces) pairs: the vertex lists and the (re-indexed) face lists."""
    (va, fa), (vb, fb) = a, b
    va, vb = np.asarray(va, dtype=np.float64).reshape(-1, 3), np.asarray(vb, np.float64)
    fa = np.asarray(fa, dtype=np.int64).reshape(-1, 3)
    fb = np.asarray(fb, dtype=np.int64).reshape(-1, 3)
    return np.concatenate([va, vb.reshape(-1, 3)]), np.concatenate([fa, fb + len(va)])


def tetra(points):
    """The tetrahedron on four points as a (vertices, faces) pair, faces wound outward."""
    v = np.asarray(points, dtype=np.float64)
    if v.shape != (4, 3) or not np.isfinite(v).all():
        raise ValueError(f"tetra needs 4 finite 3-D points, got shape {v.shape}")
    vol = np.dot(np.cross(v[1] - v[0], v[2] - v[0]), v[3] - v[0])
    if vol == 0.0:
        raise ValueError("tetra: the four points are coplanar")
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    return v, (f if vol > 0 else f[:, [0, 2, 1]])


def sierpyr1(n, lp):
    """The paper's recursion: four copies of level n - 1, each moved by a vertex of lp.

    Copy k of the pyramid on lp is the pyramid on [p + lp[k] for p in lp], so each
    level doubles the size; the pieces are folded together with `sp`.
    """
    if n == 0:
        return tetra(lp)
    return reduce(sp, [sierpyr1(n - 1, [p + lp[k] for p in lp]) for k in range(0, 4)], EMPTY)


def to_mesh(pair, name=None, flat=True) -> Mesh:
    """A (vertices, faces) pair as a Mesh; `flat` gives each face its own vertices.

    Why flat: shared corners would be smooth-shaded, and a pyramid should look faceted.
    """
    v, f = (np.asarray(a) for a in pair)
    if flat:
        v, f = v[f].reshape(-1, 3), np.arange(3 * len(f)).reshape(-1, 3)
    return Mesh(v, f, name=name)


def sierpinski(n, size=1.0, flat=True) -> Mesh:
    """Sierpinski pyramid of level n (4**n regular tetrahedra), edge `size`, base at z = 0."""
    if not (isinstance(n, int | np.integer) and 0 <= n <= 10):
        raise ValueError(f"sierpinski: level n must be an integer in 0..10, got {n!r}")
    if not (float(size) > 0 and math.isfinite(float(size))):
        raise ValueError(f"sierpinski: size must be positive, got {size!r}")
    e = float(size) / 2**n
    base = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, math.sqrt(3) / 2, 0.0],
                     [0.5, math.sqrt(3) / 6, math.sqrt(2.0 / 3.0)]]) * e
    lp = list(base)  # numpy rows, so p + lp[k] is a vector sum as in the paper
    return to_mesh(sierpyr1(n, lp), name=f"sierpinski({n})", flat=flat)
