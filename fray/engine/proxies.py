"""Proxy meshes of emitters that next-event estimation cannot sample in closed form:
emissive exact shapes other than plain spheres (boxes, discs, cones and cylinders, and
any of them, spheres included, under an affine map) and emissive implicit surfaces.

The path integrator samples a point uniformly in area on the proxy and shoots the
shadow ray at the true surface (`emitter_kernels`): the direction's density is the
proxy's, summed over every proxy crossing of the ray, so MIS stays unbiased whatever
the proxy is; the proxy only has to cover the true surface's projection to keep the
variance low. Every proxy here contains its surface: a box is its own 12 triangles
(exact), round shapes are circumscribed polygons (a circle of radius r inside the
N-gon of inradius r), an ellipsoid the image of a sphere's circumscribed polyhedron,
an implicit surface its marching-cubes mesh pushed outward by half a cell diagonal.
"""

from __future__ import annotations

import numpy as np

from . import layout as L
from . import quadric_layout as ql

__all__ = ["area_table", "proxy_table", "quadric_proxy", "implicit_proxy", "SEGMENTS",
           "IMPLICIT_DEPTH"]

SEGMENTS = 32  # sides of the polygons that stand for circles
IMPLICIT_DEPTH = 4  # octree depth of an implicit's proxy: 16 cells along its box


def _ring(c, u, v, r, n=SEGMENTS):
    """n points of the regular n-gon of inradius r (it contains the circle) round c."""
    a = 2 * np.pi * (np.arange(n) + 0.5) / n
    k = r / np.cos(np.pi / n)
    return c + k * (np.cos(a)[:, None] * u + np.sin(a)[:, None] * v)


def _basis(n):
    u = np.cross(n, (1.0, 0.0, 0.0) if abs(n[0]) < 0.9 else (0.0, 1.0, 0.0))
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


def _band(a, b):
    """Triangles of the closed strip between rings a and b (same length)."""
    a1, b1 = np.roll(a, -1, axis=0), np.roll(b, -1, axis=0)
    return np.concatenate([np.stack([a, a1, b1], 1), np.stack([a, b1, b], 1)])


def _fan(c, ring):
    return np.stack([np.broadcast_to(c, ring.shape), ring, np.roll(ring, -1, axis=0)], 1)


def _box(lo, hi):
    c = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                  for z in (lo[2], hi[2])])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4),
             (1, 5, 7, 3)]
    return np.array([[c[q[0]], c[q[k]], c[q[k + 1]]] for q in quads for k in (1, 2)])


def _disc(row):
    c, n = row[ql.DISC_C:ql.DISC_C + 3], row[ql.DISC_N:ql.DISC_N + 3]
    u, v = _basis(n)
    outer = _ring(c, u, v, row[ql.DISC_R])
    hole = row[ql.DISC_HOLE]
    if hole <= 0:
        return _fan(c, outer)
    a = 2 * np.pi * (np.arange(SEGMENTS) + 0.5) / SEGMENTS  # inscribed in the hole
    inner = c + hole * (np.cos(a)[:, None] * u + np.sin(a)[:, None] * v)
    return _band(inner, outer)


def _cone(row):
    p0, axis = row[ql.CONE_P0:ql.CONE_P0 + 3], row[ql.CONE_AXIS:ql.CONE_AXIS + 3]
    p1 = p0 + axis * row[ql.CONE_LEN]
    u, v = _basis(axis)
    r0, r1 = row[ql.CONE_R0], row[ql.CONE_R1]
    a, b = _ring(p0, u, v, r0), _ring(p1, u, v, r1)
    parts = [_band(a, b)]
    if int(row[ql.FLAGS]) & ql.CAPPED:
        parts += [_fan(p, ring) for p, ring, r in ((p0, a, r0), (p1, b, r1)) if r > 0]
    return np.concatenate(parts)


def _sphere(row):
    """A UV sphere's polyhedron scaled until every face plane is at least r from the
    centre (it then contains the sphere)."""
    c, r = row[ql.SPHERE_C:ql.SPHERE_C + 3], row[ql.SPHERE_R]
    rings, segs = SEGMENTS // 4, SEGMENTS // 2  # 224 triangles, 1.045x its area
    th = np.pi * np.arange(rings + 1) / rings
    ph = 2 * np.pi * np.arange(segs) / segs
    pts = np.stack([np.sin(th)[:, None] * np.cos(ph), np.sin(th)[:, None] * np.sin(ph),
                    np.broadcast_to(np.cos(th)[:, None], (rings + 1, segs))], -1)
    tri = np.concatenate([_band(pts[i], pts[i + 1]) for i in range(rings)])
    nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    keep = np.linalg.norm(nrm, axis=1) > 1e-12  # the poles' degenerate halves
    tri, nrm = tri[keep], nrm[keep]
    dist = np.abs(np.einsum("ij,ij->i", nrm, tri[:, 0])) / np.linalg.norm(nrm, axis=1)
    return c + tri * (r / dist.min())


