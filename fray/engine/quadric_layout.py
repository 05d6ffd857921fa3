"""Quadric primitives as data: one float64 row per primitive, named columns.

Every exact primitive (sphere, cone/cylinder, disc, box, plane, triangle) is one row of ``ROW``
float64 values: its kind, flags, an optional transform index and its parameters in
world space (POV-Ray's own parameters: a cone is p0, r0, p1, r1). Rigid motions and
uniform scales of a group keep a cone a cone, so they are applied to the parameters
and cost nothing at trace time. A non-uniform scale or shear (an ellipsoid, an
elliptic cone) sets ``XF`` to a row of a separate (m, 12) table of affine maps
(row-major 3x4, local -> world); the parameters are then in that local frame and the
kernel intersects the ray mapped by the inverse (t is unchanged by an affine map).

A triangle (TRIANGLE: corner v0 and edges e1 = v1 - v0, e2 = v2 - v0, so the
intersection test subtracts nothing per ray) is always in world space; it lets the
path integrator's fused route (`integrators/fused.py`) trace small meshes with the
exact shapes in one numba BVH, its outward normal e1 x e2 as a mesh face's.

The builders below are vectorised (one call for a million spheres) and validate their
input, naming the index of the first bad primitive. Cones store their axis as a unit
vector and a length, computed once here, so kernels never divide by a zero length.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "ROW", "KIND", "FLAGS", "XF",
    "SPHERE", "CONE", "DISC", "BOX", "PLANE", "TRIANGLE", "KIND_NAMES",
    "CAPPED",
    "SPHERE_C", "SPHERE_R",
    "CONE_P0", "CONE_AXIS", "CONE_LEN", "CONE_R0", "CONE_R1",
    "DISC_C", "DISC_N", "DISC_R", "DISC_HOLE",
    "BOX_LO", "BOX_HI",
    "PLANE_N", "PLANE_D",
    "TRI_V0", "TRI_E1", "TRI_E2",
    "XF_WIDTH",
    "spheres", "cones", "cylinders", "discs", "boxes", "planes", "triangles", "validate",
]

# -- columns common to all kinds -----------------------------------------------------
KIND = 0   # one of the kind codes below, stored as a float
FLAGS = 1  # bit set of CAPPED (cones), stored as a float
XF = 2     # row of the affine table, or -1 for world-space parameters
ROW = 12   # width of a primitive row

# -- kinds ---------------------------------------------------------------------------
SPHERE, CONE, DISC, BOX, PLANE, TRIANGLE = 0, 1, 2, 3, 4, 5
KIND_NAMES = ("sphere", "cone", "disc", "box", "plane", "triangle")

# -- flags ---------------------------------------------------------------------------
CAPPED = 1  # cone/cylinder with end discs (POV-Ray's default; ``open`` clears it)

# -- parameters, per kind (first column of each 3-vector) ------------------------------
SPHERE_C, SPHERE_R = 3, 6
CONE_P0, CONE_AXIS, CONE_LEN, CONE_R0, CONE_R1 = 3, 6, 9, 10, 11
DISC_C, DISC_N, DISC_R, DISC_HOLE = 3, 6, 9, 10  # POV-Ray's disc {c, n, r, hole}
BOX_LO, BOX_HI = 3, 6
PLANE_N, PLANE_D = 3, 6  # POV-Ray's plane {n, d}: points with n . p = d
TRI_V0, TRI_E1, TRI_E2 = 3, 6, 9  # corner v0, edges v1 - v0 and v2 - v0

# Affine table: row-major 3x4 local -> world (linear part then translation per row).
XF_WIDTH = 12


def _vectors(a, n: int | None, what: str) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{what} must be (n, 3), got shape {a.shape}")
    if n is not None and a.shape[0] not in (1, n):
        raise ValueError(f"{what} has {a.shape[0]} rows, expected {n}")
    return a


def _scalars(a, n: int, what: str) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64).reshape(-1)
    if a.shape[0] not in (1, n):
        raise ValueError(f"{what} has {a.shape[0]} values, expected {n}")
    return np.broadcast_to(a, (n,))


def _rows(n: int, kind: int, xf) -> np.ndarray:
    rows = np.zeros((n, ROW))
    rows[:, KIND] = kind
    rows[:, XF] = _scalars(-1 if xf is None else xf, n, "xf")
    return rows


def _first_bad(bad: np.ndarray, message: str) -> None:
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"primitive {i}: {message}")


def _unit(v: np.ndarray, what: str) -> np.ndarray:
    length = np.linalg.norm(v, axis=1)
    _first_bad(~(length > 0) | ~np.isfinite(length), f"{what} is zero or not finite")
    return v / length[:, None]


def spheres(centers, radii, xf=None) -> np.ndarray:
    """Rows of spheres; ``xf`` optional affine-table indices (ellipsoids)."""
    c = _vectors(centers, None, "centers")
    n = max(c.shape[0], np.size(radii))
    rows = _rows(n, SPHERE, xf)
    rows[:, SPHERE_C:SPHERE_C + 3] = c
    rows[:, SPHERE_R] = _scalars(radii, n, "radii")
    validate(rows)
    return rows


def cones(p0, r0, p1, r1, capped=True, xf=None) -> np.ndarray:
    """Rows of POV-Ray cones ``cone {p0, r0, p1, r1}``; ``capped=False`` is ``open``."""
    a = _vectors(p0, None, "p0")
    b = _vectors(p1, None, "p1")
    n = max(a.shape[0], b.shape[0], np.size(r0), np.size(r1))
    a, b = np.broadcast_to(a, (n, 3)), np.broadcast_to(b, (n, 3))
    rows = _rows(n, CONE, xf)
    rows[:, FLAGS] = np.where(_scalars(capped, n, "capped") != 0, CAPPED, 0)
    axis = b - a
    length = np.linalg.norm(axis, axis=1)
    _first_bad(~(length > 0), "cone p0 and p1 coincide (or are not finite)")
    rows[:, CONE_P0:CONE_P0 + 3] = a
    rows[:, CONE_AXIS:CONE_AXIS + 3] = axis / length[:, None]
    rows[:, CONE_LEN] = length
    rows[:, CONE_R0] = _scalars(r0, n, "r0")
    rows[:, CONE_R1] = _scalars(r1, n, "r1")
    validate(rows)
    return rows


def cylinders(p0, p1, r, capped=True, xf=None) -> np.ndarray:
    """Rows of POV-Ray cylinders: cones with equal radii."""
    return cones(p0, r, p1, r, capped, xf)


def discs(centers, normals, radii, holes=0.0, xf=None) -> np.ndarray:
    """Rows of POV-Ray discs ``disc {c, n, r, hole}``."""
    c = _vectors(centers, None, "centers")
    nrm = _vectors(normals, None, "normals")
    n = max(c.shape[0], nrm.shape[0], np.size(radii), np.size(holes))
    rows = _rows(n, DISC, xf)
    rows[:, DISC_C:DISC_C + 3] = c
    rows[:, DISC_N:DISC_N + 3] = _unit(np.broadcast_to(nrm, (n, 3)), "disc normal")
    rows[:, DISC_R] = _scalars(radii, n, "radii")
    rows[:, DISC_HOLE] = _scalars(holes, n, "holes")
    validate(rows)
    return rows


def boxes(lo, hi, xf=None) -> np.ndarray:
    """Rows of axis-aligned boxes (POV-Ray's box {lo, hi}; corners are sorted)."""
    a = _vectors(lo, None, "lo")
    b = _vectors(hi, None, "hi")
    n = max(a.shape[0], b.shape[0])
    rows = _rows(n, BOX, xf)
    rows[:, BOX_LO:BOX_LO + 3] = np.minimum(a, b)
    rows[:, BOX_HI:BOX_HI + 3] = np.maximum(a, b)
    validate(rows)
    return rows


def planes(normals, distances, xf=None) -> np.ndarray:
    """Rows of POV-Ray planes ``plane {n, d}`` (n . p = d |n|, n normalised here)."""
    nrm = _vectors(normals, None, "normals")
    n = max(nrm.shape[0], np.size(distances))
    rows = _rows(n, PLANE, xf)
    rows[:, PLANE_N:PLANE_N + 3] = _unit(np.broadcast_to(nrm, (n, 3)), "plane normal")
    rows[:, PLANE_D] = _scalars(distances, n, "distances")
    validate(rows)
    return rows


def triangles(v0, v1, v2) -> np.ndarray:
    """Rows of triangles with corners v0, v1, v2 (each (n, 3)); outward is (v1 - v0) x
    (v2 - v0), as for a mesh face. Degenerate ones are valid and never hit."""
    a = _vectors(v0, None, "v0")
    n = a.shape[0]
    b, c = _vectors(v1, n, "v1"), _vectors(v2, n, "v2")
    rows = _rows(n, TRIANGLE, None)
    rows[:, TRI_V0:TRI_V0 + 3] = a
    rows[:, TRI_E1:TRI_E1 + 3] = b - a
    rows[:, TRI_E2:TRI_E2 + 3] = c - a
    validate(rows)
    return rows


def validate(rows: np.ndarray, n_xf: int | None = None) -> None:
    """Raise ValueError naming the first primitive whose row is not a valid primitive.

    Checks finiteness, known kinds, radii >= 0 (a cone's not both 0), hole < radius,
    unit axes and normals, positive cone lengths and transform indices: -1 or a row
    index < ``n_xf`` (any row when ``n_xf`` is None, as the builders do)."""
    rows = np.asarray(rows)
    if rows.ndim != 2 or rows.shape[1] != ROW or rows.dtype != np.float64:
        raise ValueError(f"primitives must be float64 (n, {ROW}), got {rows.dtype} {rows.shape}")
    k = rows[:, KIND]
    _first_bad(~np.isfinite(rows).all(axis=1), "parameter is NaN or infinite")
    _first_bad(~np.isin(k, (SPHERE, CONE, DISC, BOX, PLANE, TRIANGLE)), "unknown kind")
    xf = rows[:, XF]
    top = np.inf if n_xf is None else n_xf
    _first_bad((xf != np.floor(xf)) | (xf < -1) | (xf >= top), "transform index out of range")
    _first_bad((k == TRIANGLE) & (xf != -1), "a triangle is in world space (xf -1)")
    sph, con, dsc = k == SPHERE, k == CONE, k == DISC
    _first_bad(sph & ~(rows[:, SPHERE_R] > 0), "sphere radius must be > 0")
    r0, r1 = rows[:, CONE_R0], rows[:, CONE_R1]
    _first_bad(con & ((r0 < 0) | (r1 < 0)), "cone radius is negative")
    _first_bad(con & ~(r0 + r1 > 0), "cone radii are both 0")
    _first_bad(con & ~(rows[:, CONE_LEN] > 0), "cone p0 and p1 coincide")
    _first_bad(dsc & ~(rows[:, DISC_R] > rows[:, DISC_HOLE]), "disc radius must exceed its hole")
    _first_bad(dsc & (rows[:, DISC_HOLE] < 0), "disc hole is negative")
    for kind, col in ((CONE, CONE_AXIS), (DISC, DISC_N), (PLANE, PLANE_N)):
        unit = np.abs(np.linalg.norm(rows[:, col:col + 3], axis=1) - 1.0) < 1e-9
        _first_bad((k == kind) & ~unit, f"{KIND_NAMES[kind]} axis/normal is not a unit vector")
    box = k == BOX
    _first_bad(box & (rows[:, BOX_LO:BOX_LO + 3] > rows[:, BOX_HI:BOX_HI + 3]).any(axis=1),
               "box lo exceeds hi")
