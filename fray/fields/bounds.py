"""Boxes from interval arithmetic: where the solid {F <= 0} can be, and where a map sends a box.

A user should not have to say where a field's solid is.  Interval enclosures
of F over cells prove cells empty (lower bound > 0) or full (upper bound < 0);
an octree refines only the cells that may hold the boundary where they could
still widen the box, so it reaches 1/256 of the solid's size with a few
batched calls of the numba interval interpreter (milliseconds for a torus).
Where the octree's uniform cells stay too loose at the search cube's faces (a twist:
cos(p y) over a tall cell is [-1, 1]), branch and bound on single boxes finds a smaller
cube first: each face's outermost boxes are halved along the axis where F varies most
(largest width times gradient bound, from the gradient tape), so a twist's tall boxes
are cut in y until the rotation is known well enough to exclude them.  A field whose
solid reaches the search cube's faces gets a clear error.
"""

from __future__ import annotations

import numpy as np

from fray.expr import Expr, compile_tape, gradient, trace_vector
from fray.expr.kernels import eval_intervals, eval_points

__all__ = ["UnboundedFieldError", "EmptyFieldError", "derive_bounds", "image_bounds"]

_GRID = 16  # cells along the longest side of each round's first level
_RESOLUTION = 1.0 / 256  # stop refining at cells this small relative to the box
_BB_DEPTH = 18  # branch and bound: boxes stop at 2**-18 of the search cube (0.008 of 2000)
_BB_PER_FACE = 32  # outermost boxes halved per face and step
_BB_STEPS = 600


class UnboundedFieldError(ValueError):
    """No bounding box can be derived: the solid reaches the search cube's faces."""


class EmptyFieldError(ValueError):
    """Interval arithmetic proves the solid {F <= 0} empty inside the search cube."""


def _start_box(start):
    lo, hi = start
    lo = np.broadcast_to(np.asarray(lo, dtype=np.float64), (3,)).copy()
    hi = np.broadcast_to(np.asarray(hi, dtype=np.float64), (3,)).copy()
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
        raise ValueError(f"derive_bounds: start must be (lo, hi) with lo < hi, got {start!r}")
    return lo, hi


def _as_expr(field):
    if isinstance(field, Expr):
        return field, None
    from .field import as_field

    f = as_field(field)
    return f.expr, f.name


def _grid(n):
    n = np.broadcast_to(n, (3,))
    return np.stack(np.meshgrid(*(np.arange(k) for k in n), indexing="ij"), -1).reshape(-1, 3)


def _children(idx, b):
    """Integer indices of the b³ children of each cell, on the grid b times finer."""
    return (b * idx[:, None, :] + _grid(b)[None, :, :]).reshape(-1, 3)


def _octree(tape, lo, hi, max_cells, check_faces):
    """Refine cells over [lo, hi]; return (box lo, box hi, stopped by the cell cap).

    Interval arithmetic drops cells where F > 0 (outside).  Cells where F < 0
    and cell centres where F <= 0 are certainly solid: they give an inner box,
    the rest an outer one, and the true box lies between.  A side of the box is
    settled once the two agree to the resolution; only cells that stick out of
    the inner box on an unsettled side are refined, so the octree goes deep
    with few cells.  With `check_faces`, solid on the outer faces of the grid
    returns None (the solid may reach beyond them).
    """
    ext = hi - lo
    n = np.maximum(1, np.ceil(_GRID * ext / ext.max() - 1e-9)).astype(np.int64)
    idx = _grid(n)
    h = ext / n  # about cubic cells
    in_lo, in_hi = np.full(3, np.inf), np.full(3, -np.inf)
    out_lo, out_hi = lo.copy(), hi.copy()
    done_lo, done_hi = np.zeros(3, bool), np.zeros(3, bool)
    while True:
        clo = lo + idx * h
        chi = clo + h
        flo, fhi = eval_intervals(tape, clo.T, chi.T)
        solid = flo[0] <= 0.0  # NaN (undefined everywhere in the cell) counts as outside
        inside = solid & (fhi[0] < 0.0)
        if check_faces:
            touches = np.any((idx == 0) | (idx == n - 1), axis=1)
            if np.any(inside & touches) or (np.any(solid & touches) and len(idx) * 8 > max_cells):
                return None
        if np.any(inside):
            in_lo = np.minimum(in_lo, clo[inside].min(axis=0))
            in_hi = np.maximum(in_hi, chi[inside].max(axis=0))
        cand = solid & ~inside
        if np.any(cand):  # cell centres with F <= 0 are solid points too
            mid = 0.5 * (clo[cand] + chi[cand])
            hit = eval_points(tape, mid.T)[0] <= 0.0
            if np.any(hit):
                in_lo = np.minimum(in_lo, mid[hit].min(axis=0))
                in_hi = np.maximum(in_hi, mid[hit].max(axis=0))
        idx, clo, chi = idx[cand], clo[cand], chi[cand]
        if len(idx) == 0:
            return in_lo, in_hi, False
        out_lo = np.where(done_lo, out_lo, np.minimum(in_lo, clo.min(axis=0)))
        out_hi = np.where(done_hi, out_hi, np.maximum(in_hi, chi.max(axis=0)))
        tol = _RESOLUTION * (out_hi - out_lo).max()
        done_lo |= in_lo - out_lo <= tol
        done_hi |= out_hi - in_hi <= tol
        need = np.any((clo < in_lo) & ~done_lo, axis=1) | np.any((chi > in_hi) & ~done_hi, axis=1)
        idx = idx[need]
        if len(idx) == 0 or np.all(h <= tol):
            return out_lo, out_hi, False
        b = 4 if len(idx) * 64 <= max_cells // 16 else 2
        if len(idx) * b**3 > max_cells:
            if check_faces and np.any((idx == 0) | (idx == n - 1)):
                return None
            return out_lo, out_hi, True
        idx, h, n = _children(idx, b), h / b, n * b


