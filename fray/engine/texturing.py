"""Textured materials at render time: per-object inverse transforms, one tape per
textured material, and the per-hit material table the integrators read.

At build time (`prepare`) every textured Material is traced once into one tape whose
outputs are its textured channels (in material-table columns) followed, for a bump map,
by the exact gradient of the bump texture (`expr.diff`). Each bounce, `hit_materials`
gathers the hits of textured objects, maps their points (and normals) into object
space by the object's inverse transform, runs the tape with the numba point
interpreter (`expr.kernels.eval_points`, the field interpreter: nothing compiles per
texture) and writes a per-hit row with the material table's columns. Constant
materials cost nothing: their rays keep pointing at the object's row.

A texture value that is NaN never reaches the kernels: the hit is shown magenta
(`NAN_COLOUR`), its other columns fall back to the material's constant row, and
`Texturing.nan_hits` counts it (the renderer puts it in the image metadata).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..expr import compile_tape
from ..expr.diff import gradient
from ..expr.kernels import eval_points
from ..scene.materials import TEXTURABLE, Material
from ..scene.values import MAX_BRIGHTNESS
from ..textures.texture import VARIABLES, trace_texture
from . import layout as L

__all__ = ["Texturing", "prepare", "constant_part", "hit_materials", "textured_albedo",
           "NAN_COLOUR"]

NAN_COLOUR = (1.0, 0.0, 1.0)

# material field -> (first column, lowest, highest value a texture is clamped to)
_COLUMNS = {
    "color": (L.MAT_COLOR, 0.0, MAX_BRIGHTNESS), "diffuse": (L.MAT_DIFFUSE, 0.0, 1.0),
    "specular": (L.MAT_SPECULAR, 0.0, 1.0), "shininess": (L.MAT_SHININESS, 0.0, 1e6),
    "reflection": (L.MAT_REFLECTION, 0.0, 1.0),
    "transmission": (L.MAT_TRANSMISSION, 0.0, 1.0), "ior": (L.MAT_IOR, 1e-6, 100.0),
    "ambient": (L.MAT_AMBIENT, 0.0, MAX_BRIGHTNESS),
    "emission": (L.MAT_EMISSION, 0.0, MAX_BRIGHTNESS),
    "roughness": (L.MAT_ROUGHNESS, 0.0, 1.0),
}
_DEFAULTS = Material()


def constant_part(mt: Material) -> Material:
    """The material with each textured field at Material's default: the object's row in
    the material table (what shadow rays and untextured reads see)."""
    if not mt.textured:
        return mt
    return replace(mt, bump=None, **{f: getattr(_DEFAULTS, f) for f in TEXTURABLE
                                     if callable(getattr(mt, f))})


@dataclass
class _Tape:
    """One textured material: its tape, where its outputs go, its objects."""

    tape: object
    columns: list  # (column, lo, hi) per output before the bump gradient
    bump: float  # amount; 0 = no bump outputs
    objects: np.ndarray  # object ids wearing it


@dataclass
class Texturing:
    """What the per-hit evaluation needs, attached to the BuiltScene as `.texturing`."""

    inverse: np.ndarray  # (n_objects, 4, 4) world -> object
    forward_t: np.ndarray  # (n_objects, 3, 3) M^T: world normal -> object normal
    tapes: list
    of_object: np.ndarray  # (n_objects,) index into tapes, -1 for constant materials
    nan_hits: int = 0  # texture evaluations that gave NaN, over the whole render


def _trace_material(mt: Material, where: str):
    outs, columns = [], []
    for f, channels in TEXTURABLE.items():
        tex = getattr(mt, f)
        if not callable(tex):
            continue
        col, lo, hi = _COLUMNS[f]
        exprs = trace_texture(tex, channels, f"{where}: material {mt.name or ''} {f}".strip())
        for c, e in enumerate(exprs):
            outs.append(e)
            columns.append((col + c, lo, hi))
    amount = 0.0
    if mt.bump is not None:
        tex, amount = mt.bump
        (h,) = trace_texture(tex, 1, f"{where}: material {mt.name or ''} bump")
        g = gradient(h)
        if all(d.is_const and d.value == 0.0 for d in g):
            amount = 0.0  # a constant bump: nothing to tilt
        else:
            outs.extend(g)
    return compile_tape(outs or [0.0], VARIABLES), columns, float(amount)


def prepare(objects) -> Texturing | None:
    """Tapes and transforms for [(material, world matrix, name)] in object-id order;
    None when no material is textured (then nothing per hit is done at all)."""
    if not any(mt.textured for mt, _, _ in objects):
        return None
    n = len(objects)
    inverse = np.empty((n, 4, 4))
    forward_t = np.empty((n, 3, 3))
    of_object = np.full(n, -1, dtype=np.int64)
    tapes, index = [], {}
    for oid, (mt, m, name) in enumerate(objects):
        inverse[oid] = np.linalg.inv(m)
        forward_t[oid] = np.asarray(m)[:3, :3].T
        if not mt.textured:
            continue
        if id(mt) not in index:
            tape, columns, amount = _trace_material(mt, name)
            index[id(mt)] = len(tapes)
            tapes.append(_Tape(tape, columns, amount, []))
        of_object[oid] = index[id(mt)]
        tapes[index[id(mt)]].objects.append(oid)
    for t in tapes:
        t.objects = np.array(t.objects, dtype=np.int64)
    return Texturing(inverse, forward_t, tapes, of_object)


def _inputs(tx: Texturing, obj, pos, normal, uv):
    """(8, k) tape inputs: object-space point, uv, object-space unit normal."""
    inv = tx.inverse[obj]
    p = np.einsum("kij,kj->ki", inv[:, :3, :3], pos) + inv[:, :3, 3]
    nrm = np.einsum("kij,kj->ki", tx.forward_t[obj], normal)
    ln = np.linalg.norm(nrm, axis=1, keepdims=True)
    nrm = np.divide(nrm, ln, out=np.zeros_like(nrm), where=ln > 0)
    inp = np.empty((len(VARIABLES), len(obj)))
    inp[0:3] = p.T
    inp[3:5] = uv.T if uv is not None else 0.0
    inp[5:8] = nrm.T
    return inp


def _bump(tx, obj, n, g_obj, amount):
    """Normals tilted by the tangential part of the world gradient of amount * h."""
    g = amount * np.einsum("kji,kj->ki", tx.inverse[obj][:, :3, :3], g_obj)
    g -= np.sum(g * n, axis=1, keepdims=True) * n
    out = n - g
    ln = np.linalg.norm(out, axis=1, keepdims=True)
    tilt = np.any(g != 0.0, axis=1) & (ln[:, 0] > 0) & np.all(np.isfinite(out), axis=1)
    out[tilt] /= ln[tilt]
    out[~tilt] = n[~tilt]
    return out


def hit_materials(built, hits, idx):
    """(table, row, normal) for the rays idx that hit: ray r's material is
    table[row[r]] and its shading normal normal[r]. Without textures these are the
    built scene's own table, the hits' object ids and normals, untouched."""
    tx = getattr(built, "texturing", None)
    if tx is None or len(idx) == 0:
        return built.materials, hits.obj, hits.normal
    obj = hits.obj[idx]
    table = built.materials[obj]
    row = np.full(len(hits.obj), -1, dtype=hits.obj.dtype)  # one kernel type either way
    row[idx] = np.arange(len(idx))
    normal = hits.normal
    which = tx.of_object[obj]
    for ti, t in enumerate(tx.tapes):
        sel = np.flatnonzero(which == ti)
        if len(sel) == 0:
            continue
        rays = idx[sel]
        o = obj[sel]
        uv = hits.uv[rays] if hits.uv is not None else None
        n_world = hits.normal[rays]
        out = eval_points(t.tape, _inputs(tx, o, hits.position[rays], n_world, uv))
        bad = ~np.all(np.isfinite(out), axis=0)
        rows = table[sel]
        for k, (col, lo, hi) in enumerate(t.columns):
            v = out[k]
            rows[:, col] = np.where(np.isnan(v), rows[:, col], np.clip(v, lo, hi))
        if np.any(bad):
            tx.nan_hits += int(bad.sum())
            rows[bad, L.MAT_COLOR:L.MAT_COLOR + 3] = NAN_COLOUR
        table[sel] = rows
        if t.bump:
            if normal is hits.normal:
                normal = hits.normal.copy()
            g = np.nan_to_num(out[len(t.columns):len(t.columns) + 3].T, nan=0.0,
                              posinf=0.0, neginf=0.0)
            normal[rays] = _bump(tx, o, n_world, g, t.bump)
    hits.textured = (table, row)  # memo: the albedo AOV of first hits reads it back
    return table, row, normal


def textured_albedo(built, first, pixels, spp, albedo):
    """Overwrite the albedo AOV of pixels whose first sample hit a textured object with
    the textured colour at that hit (the AOV kernel reads the object's row only)."""
    tx = getattr(built, "texturing", None)
    if tx is None:
        return
    s0 = np.arange(len(pixels)) * spp
    obj = first.obj[s0]
    keep = obj >= 0
    keep[keep] = tx.of_object[obj[keep]] >= 0
    idx = s0[keep]
    if len(idx) == 0:
        return
    table, row = getattr(first, "textured", (None, None))
    if table is None or np.any(row[idx] < 0):  # the integrator did not evaluate them all
        counted = tx.nan_hits  # ... but it counted their NaNs already
        table, row, _ = hit_materials(built, first, idx)
        tx.nan_hits = counted
    albedo[pixels[keep]] = table[row[idx], L.MAT_COLOR:L.MAT_COLOR + 3]