_LOCAL = {ql.BOX: lambda row: _box(row[ql.BOX_LO:ql.BOX_LO + 3], row[ql.BOX_HI:ql.BOX_HI + 3]),
          ql.DISC: _disc, ql.CONE: _cone, ql.SPHERE: _sphere}


def quadric_proxy(row, xforms):
    """(m, 3, 3) triangles containing quadric row `row` (in world space, its affine map
    applied), and whether the shape is closed (emits from one side into the world);
    None for a plane (unbounded: BSDF samples alone find its emission)."""
    kind = int(row[ql.KIND])
    if kind not in _LOCAL:
        return None
    tri = _LOCAL[kind](row)
    xf = int(row[ql.XF])
    if xf >= 0:
        m = xforms[xf].reshape(3, 4)
        tri = tri @ m[:, :3].T + m[:, 3]
    closed = kind in (ql.BOX, ql.SPHERE) or (kind == ql.CONE and int(row[ql.FLAGS]) & ql.CAPPED)
    return _nondegenerate(tri), bool(closed)


def implicit_proxy(surface, depth=IMPLICIT_DEPTH):
    """(m, 3, 3) triangles of an `ImplicitSurface`'s F = 0 by marching cubes at `depth`
    over its box, each vertex pushed outward along the field's normal by half a leaf
    cell's diagonal (a margin for the polygonizer's error); None if there is none."""
    from ..polygonize import PolygonizeError, polygonize_tapes, root_cube

    try:
        poly = polygonize_tapes(surface.value_tape, surface.grad_tape,
                                (surface.lo, surface.hi), depth, method="cubes")
    except PolygonizeError:
        return None
    if poly.is_empty:
        return None
    _, side = root_cube((surface.lo, surface.hi), depth)
    pad = 0.5 * np.sqrt(3.0) * side / 2**depth
    v = poly.vertices + pad * poly.normals
    return _nondegenerate(v[poly.faces])


def _nondegenerate(tri):
    area = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    return np.ascontiguousarray(tri[area > 1e-12 * max(area.max(initial=0.0), 1e-300)])


def area_table(v):
    """The emitter triangle table (layout.TRI_*) of triangles v (m, 3, 3), and its area."""
    t = np.empty((len(v), L.TRI_WIDTH))
    t[:, L.TRI_V0:L.TRI_V0 + 3] = v[:, 0]
    t[:, L.TRI_EDGE1:L.TRI_EDGE1 + 3] = v[:, 1] - v[:, 0]
    t[:, L.TRI_EDGE2:L.TRI_EDGE2 + 3] = v[:, 2] - v[:, 0]
    area = 0.5 * np.linalg.norm(np.cross(t[:, 3:6], t[:, 6:9]), axis=1)
    total = area.sum()
    if total > 0:
        t[:, L.TRI_CDF] = np.cumsum(area) / total
        t[-1, L.TRI_CDF] = 1.0
    return t, total


def proxy_table(v, first):
    """(rows, triangles, area) of a proxy light whose rows start at row `first` of the
    emitter triangle table: its triangles (area table, in the BVH's leaf order) then the
    BVH's nodes depth-first with skip links (layout.PROXY_*), so that `emitter_kernels`
    walks it without a stack."""
    from .bvh import BVH
    from .bvh_kernels import BOX, CHILD, COUNT

    lo, hi = v.min(axis=1), v.max(axis=1)
    pad = 1e-9 * float(np.abs(v).max(initial=1.0))
    bvh = BVH(lo - pad, hi + pad)
    t, total = area_table(v[bvh.order])
    nodes = bvh.nodes
    leaf = nodes[:, COUNT] > 0
    child = nodes[:, CHILD].astype(np.int64)
    size = np.ones(len(nodes), np.int64)
    for k in range(len(nodes) - 1, -1, -1):  # children come after their parent
        if not leaf[k]:
            size[k] += size[child[k]] + size[child[k] + 1]
    pre, stack = [], [0]
    while stack:
        k = stack.pop()
        pre.append(k)
        if not leaf[k]:
            stack += [child[k] + 1, child[k]]
    pre = np.array(pre)
    at = np.empty(len(nodes), np.int64)
    at[pre] = np.arange(len(pre))
    base = first + len(t)
    rows = np.zeros((len(nodes), L.TRI_WIDTH))
    rows[:, L.PROXY_LO:L.PROXY_LO + 3] = nodes[pre, BOX:BOX + 3]
    rows[:, L.PROXY_HI:L.PROXY_HI + 3] = nodes[pre, BOX + 3:BOX + 6]
    rows[:, L.PROXY_SKIP] = base + at[pre] + size[pre]
    rows[:, L.PROXY_FIRST] = np.where(leaf[pre], first + child[pre], -1)
    rows[:, L.PROXY_COUNT] = np.where(leaf[pre], nodes[pre, COUNT], 0)
    return np.concatenate([t, rows]), len(t), total