def _branch_and_bound(tape, gtape, lo, hi, max_boxes):
    """A box inside [lo, hi] holding every point where F may be <= 0, or None if boxes that
    may hold solid stay at a face of [lo, hi] down to the finest size (the solid may reach
    beyond) or the box count passes `max_boxes`.

    Keeps boxes that may hold solid (interval lower bound <= 0); each step takes, per face,
    the `_BB_PER_FACE` boxes reaching furthest out (the smallest first, so one face box is
    followed to the finest size) and halves each along the axis of the largest smear
    (width times the bound on |dF/dx_a|, Kearfott's rule), among axes still wider than
    the finest size.  A face is settled when its outermost box cannot be split."""
    tol = (hi - lo) * 2.0**-_BB_DEPTH
    blo, bhi = lo[None, :].copy(), hi[None, :].copy()
    for _ in range(_BB_STEPS):
        w = bhi - blo
        splittable = np.any(w > tol, axis=1)
        vol = np.prod(w / (hi - lo), axis=1)
        pick = []
        for a in range(3):
            for key in (bhi[:, a], -blo[:, a]):
                top = np.flatnonzero(key == key.max())  # the boxes on this face
                if len(top) > _BB_PER_FACE:
                    top = top[np.argpartition(vol[top], _BB_PER_FACE)[:_BB_PER_FACE]]
                top = top[np.argsort(vol[top], kind="stable")]
                if not splittable[top[0]]:
                    continue  # this face is settled: its smallest box is final
                pick.append(top[splittable[top]])
        if not pick:
            break
        pick = np.unique(np.concatenate(pick))
        plo, phi = blo[pick], bhi[pick]
        pw = phi - plo
        glo, ghi = eval_intervals(gtape, plo.T, phi.T)
        with np.errstate(invalid="ignore"):
            smear = np.maximum(np.abs(glo), np.abs(ghi)).T * pw
            # where the bound is infinite or undefined (sqrt near 0), the slope at the
            # centre; where there is none at all, the widest axis
            wild = ~np.all(np.isfinite(smear), axis=1)
            if np.any(wild):
                gc = eval_points(gtape, (0.5 * (plo[wild] + phi[wild])).T).T
                smear[wild] = np.abs(gc) * pw[wild]
        smear[~np.isfinite(smear)] = 0.0
        smear[pw <= tol] = -1.0
        flat = np.all(smear <= 0.0, axis=1)
        smear[flat] = np.where(pw[flat] > tol, pw[flat] / (hi - lo), -1.0)
        axis = np.argmax(smear, axis=1)
        rows = np.arange(len(pick))
        mid = 0.5 * (plo[rows, axis] + phi[rows, axis])
        clo = np.concatenate([plo, plo])
        chi = np.concatenate([phi, phi])
        chi[rows, axis] = mid
        clo[len(pick) + rows, axis] = mid
        flo, _ = eval_intervals(tape, clo.T, chi.T)
        keep = flo[0] <= 0.0  # NaN (undefined everywhere) counts as outside
        rest = np.ones(len(blo), dtype=bool)
        rest[pick] = False
        blo = np.concatenate([blo[rest], clo[keep]])
        bhi = np.concatenate([bhi[rest], chi[keep]])
        if len(blo) == 0:
            return np.full(3, np.inf), np.full(3, -np.inf)  # proven empty
        if len(blo) > max_boxes:
            return None
    else:
        return None  # not settled in _BB_STEPS steps
    out_lo, out_hi = blo.min(axis=0), bhi.max(axis=0)
    if np.any(out_lo <= lo + tol) or np.any(out_hi >= hi - tol):
        return None
    return out_lo, out_hi


