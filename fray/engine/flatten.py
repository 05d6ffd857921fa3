"""The group tree as flat data: leaves in tree order, and exact shapes as quadric rows.

The walk is iterative (an explicit stack of frames), so a scene's own recursion depth is
not limited by Python's; a group met again while it is still open (a group inside
itself) is an error naming its path. Paths are only spelled out for errors: a leaf's
path is found again by walking the tree a second time up to it, so the happy path keeps
no per-leaf strings.

Analytic shapes (`fray.shapes`) are collected as Python floats, one list per kind, and
turned into `quadric_layout` rows by one NumPy pass per kind. A leaf's similarity
transform (rotation, translation, uniform scale, even mirrored) is folded into the
shape's parameters; any other affine map goes to the quadric table's transform path.
"""

from __future__ import annotations

import numpy as np

from ..scene.objects import Group
from ..shapes import Box, Cone, Disc, Plane, Sphere
from . import quadric_layout as ql

__all__ = ["walk", "leaf_path", "Quadrics"]


def walk(objects):
    """Yield (leaf, world matrix or None for the identity, stack) for every leaf, in tree
    order; ``stack`` (the walker's frames, valid during the yield) names its path."""
    stack = [[tuple(objects), 0, None, None]]  # children, next index, matrix, group
    active = set()
    while stack:
        fr = stack[-1]
        ch, i = fr[0], fr[1]
        if i == len(ch):
            stack.pop()
            if fr[3] is not None:
                active.discard(id(fr[3]))
            continue
        fr[1] = i + 1
        it = ch[i]
        m = fr[2]
        t = getattr(it, "transform", None)
        if t is not None:
            m = t if m is None else m @ t
        if isinstance(it, Group):
            if id(it) in active:
                raise ValueError(f"{path(objects, stack)}: group contains itself")
            active.add(id(it))
            stack.append([it.children, 0, m, it])
        else:
            yield it, m, stack


def path(objects, stack) -> str:
    """`name[2][0][1]` of the item the walker just took (each frame's index minus one)."""
    top = stack[0][1] - 1
    root = getattr(objects[top], "name", None) or f"objects[{top}]"
    return root + "".join(f"[{fr[1] - 1}]" for fr in stack[1:])


def leaf_path(objects, k: int) -> str:
    """The path of leaf number ``k`` of the walk."""
    objects = tuple(objects)
    for j, (_, _, stack) in enumerate(walk(objects)):
        if j == k:
            return path(objects, stack)
    return f"object {k}"


# Floats per shape in the collection lists.
_WIDTH = {Sphere: 4, Cone: 9, Disc: 8, Box: 6, Plane: 4}


def _bad(label, tests):
    """First (index, message) failing one of ``tests`` [(mask, message)], or None."""
    for mask, msg in tests:
        if mask.any():
            return int(np.argmax(mask)), f"{label} {msg}"
    return None


class Quadrics:
    """Collects analytic leaves (`add`), then `rows()` makes the quadric table."""

    def __init__(self) -> None:
        self.data = {k: [] for k in _WIDTH}
        self.oids = {k: [] for k in _WIDTH}
        self.xfs = {k: [] for k in _WIDTH}  # (index within kind, 4x4 matrix)

    def add(self, shape, m, oid: int) -> None:
        kind = type(shape)
        d = self.data[kind]
        if m is not None:
            self.xfs[kind].append((len(self.oids[kind]), m))
        self.oids[kind].append(oid)
        if kind is Sphere:
            d.extend(shape.center)
            d.append(shape.radius)
        elif kind is Cone:
            d.extend(shape.p0)
            d.append(shape.r0)
            d.extend(shape.p1)
            d.append(shape.r1)
            d.append(0.0 if shape.open else 1.0)
        elif kind is Disc:
            d.extend(shape.center)
            d.extend(shape.normal)
            d.append(shape.radius)
            d.append(shape.hole)
        elif kind is Box:
            d.extend(shape.lo)
            d.extend(shape.hi)
        else:
            d.extend(shape.normal)
            d.append(shape.offset)

    def __len__(self) -> int:
        return sum(len(v) for v in self.oids.values())

    def rows(self):
        """(rows (n, ROW), xforms (m, 12), object id per row); raises ValueError
        ("object <oid>: message") for the first bad shape of a kind."""
        rows, oids, xforms = [], [], []
        for kind, width in _WIDTH.items():
            if not self.oids[kind]:
                continue
            a = np.array(self.data[kind], dtype=np.float64).reshape(-1, width)
            oid = np.array(self.oids[kind], dtype=np.int64)
            bad = _check(kind, a)
            if bad is not None:
                raise ValueError(f"object {int(oid[bad[0]])}: {bad[1]}")
            xf = np.full(len(a), -1.0)
            if self.xfs[kind]:
                _transform(kind, a, xf, self.xfs[kind], sum(len(x) for x in xforms), xforms,
                           oid)
            rows.append(_rows(kind, a, xf))
            oids.append(oid)
        if not rows:
            return np.zeros((0, ql.ROW)), np.zeros((0, ql.XF_WIDTH)), np.zeros(0, np.int32)
        xf_table = np.concatenate(xforms) if xforms else np.zeros((0, ql.XF_WIDTH))
        return (np.concatenate(rows), xf_table,
                np.concatenate(oids).astype(np.int32))


