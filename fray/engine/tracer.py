"""Closest-hit and shadow queries over everything in a built scene.

Embree answers for all meshes first; each implicit surface is then marched only
up to the nearest hit found so far, so the nearer surface wins and implicit
objects behind a mesh cost nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .build import BuiltScene
from .implicit import TraceStats
from .layout import MAT_COLOR, MAT_TRANSMISSION

__all__ = ["Hits", "closest_hit", "shadow_transmittance"]


@dataclass
class Hits:
    """Per-ray results; `obj` is -1 for a miss.  Arrays cover all rays given."""

    t: np.ndarray
    obj: np.ndarray
    position: np.ndarray
    normal: np.ndarray  # shading normal, as stored (outward), not flipped to the ray
    geo_normal: np.ndarray
    uv: np.ndarray
    offset: np.ndarray  # how far secondary rays must start off this surface

    @property
    def hit(self):
        return self.obj >= 0


def _object_of_geom(scene: BuiltScene) -> np.ndarray:
    """geomID -> object id, with -1 appended so that a miss (geom -1) maps to -1."""
    return np.append(scene.mesh_objects, np.int32(-1)).astype(np.int32, copy=False)


def _nearer_implicits(scene: BuiltScene, origins, dirs, tmax, t, obj, offset, stats,
                      shadow=False):
    """March each implicit surface up to the nearest hit so far, lowering t, obj and offset
    in place where it is nearer.  Returns (surface, mask) for each one that won rays, in
    order, so a caller can fill in surface data (later masks override earlier ones).
    A `shadow` query needs no distance behind an opaque object: rays already stopped by
    one are not marched, and an opaque surface is asked only whether it is crossed
    (any-hit: t is then its first proven crossing's bracket start, within eps)."""
    won = []
    if not scene.implicits:
        return won
    t_limit = np.minimum(t, tmax)
    opaque = scene.materials[:, MAT_TRANSMISSION] <= 0
    if shadow:
        t_limit[(obj >= 0) & opaque[np.maximum(obj, 0)]] = 0.0
    for k, surf in enumerate(scene.implicits):
        any_hit = shadow and bool(opaque[scene.implicit_objects[k]])
        tk = surf.intersect(origins, dirs, t_limit, stats, any_hit=any_hit)
        better = tk < t_limit
        if not np.any(better):
            continue
        t[better] = tk[better]
        t_limit[better] = tk[better]
        obj[better] = scene.implicit_objects[k]
        offset[better] = surf.offset
        won.append((surf, better))
    return won


def closest_hit(scene: BuiltScene, origins, dirs, tmax=np.inf,
                stats: TraceStats | None = None) -> Hits:
    n = len(origins)
    acc = scene.accelerator
    # t: float64 distance, inf on a miss
    mh, position, normal, geo, uv, t = acc.intersect_surface(origins, dirs, tmax)
    obj = _object_of_geom(scene)[mh.geom]
    offset = np.full(n, acc.epsilon)
    for surf, better in _nearer_implicits(scene, origins, dirs, tmax, t, obj, offset, stats):
        p = origins[better] + t[better, None] * dirs[better]
        nrm = surf.normals(p, -dirs[better])
        position[better] = p
        normal[better] = nrm
        geo[better] = nrm
        uv[better] = 0.0
    return Hits(t, obj, position, normal, geo, uv, offset)


def _nearest(scene: BuiltScene, origins, dirs, tmax, stats):
    """(t, obj, offset) of the closest hits: `closest_hit` without the surface data that
    shadow rays never use (positions, normals, uv)."""
    acc = scene.accelerator
    mh = acc.intersect(origins, dirs, tmax)
    t = acc.distances(mh, origins, dirs)
    obj = _object_of_geom(scene)[mh.geom]
    offset = np.full(len(origins), acc.epsilon)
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
        # Only opaque meshes: visibility is Embree's any-hit query, 0 or 1.
        result = np.zeros((n, 3))
        if len(todo):
            blocked = scene.accelerator.occluded(origins, dirs, tmax, rows=todo)
            result[todo[~blocked]] = 1.0
        return result
    result = np.ones((n, 3))
    result[tmax <= 0] = 0.0
    o = origins[todo]
    d = dirs[todo]
    left = tmax[todo]
    for _ in range(layers):
        if len(todo) == 0:
            break
        t, obj, offset = _nearest(scene, o, d, left, stats)
        blocked = obj >= 0
        if not np.any(blocked):
            break
        m = mats[obj[blocked]]
        trans = m[:, MAT_TRANSMISSION]
        filt = trans[:, None] * m[:, MAT_COLOR:MAT_COLOR + 3]
        idx = todo[blocked]
        result[idx] *= filt
        go_on = trans > 0
        # continue through transparent occluders only
        cont = np.nonzero(blocked)[0][go_on]
        step = t[cont] + offset[cont]
        o = o[cont] + step[:, None] * d[cont]
        left = left[cont] - step
        d = d[cont]
        todo = todo[cont]
        keep = left > 0
        o, d, left, todo = o[keep], d[keep], left[keep], todo[keep]
    else:
        if len(todo):
            result[todo] = 0.0  # more transparent layers than we follow: call it dark
    return result
