"""Turn a parametric surface into a Mesh that Embree can trust.

The surface is evaluated once on a whole parameter grid (a numba tape when the
function traces, one NumPy call otherwise), normals are the cross product of
the exact partial derivatives, and the grid is then stitched: periodic seams
welded, poles collapsed, degenerate triangles dropped, closed surfaces wound
outward.  A `tolerance` picks the grid from the measured chord error instead.
"""

from __future__ import annotations

import math
import time

import numpy as np

from fray.expr import Vec, cross, derivative, trace_vector, var
from fray.expr.kernels import eval_points
from fray.expr.tape import compile_tape

from .mesh import Mesh
from .surfaces import Surface, _range

__all__ = ["tessellate"]

_WELD = 1e-8  # seam/pole tolerance, relative to the surface's extent
_DECLARED_WELD = 1e-5  # looser for directions the surface declares periodic
_DECLARED_POLE = 1e-2  # a declared pole row this small (relative) is collapsed too
_MAX_VERTICES = 16_000_000
_FD = 1e-6  # central-difference step, relative to the parameter span


class _Sampler:
    """Points (and normals) of a surface on flat arrays of (s, t).

    Traces the surface once: a tape for the points and one for points plus
    Ps x Pt.  If tracing fails, the plain function on arrays with central
    differences (the reason is kept in `how`).
    """

    def __init__(self, sf: Surface):
        self.sf = sf
        cached = sf._cache.get("tapes")
        if cached is None:
            try:
                s, t = var("s"), var("t")
                p = trace_vector(sf, (s, t))
                n = cross(Vec(*derivative(list(p), "s")), Vec(*derivative(list(p), "t")))
                cached = (compile_tape(p, ("s", "t")), compile_tape([*p, *n], ("s", "t")),
                          "exact")
            except Exception as e:  # noqa: BLE001 - anything untraceable falls back
                cached = (None, None, f"central differences ({type(e).__name__}: {e})")
            sf._cache["tapes"] = cached
        self.tape_p, self.tape_pn, self.how = cached

    def _numeric(self, s, t):
        try:
            return self.sf.points(s, t).reshape(-1, 3)
        except TypeError as e:
            raise TypeError(
                f"surface {self.sf.name!r} cannot be evaluated on arrays of (s, t): {e}. "
                "Write it with fray's math functions (fray.expr.sin, select, ...) or NumPy's, "
                "not math's, int() or `if` on a parameter") from None

    def points(self, s, t):
        if self.tape_p is not None:
            return eval_points(self.tape_p, np.stack([s, t])).T
        return self._numeric(s, t)

    def points_normals(self, s, t, spans):
        if self.tape_pn is not None:
            out = eval_points(self.tape_pn, np.stack([s, t]))
            return out[:3].T, out[3:].T
        p = self.points(s, t)
        hs, ht = (_FD * (1.0 + abs(a)) for a in spans)
        ps = self._numeric(s + hs, t) - self._numeric(s - hs, t)
        pt = self._numeric(s, t + ht) - self._numeric(s, t - ht)
        return p, np.cross(ps / (2 * hs), pt / (2 * ht))


def _check_finite(p, s, t, sf, what="points"):
    if np.isfinite(np.add.reduce(p, axis=None)):
        return  # a sum is finite only if every term is: one pass instead of two
    bad = ~np.isfinite(p).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"surface {sf.name!r} gives non-finite {what} at s={s[i]:.6g}, "
                         f"t={t[i]:.6g} ({int(bad.sum())} of {len(p)} samples)")


def _resolution(res, sf):
    if isinstance(res, int | np.integer):
        res = (res, res)
    try:
        ns, nt = (int(r) for r in res)
        ok = all(float(r) == int(r) for r in res)
    except (TypeError, ValueError):
        raise ValueError(f"tessellate({sf.name!r}): resolution must be an int or a pair "
                         f"(n_s, n_t), got {res!r}") from None
    if not ok or ns < 1 or nt < 1:
        raise ValueError(f"tessellate({sf.name!r}): resolution (n_s, n_t) must be positive "
                         f"integers, got {res!r}")
    return ns, nt


