"""Mesh primitives: triangles, quads, planes, boxes, spheres, cylinders and cones.

All are right-handed with y up, wind counter-clockwise seen from outside (so face
normals point outward) and carry per-vertex normals and uv. Curved surfaces get
smooth analytic normals; flat parts (box faces, cone caps) get their own vertices
so their normals stay flat.  Arguments are POV-Ray's (sphere{center, r},
cylinder{p0, p1, r}, plane{normal, offset}, ...), the same as fray.fields'.
"""

from __future__ import annotations

import numbers

import numpy as np

from fray._compat import deprecated
from fray.expr.vec import as_vec3
from fray.geometry.mesh import Mesh
from fray.scene.transform import check_box

__all__ = ["triangle", "quad", "plane", "box", "sphere", "cylinder", "cone"]


def _basis(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors (t, b) with (t, b, axis) right-handed: t x b = axis.

    For axis = +y this gives t = +x, b = -z, so maps keep x to the right.
    """
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    b = np.cross(axis, helper)
    b /= np.linalg.norm(b)
    t = np.cross(b, axis)
    return t, b


def _flat(vertices: np.ndarray, faces, uv, name: str) -> Mesh:
    """A mesh whose vertices all share the normal of its first face."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    n = np.cross(v[f[0, 1]] - v[f[0, 0]], v[f[0, 2]] - v[f[0, 0]])
    length = np.linalg.norm(n)
    if not length > 1e-300:
        raise ValueError(f"{name}: degenerate (zero area)")
    return Mesh(v, f, np.broadcast_to(n / length, v.shape), uv, name=name)


def triangle(a, b, c, name: str = "triangle") -> Mesh:
    """One flat triangle; its front side is where a, b, c appear counter-clockwise."""
    v = np.stack([as_vec3(a, "a"), as_vec3(b, "b"), as_vec3(c, "c")])
    return _flat(v, [[0, 1, 2]], [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], name)


def quad(p0, p1, p2, p3, name: str = "quad") -> Mesh:
    """A flat quad p0 p1 p2 p3 (counter-clockwise from the front) as two triangles.

    The normal is that of the diagonals, so a slightly non-planar quad still shades as
    one face. uv runs (0,0) (1,0) (1,1) (0,1) around the corners.
    """
    v = np.stack([as_vec3(p, f"p{i}") for i, p in enumerate((p0, p1, p2, p3))])
    n = np.cross(v[2] - v[0], v[3] - v[1])
    length = np.linalg.norm(n)
    if not length > 1e-300:
        raise ValueError(f"{name}: degenerate (zero area)")
    uv = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    return Mesh(v, [[0, 1, 2], [0, 2, 3]], np.broadcast_to(n / length, (4, 3)), uv, name=name)


def plane(normal=(0.0, 1.0, 0.0), offset: float = 0.0, size: float = 100.0,
          name: str = "plane", *, center=None) -> Mesh:
    """POV-Ray's plane{normal, offset} (the points p with n.p = offset, n normalised) as a
    square of side ``size`` centred at offset * n, facing ``normal``.

    The same arguments as `fray.fields.plane`.  Kept finite because a BVH needs
    bounds; make it large compared with the scene.  0.1's spelling plane(center,
    normal) (a vector second) or ``center=`` (a point of the plane, then also the
    square's centre) still works, with a DeprecationWarning.
    """
    if not isinstance(offset, numbers.Real):  # 0.1's positional plane(center, normal, ...)
        deprecated("fray.geometry.primitives.plane(center, normal): write plane(normal, offset)")
        normal, center = offset, normal
    n = as_vec3(normal, "normal")
    length = np.linalg.norm(n)
    if not length > 0 or not size > 0:
        raise ValueError(f"{name}: needs a non-zero normal and size > 0")
    n = n / length
    if center is not None:
        deprecated("fray.geometry.primitives.plane(center=c): write plane(normal, offset)")
        c = as_vec3(center, "center")
    else:
        c = float(offset) * n
    t, b = _basis(n)
    h = 0.5 * float(size)
    return quad(c - h * t - h * b, c + h * t - h * b, c + h * t + h * b, c - h * t + h * b,
                name=name)


def box(lo, hi, name: str = "box") -> Mesh:
    """An axis-aligned box, flat-shaded: 24 vertices (4 per face), 12 triangles."""
    lo, hi = (np.array(c) for c in check_box((lo, hi), f"{name}: corners"))
    corners = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.float64)
    vertices = np.empty((6, 4, 3))
    normals = np.zeros((6, 4, 3))
    for k in range(6):  # six faces, not a per-vertex loop
        axis, side = divmod(k, 2)
        # Tangent axes with e_ua x e_va = +e_axis; swapped on the low side, so the
        # corners wind counter-clockwise seen from outside either way.
        ua, va = (axis + 1) % 3, (axis + 2) % 3
        if side == 0:
            ua, va = va, ua
        vertices[k, :, axis] = hi[axis] if side else lo[axis]
        vertices[k, :, ua] = lo[ua] + corners[:, 0] * (hi[ua] - lo[ua])
        vertices[k, :, va] = lo[va] + corners[:, 1] * (hi[va] - lo[va])
        normals[k, :, axis] = 1.0 if side else -1.0
    base = 4 * np.arange(6)[:, None]
    tri = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]], axis=1).reshape(12, 3)
    uv = np.tile(corners, (6, 1))
    return Mesh(vertices.reshape(24, 3), tri, normals.reshape(24, 3), uv, name=name)