def _check(kind, a):
    fin = ~np.isfinite(a)
    if kind is Sphere:
        r = a[:, 3]
        return _bad("sphere", [(fin[:, :3].any(1), "center is NaN or infinite"),
                               (np.isnan(r), "radius is NaN"), (~(r > 0), "radius must be > 0"),
                               (np.isinf(r), "radius is infinite")])
    if kind is Cone:
        r0, r1 = a[:, 3], a[:, 7]
        same = (a[:, 0:3] == a[:, 4:7]).all(1)
        return _bad("cone", [(fin[:, [0, 1, 2, 4, 5, 6]].any(1), "end point is NaN or infinite"),
                             (np.isnan(r0) | np.isnan(r1), "radius is NaN"),
                             (np.isinf(r0) | np.isinf(r1), "radius is infinite"),
                             ((r0 < 0) | (r1 < 0), "radius is negative"),
                             (~(r0 + r1 > 0), "radii are both 0"),
                             (same, "p0 and p1 coincide")])
    if kind is Disc:
        return _bad("disc", [(fin.any(1), "parameter is NaN or infinite"),
                             (~(np.abs(a[:, 3:6]).max(1) > 0), "normal is zero"),
                             (a[:, 7] < 0, "hole is negative"),
                             (~(a[:, 6] > a[:, 7]), "radius must exceed its hole")])
    if kind is Box:
        return _bad("box", [(fin.any(1), "corner is NaN or infinite"),
                            ((a[:, 0:3] == a[:, 3:6]).any(1), "is flat")])
    return _bad("plane", [(fin.any(1), "parameter is NaN or infinite"),
                          (~(np.abs(a[:, 0:3]).max(1) > 0), "normal is zero")])


def _similarity(lin):
    """Per matrix: uniform scale s (> 0) if lin is s times an orthogonal matrix, else 0."""
    g = np.einsum("kji,kjl->kil", lin, lin)  # lin^T lin
    s2 = np.trace(g, axis1=1, axis2=2) / 3.0
    ok = np.abs(g - s2[:, None, None] * np.eye(3)).max(axis=(1, 2)) <= 1e-12 * s2
    return np.where(ok, np.sqrt(s2), 0.0)


def _transform(kind, a, xf, items, first_xf, xforms, oid) -> None:
    """Apply each leaf's world matrix to its shape: in the parameters where the map is a
    similarity (and, for a box, axis-aligned), else by an affine-table row."""
    idx = np.array([i for i, _ in items], dtype=np.int64)
    ms = np.array([m for _, m in items], dtype=np.float64)
    bad = ~np.isfinite(ms).all(axis=(1, 2))
    if bad.any():
        raise ValueError(f"object {int(oid[idx[np.argmax(bad)]])}: transform is NaN or infinite")
    lin, shift = ms[:, :3, :3], ms[:, :3, 3]
    s = _similarity(lin)
    if kind is Box:
        diag = (np.abs(lin - lin * np.eye(3)).max(axis=(1, 2)) == 0)
        fold = diag
    else:
        fold = s > 0

    def pts(cols, k):
        p = a[idx[k]][:, cols]
        a[idx[k][:, None], cols] = np.einsum("kij,kj->ki", lin[k], p) + shift[k]

    def vecs(cols, k):
        v = a[idx[k]][:, cols]
        w = np.einsum("kij,kj->ki", lin[k], v) / s[k, None]
        a[idx[k][:, None], cols] = w

    k = np.flatnonzero(fold)
    if len(k):
        if kind is Sphere:
            pts([0, 1, 2], k)
            a[idx[k], 3] *= s[k]
        elif kind is Cone:
            pts([0, 1, 2], k)
            pts([4, 5, 6], k)
            a[idx[k], 3] *= s[k]
            a[idx[k], 7] *= s[k]
        elif kind is Disc:
            pts([0, 1, 2], k)
            vecs([3, 4, 5], k)
            a[idx[k], 6] *= s[k]
            a[idx[k], 7] *= s[k]
        elif kind is Box:
            pts([0, 1, 2], k)
            pts([3, 4, 5], k)
        else:  # plane n.p = d|n|: n' = R n, d' = s d + n'.t
            nrm = a[idx[k]][:, 0:3]
            nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
            vecs([0, 1, 2], k)
            n2 = np.einsum("kij,kj->ki", lin[k], nrm) / s[k, None]
            a[idx[k], 3] = s[k] * a[idx[k], 3] + np.einsum("ki,ki->k", n2, shift[k])
    k = np.flatnonzero(~fold)
    if len(k):
        xf[idx[k]] = first_xf + np.arange(len(k))
        xforms.append(ms[k, :3, :].reshape(-1, ql.XF_WIDTH))


def _rows(kind, a, xf):
    if kind is Sphere:
        return ql.spheres(a[:, 0:3], a[:, 3], xf=xf)
    if kind is Cone:
        return ql.cones(a[:, 0:3], a[:, 3], a[:, 4:7], a[:, 7], capped=a[:, 8], xf=xf)
    if kind is Disc:
        return ql.discs(a[:, 0:3], a[:, 3:6], a[:, 6], a[:, 7], xf=xf)
    if kind is Box:
        return ql.boxes(a[:, 0:3], a[:, 3:6], xf=xf)
    return ql.planes(a[:, 0:3], a[:, 3], xf=xf)