def _chord_errors(smp, sr, tr, ns, nt):
    """Max distance of edge midpoints and cell centres from their chords, per direction."""
    s, t = np.linspace(*sr, ns + 1), np.linspace(*tr, nt + 1)
    sm, tm = 0.5 * (s[1:] + s[:-1]), 0.5 * (t[1:] + t[:-1])

    def grid(a, b):
        A, B = np.meshgrid(a, b, indexing="ij")
        return smp.points(A.ravel(), B.ravel()).reshape(len(a), len(b), 3)

    p, ps, pt, pc = grid(s, t), grid(sm, t), grid(s, tm), grid(sm, tm)
    for q in (p, ps, pt, pc):
        if not np.isfinite(q).all():
            raise ValueError(f"surface {smp.sf.name!r} gives non-finite points on "
                             f"s_range={sr}, t_range={tr}")
    es = np.linalg.norm(ps - 0.5 * (p[1:] + p[:-1]), axis=-1).max()
    et = np.linalg.norm(pt - 0.5 * (p[:, 1:] + p[:, :-1]), axis=-1).max()
    ec = np.linalg.norm(pc - 0.5 * (p[:-1, :-1] + p[1:, 1:]), axis=-1).max()
    return float(es), float(et), float(ec)


def _adapt(smp, sr, tr, start, tol, name):
    """Grow the grid (chord error ~ h^2) until every measured error is below tol."""
    ns, nt = start
    for _ in range(12):
        es, et, ec = _chord_errors(smp, sr, tr, ns, nt)
        if max(es, et, ec) <= tol:
            return ns, nt
        fs = math.sqrt(max(es, ec) / tol) * 1.1
        ft = math.sqrt(max(et, ec) / tol) * 1.1
        ns, nt = max(ns, math.ceil(ns * fs)), max(nt, math.ceil(nt * ft))
        if (ns + 1) * (nt + 1) > _MAX_VERTICES:
            raise ValueError(f"tessellate({name!r}): tolerance={tol:g} needs more than "
                             f"{_MAX_VERTICES} vertices; use a larger tolerance")
    return ns, nt


def _row_spread(p):
    return float(np.linalg.norm(p - p.mean(axis=0), axis=-1).max())


def _s_grid(sr, ns, creases):
    """s samples with a grid line on every crease inside the range (the nearest line moves).

    Returns the samples, the interior crease rows and whether a crease sits on an end
    (the seam of a closed generator such as a square).
    """
    s = np.linspace(*sr, ns + 1)
    lo, hi, ds = min(sr), max(sr), (sr[1] - sr[0]) / ns
    rows, at_end = set(), False
    for c in creases:
        if min(abs(c - lo), abs(c - hi)) <= 1e-12 * (1.0 + abs(c)):
            at_end = True
        elif lo < c < hi:
            i = int(round((c - sr[0]) / ds))
            if 0 < i < ns and i not in rows:
                s[i] = c
                rows.add(i)
    return s, sorted(rows), at_end