def derive_bounds(field, start=(-1e3, 1e3), name=None, max_cells=100_000, max_rounds=6):
    """Bounding box ((x0, y0, z0), (x1, y1, z1)) of the solid {F <= 0}, by interval arithmetic.

    `field` is a Field, a function of (x, y, z) or a traced Expr; `start` the
    search cube (two numbers, or two 3-vectors).  An octree over the cube (at
    most `max_cells` cells per level) is refined to 1/256 of the box; if the
    cap stops it first, another round starts from the shrunken box.  Raises
    UnboundedFieldError if the solid reaches the faces of the start cube,
    EmptyFieldError if interval arithmetic proves it empty.
    """
    expr, fname = _as_expr(field)
    name = name or fname or "F"
    tape = compile_tape([expr])
    slo, shi = _start_box(start)
    lo, hi = slo, shi
    check, rnd = True, 0  # the first octree checks the start cube's faces
    while rnd < max_rounds:
        res = _octree(tape, lo, hi, max_cells, check)
        if res is not None and check:  # the box of cells that may hold solid
            tol = 1e-9 * (shi - slo)
            if np.any(res[0] <= slo + tol) or np.any(res[1] >= shi - tol):
                res = None
        if res is None and check:  # too loose at the faces: branch and bound, once
            check = False
            box = _branch_and_bound(tape, compile_tape(gradient(expr)), slo, shi, max_cells)
            if box is not None:
                lo, hi = box
                if np.all(hi >= lo):
                    continue
                res = (lo, hi, False)  # proven empty: reported below
        if res is None:
            raise UnboundedFieldError(
                f"cannot derive a bound for field {name}: its solid {{F <= 0}} reaches the "
                f"faces of the search cube [{slo.tolist()}, {shi.tolist()}] (or interval "
                f"arithmetic cannot exclude them); give it bounds=((x0, y0, z0), "
                f"(x1, y1, z1))")
        new_lo, new_hi, capped = res
        if not np.all(new_hi >= new_lo):
            raise EmptyFieldError(
                f"field {name} is empty: interval arithmetic finds no point with F <= 0 in "
                f"[{slo.tolist()}, {shi.tolist()}]")
        shrunk = np.any((hi - lo) - (new_hi - new_lo) > 0.05 * (new_hi - new_lo).max())
        lo, hi = new_lo, new_hi
        check, rnd = False, rnd + 1
        if not (capped and shrunk):
            break
    pad = 1e-3 * (hi - lo).max() + 1e-12 * (1.0 + np.abs(np.concatenate([lo, hi])).max())
    return tuple((lo - pad).tolist()), tuple((hi + pad).tolist())


def image_bounds(forward_map, box, divisions=8):
    """A box containing `forward_map` applied to every point of `box`, or None if unbounded.

    `forward_map` is a function (x, y, z) -> 3-vector.  The box is cut into
    `divisions`³ cells whose images are enclosed by interval arithmetic: the
    union is conservative and, with small cells, reasonably tight.
    """
    if box is None:
        return None
    comps = trace_vector(forward_map)
    tape = compile_tape(list(comps))
    lo, hi = np.asarray(box[0], dtype=np.float64), np.asarray(box[1], dtype=np.float64)
    n = int(divisions)
    idx = _grid(n)
    h = (hi - lo) / n
    clo = lo + idx * h
    olo, ohi = eval_intervals(tape, clo.T, (clo + h).T)
    rlo, rhi = olo.min(axis=1), ohi.max(axis=1)
    if not (np.all(np.isfinite(rlo)) and np.all(np.isfinite(rhi))):
        return None
    pad = 1e-9 * (1.0 + np.abs(np.concatenate([rlo, rhi])).max())
    return tuple((rlo - pad).tolist()), tuple((rhi + pad).tolist())