def _grid_faces(rows: int, cols: int, start: int = 0) -> np.ndarray:
    """Two triangles per cell of a (rows+1) x (cols+1) vertex grid, row-major.

    Row r+1 is "up" from row r and column c+1 is counter-clockwise from column c.
    """
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    a = start + r * (cols + 1) + c
    b, d = a + 1, a + cols + 1
    e = d + 1
    return np.stack([np.stack([a, b, e], -1), np.stack([a, e, d], -1)], axis=2).reshape(-1, 3)


def sphere(center=(0.0, 0.0, 0.0), radius: float = 1.0, segments: int = 64, rings: int = 32,
           name: str = "sphere") -> Mesh:
    """A UV sphere with exact radial normals; 2 * segments * (rings - 1) triangles.

    The poles are welded in position but split into one vertex per segment (uv u at
    the segment's middle), so the pole rows are fans of real triangles rather than
    degenerate quads, and texture coordinates don't shear there. The seam column
    is duplicated so u runs 0 to 1.
    """
    c = as_vec3(center, "center")
    if not radius > 0 or segments < 3 or rings < 2:
        raise ValueError(f"{name}: needs radius > 0, segments >= 3, rings >= 2")
    # Interior rings: i = 1 .. rings-1 from the bottom; v = i / rings.
    v_int = np.arange(1, rings) / rings
    u_col = np.arange(segments + 1) / segments
    theta = np.pi * (1.0 - v_int)  # polar angle from +y
    phi = 2.0 * np.pi * u_col
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    # x = sin cos, z = -sin sin: phi turns counter-clockwise seen from +y.
    grid = np.stack(
        np.broadcast_arrays(st * np.cos(phi), ct, -st * np.sin(phi)), axis=-1
    ).reshape(-1, 3)
    uv_grid = np.stack(np.broadcast_arrays(u_col[None, :], v_int[:, None]), -1).reshape(-1, 2)
    n_grid = grid.shape[0]
    u_mid = (np.arange(segments) + 0.5) / segments
    south = np.tile([0.0, -1.0, 0.0], (segments, 1))
    north = np.tile([0.0, 1.0, 0.0], (segments, 1))
    unit = np.concatenate([grid, south, north])
    uv = np.concatenate([uv_grid, np.stack([u_mid, np.zeros(segments)], -1),
                         np.stack([u_mid, np.ones(segments)], -1)])
    j = np.arange(segments)
    top = (rings - 2) * (segments + 1)  # first vertex of the top interior ring
    south_f = np.stack([n_grid + j, j + 1, j], -1)
    north_f = np.stack([top + j, top + j + 1, n_grid + segments + j], -1)
    faces = np.concatenate([south_f, _grid_faces(rings - 2, segments), north_f])
    return Mesh(c + radius * unit, faces, unit, uv, name=name)


