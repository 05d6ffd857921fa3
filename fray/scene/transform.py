"""4x4 affine transforms, named for what they do; composed right to left like POV-Ray's
`object { ... rotate ... translate ... }` read top to bottom (each new one applies last).

Also the axis-aligned box helpers every layer shares (a field's bounds, an implicit
object's box, the world box of a transformed one): one rule, lo < hi on every axis,
because the tracer clips rays to the box and a flat box holds nothing to see.
"""

from __future__ import annotations

import numpy as np

__all__ = ["identity", "translation", "rotation", "rotation_matrix", "scaling", "apply_points",
           "apply_vectors", "apply_normals", "check_box", "transform_box"]


def identity() -> np.ndarray:
    return np.eye(4)


def translation(v) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = np.asarray(v, dtype=np.float64)
    return m


def rotation_matrix(axis, degrees: float) -> np.ndarray:
    """The 3x3 right-handed rotation by `degrees` about `axis` (Rodrigues' formula)."""
    k = np.asarray(axis, dtype=np.float64)
    n = np.linalg.norm(k)
    if n == 0:
        raise ValueError("rotation axis has zero length")
    k = k / n
    a = np.radians(degrees)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * (K @ K)


def rotation(axis, degrees: float) -> np.ndarray:
    """Right-handed rotation by `degrees` about `axis` through the origin."""
    m = np.eye(4)
    m[:3, :3] = rotation_matrix(axis, degrees)
    return m


def scaling(s) -> np.ndarray:
    s = np.broadcast_to(np.asarray(s, dtype=np.float64), (3,))
    if np.any(s == 0):
        raise ValueError("scale factors must be non-zero")
    return np.diag([*s, 1.0])


def apply_points(m, p):
    p = np.asarray(p, dtype=np.float64)
    return p @ m[:3, :3].T + m[:3, 3]


def apply_vectors(m, v):
    return np.asarray(v, dtype=np.float64) @ m[:3, :3].T


def apply_normals(m, n):
    inv_t = np.linalg.inv(m[:3, :3]).T
    out = np.asarray(n, dtype=np.float64) @ inv_t.T
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def check_box(box, what: str = "bounds"):
    """((x0, y0, z0), (x1, y1, z1)) as float tuples, finite with lo < hi on every axis."""
    try:
        lo, hi = box
        lo, hi = tuple(float(c) for c in lo), tuple(float(c) for c in hi)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be ((x0, y0, z0), (x1, y1, z1)), got {box!r}") from None
    if len(lo) != 3 or len(hi) != 3:
        raise ValueError(f"{what} must have two 3-vectors, got {box!r}")
    if not all(np.isfinite(lo + hi)) or not all(a < b for a, b in zip(lo, hi, strict=True)):
        raise ValueError(f"{what} need finite corners with lo < hi on every axis, got {box!r}")
    return lo, hi


def transform_box(m, lo, hi):
    """World box of the transformed box lo..hi (its 8 corners)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    c = apply_points(m, corners)
    return c.min(axis=0), c.max(axis=0)
