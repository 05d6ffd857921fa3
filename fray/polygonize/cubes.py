"""Marching cubes on the octree's leaves, from a case table built here, and the edge crossings
that it and dual contouring share.

The table is derived, not typed in: on every cube face the crossing edges
are joined into segments (an ambiguous face, inside corners diagonal, always
cuts off each inside corner, a rule that depends on the face alone, so the
two cubes sharing a face agree and the mesh has no cracks); each segment is
directed by the surface normal (t = n x face normal), the segments chain
into loops, and each loop is triangulated without a chord between two edges
of an ambiguous face, the only chord another cube could also draw.  So every
mesh edge is in exactly two triangles: watertight and manifold by
construction for closed surfaces.  A crossing edge is named globally by
`key(low corner) * 8 + axis bit` (as in `tetra`), found once per edge by one
hash pass over the cells' crossing edges, and its root refined on the field.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kernels import dedupe
from .leaf_kernels import edge_ends, fill_crossings, fill_faces, sign_change_cells
from .octree import _OFFSETS, Level
from .tetra import refine_roots

__all__ = ["CUBE_EDGES", "CASES", "Crossings", "crossings", "march_cubes", "ROOT_TOL"]

ROOT_TOL = 1e-10  # a batch of roots stops once |F| <= ROOT_TOL (|f0| + |f1|) everywhere

# The 12 cube edges (low corner, high corner), x edges first; corner bits: 1 = x, 2 = y, 4 = z.
CUBE_EDGES = np.array([(a, a | 1 << ax) for ax in range(3) for a in range(8) if not a >> ax & 1],
                      dtype=np.int64)


def _faces():
    """The 6 faces: (outward normal, 4 corners in cyclic order, the 4 edges between them)."""
    index = {tuple(e): i for i, e in enumerate(CUBE_EDGES.tolist())}
    out = []
    for ax in range(3):
        a1, a2 = (ax + 1) % 3, (ax + 2) % 3
        for side in (0, 1):
            q = [side << ax | u << a1 | v << a2 for u, v in ((0, 0), (1, 0), (1, 1), (0, 1))]
            e = [index[tuple(sorted((q[i], q[(i + 1) % 4])))] for i in range(4)]
            normal = np.zeros(3)
            normal[ax] = 1.0 if side else -1.0
            out.append((normal, q, e))
    return out


def _segments(mask, faces, mid):
    """Directed segments (edge from, edge to) on the faces, and the unjoined ambiguous pairs."""
    inside = [bool(mask >> c & 1) for c in range(8)]
    segs, bad = [], set()
    for normal, q, e in faces:
        cross = [i for i in range(4) if inside[q[i]] != inside[q[(i + 1) % 4]]]
        pairs = []
        if len(cross) == 2:
            ins = [_OFFSETS[c] for c in q if inside[c]]
            outs = [_OFFSETS[c] for c in q if not inside[c]]
            n = np.mean(outs, axis=0) - np.mean(ins, axis=0)
            pairs.append((e[cross[0]], e[cross[1]], n))
        elif len(cross) == 4:  # cut off each inside corner q[i]: edges e[i - 1] and e[i]
            for i in range(4):
                if inside[q[i]]:
                    a, b = e[i - 1], e[i]
                    pairs.append((a, b, 0.5 * (mid[a] + mid[b]) - _OFFSETS[q[i]]))
            (a0, b0, _), (a1, b1, _) = pairs
            bad |= {frozenset(p) for p in ((a0, a1), (a0, b1), (b0, a1), (b0, b1))}
        for a, b, n in pairs:
            t = np.cross(n, normal)
            segs.append((a, b) if np.dot(mid[b] - mid[a], t) > 0 else (b, a))
    return segs, bad


def _triangulate(loop, bad):
    """A fan over a loop (a polygon of edge ids) with no chord in `bad` (one exists for all
    256 cases: loops have at most 7 edges)."""
    k = len(loop)
    for s in range(k):
        fan = loop[s:] + loop[:s]
        if not any(frozenset((fan[0], fan[j])) in bad for j in range(2, k - 1)):
            return [(fan[0], fan[j], fan[j + 1]) for j in range(1, k - 1)]
    raise AssertionError(f"no fan over {loop} avoids the chords {bad}")


def _case_table():
    """(triangles (256, T, 3) of local edges, -1 padded; crossing edges (256, 12) in slot
    order, -1 padded; slot of each local edge (256, 12), -1 where it does not cross)."""
    faces = _faces()
    mid = 0.5 * (_OFFSETS[CUBE_EDGES[:, 0]] + _OFFSETS[CUBE_EDGES[:, 1]])
    tri_lists, used = [], np.full((256, 12), -1, dtype=np.int64)
    slot = np.full((256, 12), -1, dtype=np.int64)
    for mask in range(256):
        segs, bad = _segments(mask, faces, mid)
        nxt = dict(segs)
        if len(nxt) != len(segs) or sorted(nxt) != sorted(nxt.values()):
            raise AssertionError(f"case {mask}: segments do not chain into loops")
        tris, seen = [], set()
        for start in sorted(nxt):
            if start in seen:
                continue
            loop, e = [], start
            while e not in seen:
                seen.add(e)
                loop.append(e)
                e = nxt[e]
            tris += _triangulate(loop, bad)
        cross = sorted(nxt)
        used[mask, :len(cross)] = cross
        slot[mask, cross] = np.arange(len(cross))
        tri_lists.append(tris)
    t = max(len(x) for x in tri_lists)
    table = np.full((256, t, 3), -1, dtype=np.int64)
    for mask, tris in enumerate(tri_lists):
        if tris:
            table[mask, :len(tris)] = tris
    return table, used, slot


CASES, _USED, _SLOT = _case_table()
_NTRI = (CASES[:, :, 0] >= 0).sum(axis=1)
_NEDGE = (_USED >= 0).sum(axis=1)


@dataclass(frozen=True, eq=False)
class Crossings:
    """The sign-changing cube edges of the leaves, each found once, with its root on F = 0.

    Instance k is crossing edge number k of some cell (cells in order, each
    cell's edges in its case's slot order): `cell[k]`, `local[k]` (0..11),
    `edge[k]` the unique edge it is; `offsets` the cells' first instances.
    """

    leaves: Level
    mask: np.ndarray  # (m,) int64, bit c set where corner c is inside (F < 0)
    offsets: np.ndarray  # (m + 1,)
    cell: np.ndarray
    local: np.ndarray
    edge: np.ndarray
    first: np.ndarray  # (u,) an instance of each unique edge
    roots: np.ndarray  # (u, 3)
    low_inside: np.ndarray  # (u,) bool: F < 0 at the edge's low end


def crossings(tape, parents: Level, iters=8) -> Crossings:
    """The crossing edges of the children of `parents`: corner values on each parent's child
    lattice, one hash pass, refined roots.  Only children whose corners change sign are
    kept as leaves (no others hold a crossing edge)."""
    h = 0.5 * parents.h
    idx, cval, mask = sign_change_cells(tape, parents.origin, h, parents.idx)
    leaves = Level(parents.n + 1, idx, parents.origin, h)
    m = leaves.count
    offsets = np.zeros(m + 1, dtype=np.int64)
    np.cumsum(_NEDGE[mask], out=offsets[1:])
    n = int(offsets[-1])
    cell, local, key = (np.empty(n, dtype=np.int64) for _ in range(3))
    fill_crossings(leaves.idx, mask, offsets, _USED, CUBE_EDGES, 2 ** leaves.n + 1, cell, local,
                   key)
    _, edge, first = dedupe(key, n // 3)  # ~4 cells share a crossing edge
    u = len(first)
    p0, p1 = np.empty((u, 3)), np.empty((u, 3))
    f0, f1 = np.empty(u), np.empty(u)
    low_inside = np.empty(u, dtype=np.bool_)
    edge_ends(first, cell, local, CUBE_EDGES, leaves.idx, cval, leaves.origin, leaves.h,
              p0, p1, f0, f1, low_inside)
    roots = refine_roots(tape, p0, p1, f0, f1, iters, ROOT_TOL)
    return Crossings(leaves, mask, offsets, cell, local, edge, first, roots, low_inside)


def march_cubes(tape, parents: Level, iters=8):
    """Triangles of F = 0 in the children of `parents`: (vertices (n, 3), faces (m, 3) int64),
    wound counter-clockwise seen from outside (F > 0); one vertex per crossing edge."""
    x = crossings(tape, parents, iters)
    leaves = x.leaves
    tstart = np.zeros(leaves.count + 1, dtype=np.int64)
    np.cumsum(_NTRI[x.mask], out=tstart[1:])
    faces = np.empty((int(tstart[-1]), 3), dtype=np.int64)
    fill_faces(x.mask, x.offsets, tstart, CASES, _SLOT, x.edge, faces)
    return x.roots, faces