def tessellate(surface, s_range=None, t_range=None, resolution=None, tolerance=None,
               *, weld=True, name=None, stats=None) -> Mesh:
    """Mesh of `surface` over s_range x t_range (default: the surface's own ranges).

    resolution is (n_s, n_t) grid cells (an int means both; default 64); with
    `tolerance` (max chord error, scene units) the grid starts at resolution (or
    8 x 8) and is refined until the measured error is below it.  Vertices carry
    unit normals (exact when the surface traces; split along creases) and uv = the
    parameters normalised to [0, 1].  A welded seam vertex has the seam's first
    parameter (u = 0); weld=False keeps seams as coincident duplicates so uv runs
    on to 1 for textures.  `stats`, a dict, receives the resolution used, how the
    normals were computed, what was welded and the stage timings.
    """
    sf = surface if isinstance(surface, Surface) else Surface(surface)
    name = name or sf.name
    sr = sf.s_range if s_range is None else _range(s_range, sf.name, "s_range")
    tr = sf.t_range if t_range is None else _range(t_range, sf.name, "t_range")
    if tolerance is not None and not (
            isinstance(tolerance, int | float) and math.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"tessellate({sf.name!r}): tolerance must be a positive number, "
                         f"got {tolerance!r}")
    ns, nt = _resolution(64 if resolution is None and tolerance is None
                         else 8 if resolution is None else resolution, sf)
    clock = time.perf_counter()
    smp = _Sampler(sf)
    if tolerance is not None:
        ns, nt = _adapt(smp, sr, tr, (ns, nt), float(tolerance), sf.name)
    t_adapt = time.perf_counter()

    s, crease_rows, crease_at_end = _s_grid(sr, ns, sf.creases)
    t = np.linspace(*tr, nt + 1)
    S, T = (a.ravel() for a in np.meshgrid(s, t, indexing="ij"))
    spans = (sr[1] - sr[0], tr[1] - tr[0])
    p, n = smp.points_normals(S, T, spans)
    p = np.ascontiguousarray(p)
    _check_finite(p, S, T, sf)
    t_eval = time.perf_counter()

    sub = p[:: max(1, len(p) // 65536)]  # the extent sets tolerances only: a sample will do
    scale = float(np.linalg.norm(sub.max(axis=0) - sub.min(axis=0))) or 1.0
    g = p.reshape(ns + 1, nt + 1, 3)  # a view: pole fixes below reach p
    rows = {"s0": np.s_[0, :], "s1": np.s_[-1, :], "t0": np.s_[:, 0], "t1": np.s_[:, -1]}
    poles = set()
    for k, ix in rows.items():
        spread = _row_spread(g[ix])
        if spread <= _WELD * scale or (k in sf.poles and spread <= _DECLARED_POLE * scale):
            poles.add(k)
            g[ix] = g[ix].mean(axis=0)  # a declared pole's row may be slightly open
    seam = []
    for i, (a, b, cells) in enumerate(((g[0], g[-1], ns), (g[:, 0], g[:, -1], nt))):
        tol = (_DECLARED_WELD if sf.closed[i] else _WELD) * scale
        seam.append(cells >= 2 and float(np.abs(a - b).max()) <= tol)
    split_seam = seam[0] and crease_at_end  # a sharp seam: same points, two normals
    closed = (seam[0] or {"s0", "s1"} <= poles) and (seam[1] or {"t0", "t1"} <= poles)
    sign = math.copysign(1.0, spans[0] * spans[1])  # parametric normals vs grid winding
    flip = _flux(g, n.reshape(g.shape), seam, closed) * sign < 0
    faces, keep, sides = _stitch(ns, nt, weld and seam[0] and not split_seam, weld and seam[1],
                                 poles, crease_rows, split_seam, flip)
    if not len(faces):
        raise ValueError(f"tessellate({sf.name!r}): no non-degenerate triangles at "
                         f"resolution ({ns}, {nt})")
    t_weld = time.perf_counter()

    vp = p[keep]
    vn = n[keep]
    if sides is not None:  # one-sided normals on crease rows: just off the crease
        i = np.flatnonzero(sides)
        off = 1e-7 if smp.tape_pn is not None else 3 * _FD  # clear of the FD stencil
        h = off * (1.0 + abs(spans[0])) * math.copysign(1.0, spans[0])
        _, vn[i] = smp.points_normals(S[keep[i]] + sides[i] * h, T[keep[i]], spans)
    vn *= -sign if flip else sign  # the faces' orientation (Mesh normalises vn)
    length = np.sqrt(np.einsum("ij,ij->i", vn, vn))
    ref = float(np.percentile(length[:: max(1, len(length) // 4096)], 50))
    bad = ~(length > 1e-10 * ref)  # NaN and zero alike
    if bad.any():  # singular points (poles, cusps): area-weighted face normals instead
        idx = np.flatnonzero(bad)
        vn[idx] = _face_normal_average(vp, faces, bad)
        vn[idx[~(np.linalg.norm(vn[idx], axis=1) > 0)]] = (0.0, 0.0, 1.0)
    uv = np.stack([(S[keep] - sr[0]) / spans[0], (T[keep] - tr[0]) / spans[1]], axis=1)
    mesh = Mesh(vp, faces, vn, uv, name)
    if stats is not None:
        stats.update(resolution=(ns, nt), normals=smp.how, welded=(weld and seam[0],
                                                                   weld and seam[1]),
                     poles=sorted(poles), closed=bool(closed), creases=len(crease_rows)
                     + split_seam, adapt_s=t_adapt - clock, eval_s=t_eval - t_adapt,
                     weld_s=t_weld - t_eval, finish_s=time.perf_counter() - t_weld,
                     vertices=mesh.n_vertices, faces=mesh.n_faces)
    return mesh


def _stitch(ns, nt, weld_s, weld_t, poles, crease_rows=(), split_seam=False, flip=False):
    """Faces over the (ns+1) x (nt+1) grid with seams welded and poles collapsed.

    Returns faces in compacted vertex numbering, the grid index of every vertex,
    and (with creases) the side each vertex's normal is taken from: -1 just
    below its s, +1 just above, 0 at s itself.  A crease row is doubled: cells
    above it use the copy.  `flip` winds the faces the other way.
    """
    ids = np.arange((ns + 1) * (nt + 1), dtype=np.int32).reshape(ns + 1, nt + 1)
    if "s0" in poles:
        ids[0, :] = ids[0, 0]
    if "s1" in poles:
        ids[-1, :] = ids[-1, 0]
    if "t0" in poles:
        ids[:, 0] = ids[0, 0]
    if "t1" in poles:
        ids[:, -1] = ids[0, -1]
    if weld_t:
        ids[:, -1] = ids[:, 0]
    if weld_s:
        ids[-1, :] = ids[0, :]
    rep = ids.ravel()
    if poles or weld_s or weld_t:
        while True:  # resolve chains (a pole row that was itself collapsed or welded)
            nxt = rep[rep]
            if np.array_equal(nxt, rep):
                break
            rep = nxt
    is_rep = rep == np.arange(rep.size, dtype=np.int32)
    keep = np.flatnonzero(is_rep)
    new = (np.cumsum(is_rep, dtype=np.int32) - 1)[rep].reshape(ns + 1, nt + 1)
    upper, sides = new, None  # `upper`: ids as seen from the cell above a row
    if crease_rows or split_seam:
        upper, sides = new.copy(), np.zeros(keep.size + (nt + 1) * len(crease_rows), np.int8)
        extra, nxt = [], keep.size
        for i in crease_rows:
            uniq, inv = np.unique(new[i], return_inverse=True)
            upper[i] = nxt + inv
            extra.append(keep[uniq])
            sides[uniq], sides[nxt:nxt + len(uniq)] = -1, 1
            nxt += len(uniq)
        if split_seam:
            sides[np.unique(new[0])], sides[np.unique(new[-1])] = 1, -1
        keep, sides = np.concatenate([keep, *extra]), sides[:nxt]
    faces = np.empty((ns, nt, 2, 3), dtype=np.int32)
    a, c = upper[:-1, :-1], new[1:, 1:]
    j, k = (2, 1) if flip else (1, 2)
    faces[:, :, 0, 0] = a
    faces[:, :, 0, j] = new[1:, :-1]
    faces[:, :, 0, k] = c
    faces[:, :, 1, 0] = a
    faces[:, :, 1, j] = c
    faces[:, :, 1, k] = upper[:-1, 1:]
    faces = faces.reshape(-1, 3)
    if poles:  # only collapsed rows make degenerate triangles
        f0, f1, f2 = faces.T
        faces = faces[(f0 != f1) & (f1 != f2) & (f0 != f2)]
    return faces, keep, sides


def _face_normal_average(vp, faces, bad):
    """Area-weighted normals of the faces around the `bad` vertices only."""
    idx = np.flatnonzero(bad)
    sel = np.isin(faces, idx).any(axis=1)
    f = faces[sel]
    fnrm = np.cross(vp[f[:, 1]] - vp[f[:, 0]], vp[f[:, 2]] - vp[f[:, 0]])
    acc = np.zeros((len(vp), 3))
    for k in range(3):
        np.add.at(acc, f[:, k], fnrm)
    return acc[idx]


def _flux(g, n, seam, closed):
    """Outwardness of the parametric normals Ps x Pt, sampled on a coarse sub-grid.

    Closed surfaces: sum of (p - centroid) . n, i.e. 3 x the signed volume (the
    normals carry the area element).  Surfaces closed in one direction (tubes,
    shells, vases): the same about the centre of each ring, so "outward" means
    away from the tube's core.  Open sheets: 0 (the parametric side is kept).
    """
    a, b = max(1, (g.shape[0] - 1) // 128), max(1, (g.shape[1] - 1) // 128)
    g, n = g[::a, ::b], n[::a, ::b]
    if closed:
        c = g.reshape(-1, 3).mean(axis=0)
    elif seam[0]:
        c = g[:-1].mean(axis=0, keepdims=True)  # centres of the rings t = const
    elif seam[1]:
        c = g[:, :-1].mean(axis=1, keepdims=True)
    else:
        return 0.0
    return float(np.nansum((g - c) * n))