def cylinder(p0, p1, radius: float, segments: int = 64, caps: bool = True,
             name: str = "cylinder") -> Mesh:
    """A cylinder from p0 to p1: `cone` with equal radii."""
    return cone(p0, radius, p1, radius, segments=segments, caps=caps, name=name)


def _disc(center, axis, t, b, r, segments, flip, name) -> Mesh:
    """A flat disc of the side's ring of vertices: a fan around one centre vertex.

    Faces ``+axis`` (with t x b = axis), or ``-axis`` when ``flip``; the ring is the
    same either way so the cap meets the side without cracks.
    """
    phi = 2.0 * np.pi * np.arange(segments) / segments
    cphi, sphi = np.cos(phi)[:, None], np.sin(phi)[:, None]
    ring = center + r * (cphi * t + sphi * b)
    vertices = np.concatenate([center[None, :], ring])
    uv = np.concatenate([[[0.5, 0.5]], 0.5 + 0.5 * np.concatenate([cphi, sphi], 1)])
    j = np.arange(segments)
    nxt = 1 + (j + 1) % segments
    a, c = (nxt, 1 + j) if flip else (1 + j, nxt)
    faces = np.stack([np.zeros(segments, np.int64), a, c], -1)
    normal = -axis if flip else axis
    return Mesh(vertices, faces, np.broadcast_to(normal, vertices.shape), uv, name=name)


def cone(p0, r0: float, p1, r1: float, segments: int = 64, caps: bool = True,
         name: str = "cone") -> Mesh:
    """POV-Ray's ``cone { p0, r0, p1, r1 }``: a frustum from radius r0 at p0 to r1 at p1.

    Either radius may be 0 (an apex). Side normals are smooth and tilted by the slope,
    ``normalize(h * radial + (r0 - r1) * axis)``; at an apex each segment gets its own
    vertex with its own slope normal, so the tip shades like the side. Caps (unless
    ``caps=False``, POV-Ray's ``open``) are flat discs with flat normals. Side uv: u
    around from the basis tangent, v from 0 at p0 to 1 at p1.
    """
    p0, p1 = as_vec3(p0, "p0"), as_vec3(p1, "p1")
    r0, r1 = float(r0), float(r1)
    axis = p1 - p0
    h = float(np.linalg.norm(axis))
    if not h > 0:
        raise ValueError(f"{name}: p0 and p1 coincide")
    if not (r0 >= 0 and r1 >= 0 and r0 + r1 > 0 and np.isfinite(r0 + r1)):
        raise ValueError(f"{name}: radii must be >= 0 and not both 0, got {r0}, {r1}")
    if segments < 3:
        raise ValueError(f"{name}: needs segments >= 3")
    axis = axis / h
    t, b = _basis(axis)

    def ring(u, p, r):
        phi = 2.0 * np.pi * u
        radial = np.cos(phi)[:, None] * t + np.sin(phi)[:, None] * b
        n = h * radial + (r0 - r1) * axis
        return p + r * radial, n / np.linalg.norm(n, axis=1, keepdims=True)

    u_col = np.arange(segments + 1) / segments
    u_mid = (np.arange(segments) + 0.5) / segments
    # An apex ring is split per segment, like a sphere pole.
    u0 = u_mid if r0 == 0 else u_col
    u1 = u_mid if r1 == 0 else u_col
    v0, n0 = ring(u0, p0, r0)
    v1, n1 = ring(u1, p1, r1)
    j = np.arange(segments)
    k = len(u0)
    if r0 == 0:
        faces = np.stack([j, k + j + 1, k + j], -1)
    elif r1 == 0:
        faces = np.stack([j, j + 1, k + j], -1)
    else:
        faces = _grid_faces(1, segments)
    uv = np.concatenate([np.stack([u0, np.zeros(k)], -1),
                         np.stack([u1, np.ones(len(u1))], -1)])
    parts = [Mesh(np.concatenate([v0, v1]), faces, np.concatenate([n0, n1]), uv, name=name)]
    if caps and r0 > 0:
        parts.append(_disc(p0, axis, t, b, r0, segments, True, name))
    if caps and r1 > 0:
        parts.append(_disc(p1, axis, t, b, r1, segments, False, name))
    return Mesh.concat(parts, name=name)
