"""Closest-hit and shadow queries over everything in a built scene.

Exact shapes (the quadric BVH) answer first; Embree then traces the meshes only up to
the nearest quadric hit; each implicit surface is marched only up to the nearest hit
found so far, so the nearer surface wins and objects behind it cost little.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .build import BuiltScene
from .implicit import TraceStats
from .layout import MAT_COLOR, MAT_TRANSMISSION
from .tracer_kernels import lower_kernel, merge_quadrics_kernel

__all__ = ["Hits", "closest_hit", "shadow_transmittance", "clear_lifts"]


@dataclass
class Hits:
    """Per-ray results; `obj` is -1 for a miss.  Arrays cover all rays given."""

    t: np.ndarray
    obj: np.ndarray
    position: np.ndarray
    normal: np.ndarray  # shading normal, as stored (outward), not flipped to the ray
    geo_normal: np.ndarray
    uv: np.ndarray
    # how far along geo_normal secondary rays must start off this surface: the hit
    # point's error bound (`kernels.spawn_origin`), not a scene-wide epsilon
    offset: np.ndarray
    # where shadow rays start when the viewer is on the normal's side: the hit moved onto
    # the smooth surface of a mesh's vertex normals (Hanika); position for other hits
    lift: np.ndarray | None = None

    def __post_init__(self):
        if self.lift is None:
            self.lift = self.position

    @property
    def hit(self):
        return self.obj >= 0


def _object_of_geom(scene: BuiltScene) -> np.ndarray:
    """geomID -> object id, with -1 appended so that a miss (geom -1) maps to -1."""
    return np.append(scene.mesh_objects, np.int32(-1)).astype(np.int32, copy=False)


def _nearer_implicits(scene: BuiltScene, origins, dirs, tmax, t, obj, offset, stats,
                      shadow=False, rows=None):
    """March each implicit surface up to the nearest hit so far, lowering t, obj and offset
    in place where it is nearer.  Returns (surface, mask) for each one that won rays, in
    order, so a caller can fill in surface data (later masks override earlier ones).
    A `shadow` query needs no distance behind an opaque object: rays already stopped by
    one are not marched, and an opaque surface is asked only whether it is crossed
    (any-hit: t is then only known to be no later than its first crossing). With `rows`
    the rays are those rows of origins and dirs (read in place); t, obj, offset, tmax
    and the masks are per row."""
    won = []
    if not scene.implicits:
        return won
    t_limit = np.minimum(t, tmax)
    opaque = scene.materials[:, MAT_TRANSMISSION] <= 0
    if shadow:
        t_limit[(obj >= 0) & opaque[np.maximum(obj, 0)]] = 0.0
    for k, surf in enumerate(scene.implicits):
        any_hit = shadow and bool(opaque[scene.implicit_objects[k]])
        tk = surf.intersect(origins, dirs, t_limit, stats, any_hit=any_hit, rows=rows)
        better = tk < t_limit
        if not np.any(better):
            continue
        np.copyto(t, tk, where=better)  # t[better] = tk[better], without the gathers
        np.copyto(t_limit, tk, where=better)
        np.copyto(obj, scene.implicit_objects[k], where=better)
        np.copyto(offset, surf.offset, where=better)
        won.append((surf, better))
    return won


# Quadric kernels skip roots within 1e-9 of (size + distance) of a ray's origin, so a
# ray leaving a quadric needs no offset of its own; this scale-relative one only keeps
# the next origin off the surface for the mesh and implicit queries.
_QUADRIC_OFFSET = 1e-9


def _quadrics_first(scene: BuiltScene, origins, dirs, tmax):
    """(t, prim, normal) of the exact shapes, and the tmax left for the other queries."""
    if scene.quadrics is None:
        return None, tmax
    tq, prim, nq = scene.quadrics.intersect(origins, dirs, tmax)
    return (tq, prim, nq), np.minimum(tmax, tq)


def _take_quadrics(scene: BuiltScene, q, origins, dirs, t, obj, offset):
    """Where a quadric is nearer than the mesh hit, it wins: t, obj, offset in place.
    Returns the mask of those rays and their positions."""
    tq, prim, _ = q
    won = (prim >= 0) & ~(t <= tq)
    t[won] = tq[won]
    obj[won] = scene.quadric_objects[prim[won]]
    p = origins[won] + tq[won, None] * dirs[won]
    offset[won] = _QUADRIC_OFFSET * (np.abs(p).max(axis=1, initial=0.0) + scene.scale)
    return won, p


def _implicits_only(scene: BuiltScene) -> bool:
    """No meshes and no exact shapes: the passes for them would only record misses."""
    return scene.quadrics is None and not scene.accelerator.meshes


def _all_miss(n):
    """What `closest_hit`'s surface pass gives rays that miss every mesh and exact shape
    (`embree_kernels.surface_kernel`): for a scene with neither, without that pass. The
    geometric normal is the shading normal's array (an implicit's hit has one normal)."""
    position = np.full((n, 3), np.nan)
    normal = np.zeros((n, 3))
    return (position, normal, normal, np.zeros((n, 2)), np.full(n, np.inf), position,
            np.zeros(n), np.full(n, -1, dtype=np.int32))


def _put_rows(dst, rows, src):
    """dst[rows] = src for (n, 3) float64 arrays: each row moved as one 24-byte item where
    dst is C-contiguous (NumPy's scatter of (n, 3) rows costs ~20 ns a row, this ~8)."""
    if not dst.flags.c_contiguous:
        dst[rows] = src
        return
    item = np.dtype((np.void, 24))
    dst.view(item)[rows, 0] = np.ascontiguousarray(src).view(item)[:, 0]


def closest_hit(scene: BuiltScene, origins, dirs, tmax=np.inf,
                stats: TraceStats | None = None) -> Hits:
    o, d = np.broadcast_arrays(np.atleast_2d(np.asarray(origins, dtype=np.float64)),
                               np.atleast_2d(np.asarray(dirs, dtype=np.float64)))
    n = len(d)
    if _implicits_only(scene):  # every ray misses the surface pass (lift is position)
        position, normal, geo, uv, t, lift, offset, obj = _all_miss(n)
    else:
        position, normal, geo, uv, t, lift, offset, obj = _meshes_and_quadrics(
            scene, o, d, tmax)
    for surf, better in _nearer_implicits(scene, o, d, tmax, t, obj, offset, stats):
        rows = np.flatnonzero(better)
        dr = np.take(d, rows, axis=0)
        p = (o[:1] if o.strides[0] == 0 else np.take(o, rows, axis=0)) \
            + t[rows, None] * dr  # camera rays: one eye, broadcast
        nrm = np.ascontiguousarray(surf.normals(p, -dr))
        _put_rows(position, rows, p)
        if lift is not position:
            _put_rows(lift, rows, p)
        _put_rows(normal, rows, nrm)
        if geo is not normal:
            _put_rows(geo, rows, nrm)
            uv[rows] = 0.0  # (without meshes uv is zeros throughout)
        offset[rows] = surf.spawn_offsets(p, nrm)
    return Hits(t, obj, position, normal, geo, uv, offset, lift)


def _meshes_and_quadrics(scene: BuiltScene, o, d, tmax):
    """The surface pass of `closest_hit`: the exact shapes' and the meshes' closest hits
    merged chunk by chunk (position, normal, geo, uv, t, lift, offset, obj)."""
    acc = scene.accelerator
    n = len(d)
    # the meshes' tmax: lowered chunk by chunk to the exact shapes' hits (`lower_kernel`)
    tmax_mesh = np.array(np.broadcast_to(np.asarray(tmax, dtype=np.float64), (n,)))
    obj = np.empty(n, dtype=np.int32)
    qs = scene.quadrics
    if qs is not None:
        tq, prim, nq, quadric_work = qs.closest_work(o, d, tmax)
    else:
        tq, prim, nq = np.zeros(0), np.zeros(0, np.int64), np.zeros((0, 3))
    mesh_object = np.ascontiguousarray(scene.mesh_objects, dtype=np.int32)
    quadric_object = np.ascontiguousarray(
        scene.quadric_objects if qs is not None else np.zeros(0), dtype=np.int32)

    def pre(a, b):
        if qs is not None:
            quadric_work(a, b)
            lower_kernel(a, b, tmax_mesh, tq)

    def post(a, b, geom, surface):  # t: float64 distance, inf on a miss
        position, normal, geo, uv, t, lift, offset = surface
        merge_quadrics_kernel(a, b, geom, mesh_object, qs is not None, tq, prim, nq,
                              quadric_object, o, d, _QUADRIC_OFFSET, float(scene.scale),
                              t, obj, offset, position, lift, normal, geo, uv)

    _, position, normal, geo, uv, t, lift, offset = acc.intersect_surface(
        o, d, tmax_mesh, pre, post)
    return position, normal, geo, uv, t, lift, offset, obj


def _nearest(scene: BuiltScene, origins, dirs, tmax, stats, rows=None):
    """(t, obj, offset) of the closest hits: `closest_hit` without the surface data that
    shadow rays never use (positions, normals, uv). With `rows`, of those rows of
    origins and dirs (tmax and the results per row)."""
    acc = scene.accelerator
    n = len(origins) if rows is None else len(rows)
    t, obj = np.full(n, np.inf), np.full(n, -1, dtype=np.int32)
    offset = np.full(n, acc.epsilon)
    if _implicits_only(scene):  # the implicits read the rows in place
        _nearer_implicits(scene, origins, dirs, tmax, t, obj, offset, stats, shadow=True,
                          rows=rows)
        return t, obj, offset
    if rows is not None:
        origins, dirs = np.take(origins, rows, axis=0), np.take(dirs, rows, axis=0)
    q, tmax_mesh = _quadrics_first(scene, origins, dirs, tmax)
    mh = acc.intersect(origins, dirs, tmax_mesh)
    t = acc.distances(mh, origins, dirs)
    obj = _object_of_geom(scene)[mh.geom]
    if q is not None:
        _take_quadrics(scene, q, origins, dirs, t, obj, offset)
    _nearer_implicits(scene, origins, dirs, tmax, t, obj, offset, stats, shadow=True)
    return t, obj, offset


def shadow_transmittance(scene: BuiltScene, origins, dirs, tmax, stats=None, layers=4):
    """Fraction of light (rgb) that reaches along each shadow ray: 0 behind opaque objects,
    filtered by the colour of transparent ones (no caustics), up to `layers` of them."""
    n = len(origins)
    tmax = np.broadcast_to(np.asarray(tmax, dtype=np.float64), (n,))
    todo = np.nonzero(tmax > 0)[0]
    mats = scene.materials
    if not scene.implicits and not np.any(mats[:, MAT_TRANSMISSION] > 0):
        # Only opaque surfaces: visibility is an any-hit query, 0 or 1; quadrics first,
        # then Embree for the rays still free.
        result = np.zeros((n, 3))
        if len(todo) and scene.quadrics is not None:
            todo = todo[~scene.quadrics.occluded(origins[todo], dirs[todo], tmax[todo])]
        if len(todo):
            blocked = scene.accelerator.occluded(origins, dirs, tmax, rows=todo)
            result[todo[~blocked]] = 1.0
        return result
    result = np.empty((n, 3))
    result[:] = ~(tmax <= 0)[:, None]  # 1, or 0 where tmax <= 0
    colour = np.ascontiguousarray(mats[:, MAT_COLOR:MAT_COLOR + 3])
    # the first layer reads the rays in place (rows); later ones start past an occluder
    o, d, rows = origins, dirs, todo
    left = tmax[todo]
    for _ in range(layers):
        if len(todo) == 0:
            break
        t, obj, offset = _nearest(scene, o, d, left, stats, rows)
        blocked = obj >= 0
        if not np.any(blocked):
            break
        hit_obj = obj[blocked]
        trans = mats[hit_obj, MAT_TRANSMISSION]
        filt = trans[:, None] * np.take(colour, hit_obj, axis=0)
        idx = todo[blocked]
        if rows is not None:  # the first layer: result[idx] is 1 there, and 1 * x == x
            _put_rows(result, idx, filt)
        else:
            result[idx] *= filt
        go_on = trans > 0
        # continue through transparent occluders only
        cont = np.nonzero(blocked)[0][go_on]
        step = t[cont] + offset[cont]
        ray = cont if rows is None else rows[cont]
        o = o[ray] + step[:, None] * d[ray]
        left = left[cont] - step
        d = d[ray]
        todo = todo[cont]
        rows = None
        keep = left > 0
        o, d, left, todo = o[keep], d[keep], left[keep], todo[keep]
    else:
        if len(todo):
            result[todo] = 0.0  # more transparent layers than we follow: call it dark
    return result


def clear_lifts(scene: BuiltScene, hits: Hits, stats=None) -> Hits:
    """Drop each lift (back to the hit position) whose short way up from the surface is
    blocked: at a crease, such as where a sea-shell's whorls meet, the smooth surface
    of one side's vertex normals can pass into the other side, and a shadow ray from
    inside it would be blocked at once. One ray per lifted hit, not per light sample."""
    if hits.lift is hits.position:  # nothing lifted
        return hits
    up = hits.lift - hits.position
    dist = np.sqrt(np.einsum("ij,ij->i", up, up)) if len(up) else np.zeros(0)
    rows = np.flatnonzero((hits.obj >= 0) & (dist > 0))
    if len(rows) == 0:
        return hits
    w = up[rows] / dist[rows, None]
    ng = hits.geo_normal[rows]
    side = np.where(np.einsum("ij,ij->i", ng, w) < 0, -1.0, 1.0)
    o = hits.position[rows] + (side * hits.offset[rows])[:, None] * ng
    vis = shadow_transmittance(scene, o, w, dist[rows] + hits.offset[rows], stats)
    blocked = rows[vis.max(axis=1) < 1.0]
    if len(blocked):
        hits.lift = hits.lift.copy() if hits.lift is hits.position else hits.lift
        hits.lift[blocked] = hits.position[blocked]
    return hits

