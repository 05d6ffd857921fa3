"""Ray queries against triangle meshes through Embree (embreex).

This is the only module of fray that imports embreex. Embree works in float32 with
tnear fixed at 0, so `MeshAccelerator`:

- builds the BVH in a local frame (vertices minus the scene's bounds centre), so a
  scene far from the origin keeps float32 precision where its triangles are;
- recomputes every hit in float64 against the float64 vertices (`surface`), so
  positions are exact to float64 rounding, not to Embree's float32 t;
- gives each surface hit its float32 error bound and its shadow-terminator lift
  (`embree_kernels.surface_kernel`), from which secondary rays are spawned
  (`fray.engine.spawn`), because a ray starting on a surface would hit it again;
  `epsilon`, a scene-scaled step, remains for stepping along a ray through a hit.

``EmbreeScene.run`` traces on one thread and releases the GIL, so rays are split into
contiguous chunks that the calling thread and a pool share (`MeshAccelerator.map`, which
the renderer's nogil kernels use too). Each ray is independent, so results do not
depend on the number of threads.
"""

from __future__ import annotations

import os
import threading
import weakref
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from fray.geometry.mesh import Mesh

from .embree_kernels import (
    distance_kernel,
    local32_kernel,
    store_hits_kernel,
    surface_kernel,
)
from .layout import VERTEX_WIDTH, VTX_NORMAL, VTX_POS, VTX_UV

__all__ = ["MeshAccelerator", "MeshHits"]

# Below this many rays per chunk, the pool costs more than it saves.
_MIN_CHUNK = 4096
# Chunks per thread and Embree batch: more balance the load, each costs a pool round trip.
_CHUNKS_PER_THREAD = 4
_NO_ROWS = np.zeros(0, np.int64)


@dataclass(frozen=True, slots=True)
class MeshHits:
    """Closest hits of a batch of rays.

    ``t`` is in units of the given direction's length (the hit is at o + t * d), inf
    for a miss; ``geom`` is the index of the mesh in the accelerator's list (-1 for a
    miss); ``prim`` the triangle within it; ``u, v`` Embree's barycentrics, with
    P = (1 - u - v) * v0 + u * v1 + v * v2 (float32 precision).
    """

    t: np.ndarray
    geom: np.ndarray
    prim: np.ndarray
    u: np.ndarray
    v: np.ndarray

    @property
    def hit(self) -> np.ndarray:
        """Boolean mask of the rays that hit something."""
        return self.geom >= 0

    def __len__(self) -> int:
        return self.t.shape[0]


def _rays(origins, directions) -> tuple[np.ndarray, np.ndarray]:
    o = np.asarray(origins, dtype=np.float64)
    d = np.asarray(directions, dtype=np.float64)
    if o.ndim == 1:
        o = o[None, :]
    if d.ndim == 1:
        d = d[None, :]
    if o.ndim != 2 or o.shape[1] != 3 or d.ndim != 2 or d.shape[1] != 3:
        raise ValueError(f"origins and directions must be (n, 3), got {o.shape}, {d.shape}")
    if o.shape[0] != d.shape[0]:
        if o.shape[0] == 1:
            o = np.broadcast_to(o, d.shape)
        elif d.shape[0] == 1:
            d = np.broadcast_to(d, o.shape)
        else:
            raise ValueError(f"{o.shape[0]} origins but {d.shape[0]} directions")
    return o, d


class _Pass:
    """One `MeshAccelerator.map` call: its chunks, taken in turn by whichever thread is
    free. The caller waits for the chunks taken to finish, not for every helper to run:
    a helper the OS has not scheduled yet (a loaded machine) finds no chunk left when it
    starts and does nothing, instead of stalling the pass until it gets a time slice."""

    def __init__(self, work, chunks):
        self._work, self._chunks = work, chunks
        self._next = 0
        self._busy = 0  # chunks taken, not yet finished
        self._idle = threading.Condition()
        self.error = None  # a helper's exception, raised by the caller

    def drain(self, helper=False):
        while True:
            with self._idle:
                k = self._next
                if k >= len(self._chunks):
                    return
                self._next += 1
                self._busy += 1
            try:
                self._work(*self._chunks[k])
            except BaseException as e:
                with self._idle:
                    self._next = len(self._chunks)
                    self.error = self.error or e
                if not helper:
                    raise
                return
            finally:
                with self._idle:
                    self._busy -= 1
                    if not self._busy:
                        self._idle.notify_all()

    def stop(self):
        """Let no thread take another chunk."""
        with self._idle:
            self._next = len(self._chunks)

    def wait(self):
        """Until every chunk taken so far is finished."""
        with self._idle:
            while self._busy:
                self._idle.wait()


class MeshAccelerator:
    """One Embree scene over a list of meshes; ``geom`` i in results is ``meshes[i]``.

    ``threads`` is how many threads share each batch of rays: the caller and threads - 1
    pool threads (default: all CPUs). The BVH is built and committed in the constructor,
    so queries from several threads are safe. With no meshes, every ray misses and
    Embree is never called.
    """

    def __init__(self, meshes: list[Mesh], threads: int | None = None) -> None:
        meshes = tuple(meshes)
        for i, m in enumerate(meshes):
            if not isinstance(m, Mesh):
                raise TypeError(f"meshes[{i}] is a {type(m).__name__}, not a Mesh")
        self._meshes = meshes
        self._threads = max(1, int(threads if threads is not None else (os.cpu_count() or 1)))
        if meshes:
            lo = np.min([m.bounds()[0] for m in meshes], axis=0)
            hi = np.max([m.bounds()[1] for m in meshes], axis=0)
        else:
            lo = hi = np.zeros(3)
        self._lo, self._hi = lo, hi
        self._center = 0.5 * (lo + hi)
        # float32 in the local frame resolves ~6e-8 of the scene's extent; a secondary ray
        # started this far off the surface cannot re-hit it at t ~ 0 (tnear is fixed at 0).
        self._epsilon = max(1e-6, 1e-5 * float(np.linalg.norm(hi - lo)))

        n_v = np.array([m.n_vertices for m in meshes], dtype=np.int64)
        n_f = np.array([m.n_faces for m in meshes], dtype=np.int64)
        v_off = np.concatenate([[0], np.cumsum(n_v)[:-1]]).astype(np.int64)
        self._face_offset = np.concatenate([[0], np.cumsum(n_f)[:-1]]).astype(np.int64)
        if meshes:
            vertices = np.concatenate([m.vertices for m in meshes])
            normals = np.concatenate([m.shading_normals() for m in meshes])
            uv = np.concatenate(
                [m.uv if m.uv is not None else np.zeros((m.n_vertices, 2)) for m in meshes]
            )
            self._faces = np.concatenate(
                [m.faces.astype(np.int64) + o for m, o in zip(meshes, v_off, strict=True)]
            )
        else:
            vertices = np.zeros((0, 3))
            normals = np.zeros((0, 3))
            uv = np.zeros((0, 2))
            self._faces = np.zeros((0, 3), dtype=np.int64)
        # What the surface kernels read of a vertex, interleaved in one 64-byte row
        # (float64, columns layout.VTX_*).
        self._vdata = np.empty((len(vertices), VERTEX_WIDTH))
        self._vdata[:, VTX_POS:VTX_POS + 3] = vertices
        self._vdata[:, VTX_NORMAL:VTX_NORMAL + 3] = normals
        self._vdata[:, VTX_UV:VTX_UV + 2] = uv

        self._scene = None
        if meshes:
            # embreex (and Embree's and TBB's libraries) load only for a scene with meshes:
            # 7 ms of CPU per process otherwise (measured), with no ray ever traced.
            from embreex import rtcore_scene
            from embreex.mesh_construction import TriangleMesh

            scene = rtcore_scene.EmbreeScene()
            local = (vertices - self._center).astype(np.float32)
            # One geometry for all meshes (10,000 meshes would otherwise be 10,000
            # geometries to commit); a hit's mesh comes back from its primitive id
            # (`store_hits_kernel`). Faces are global indices into the one vertex array.
            self._geometries = [TriangleMesh(scene, np.ascontiguousarray(local),
                                             self._faces.astype(np.int32))]
            # Commit now (Embree commits at the first run), not racily in worker threads.
            scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))
            self._scene = scene
        self._pool = None
        if self._threads > 1:
            # the calling thread takes chunks too (`map`), so it needs threads - 1 helpers
            self._pool = ThreadPoolExecutor(self._threads - 1, thread_name_prefix="fray-embree")
            weakref.finalize(self, self._pool.shutdown, wait=False)

    # -- properties ------------------------------------------------------------------

    @property
    def meshes(self) -> tuple[Mesh, ...]:
        return self._meshes

    @property
    def threads(self) -> int:
        return self._threads

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) of all meshes; zeros when there are none."""
        return self._lo.copy(), self._hi.copy()

    @property
    def center(self) -> np.ndarray:
        """Origin of the local float32 frame Embree works in."""
        return self._center.copy()

    @property
    def epsilon(self) -> float:
        """Offset for secondary-ray origins: 1e-5 of the bounds diagonal, at least 1e-6.

        Embree's tnear is fixed at 0, so a ray leaving a surface must start off it.
        """
        return self._epsilon

    @property
    def n_triangles(self) -> int:
        return int(self._faces.shape[0])

    def offset(self, positions, normals, directions) -> np.ndarray:
        """Secondary-ray origins: ``positions`` moved `epsilon` along ``normals``, to the
        side ``directions`` leave on (so reflected and refracted rays both clear)."""
        p, n = np.asarray(positions, np.float64), np.asarray(normals, np.float64)
        side = np.sign(np.einsum("ij,ij->i", n, np.asarray(directions, np.float64)))
        side[side == 0] = 1.0
        return p + (self._epsilon * side)[:, None] * n

    # -- queries ---------------------------------------------------------------------

    def _prepare(self, origins, directions, tmax, rows=None):
        """Validate a batch; return n and a function giving a chunk's float32 rays.

        With ``rows``, the batch is those rays only (n = len(rows)), gathered during the
        float32 conversion instead of in a float64 copy first. The conversion runs per
        chunk (`local32_kernel`, without the GIL), so it is shared out over the threads.
        """
        o, d = _rays(origins, directions)
        tm = np.asarray(tmax, dtype=np.float64)
        if np.isnan(tm).any() or (tm < 0).any():
            raise ValueError("tmax must be >= 0 (and not NaN)")
        tm = np.broadcast_to(tm, (o.shape[0],))
        if rows is None:
            n = o.shape[0]
            rows = _NO_ROWS
        else:
            rows = np.ascontiguousarray(rows, dtype=np.int64)
            if rows.ndim != 1 or (len(rows) and (rows.min() < 0 or rows.max() >= o.shape[0])):
                raise ValueError(f"rows must be indices of the {o.shape[0]} rays")
            n = len(rows)
        center = self._center

        def chunk(a: int, b: int):
            o32 = np.empty((b - a, 3), np.float32)
            d32 = np.empty((b - a, 3), np.float32)
            t32 = np.empty(b - a, np.float32)  # a fresh array: Embree overwrites it
            local32_kernel(o, d, tm, center, rows, a, b, o32, d32, t32)
            return o32, d32, t32

        return n, chunk

    def _chunks(self, n: int, per_thread: int) -> list[tuple[int, int]]:
        if self._threads == 1:
            return [(0, n)]
        k = max(1, min(per_thread * self._threads, n // _MIN_CHUNK))
        edges = np.linspace(0, n, k + 1).astype(np.int64)
        return [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:], strict=True)]

    def map(self, work, n: int, per_thread: int = _CHUNKS_PER_THREAD) -> None:
        """Call ``work(a, b)`` over contiguous chunks covering range(n) on this
        accelerator's threads: the caller and threads - 1 helpers take the next chunk as
        they become free.

        For nogil kernels that treat each item on their own, so that results do not
        depend on the chunking. Several chunks per thread balance uneven work (Embree:
        sky rays are cheap); one per thread suits work that is even.
        """
        chunks = self._chunks(n, per_thread)
        if len(chunks) == 1 or self._pool is None:
            for a, b in chunks:
                work(a, b)
            return
        p = _Pass(work, chunks)
        for _ in range(min(self._threads, len(chunks)) - 1):
            self._pool.submit(p.drain, True)
        try:
            p.drain()
        except BaseException:  # Ctrl-C or an error: let the helpers stop at their chunk
            p.stop()
            raise
        finally:
            p.wait()  # no helper may still be writing when we return
        if p.error is not None:
            raise p.error

    def intersect(self, origins, directions, tmax=np.inf, rows=None) -> MeshHits:
        """Closest hits with t in (0, tmax]; directions need not be unit length.

        ``t`` is measured in units of each direction's length. Rays with NaN or zero
        directions miss. With ``rows`` (indices into the rays, and into tmax if it is
        an array), only those rays are traced and the result has one entry per row.
        """
        return self._intersect(origins, directions, tmax, rows, None)

    def intersect_surface(self, origins, directions, tmax=np.inf, pre=None, post=None):
        """`intersect` and `surface` in one go: (hits, position, shading normal, geometric
        normal, uv, t64, lift, err), t64 being the float64 `distances`, lift and err the
        spawn data of `embree_kernels.surface_kernel`.

        Each chunk of rays is refined in float64 by the thread that traced it, as soon
        as Embree answers, while its rays and hits are still in that core's cache.
        ``pre(a, b)`` and ``post(a, b)``, if given, run on the same thread just before
        rays a..b are handed to Embree (it may lower the chunk's entries of a tmax array
        given here, e.g. to another accelerator's hits), and ``post(a, b, geom, out)``
        after their surface data is written (``out``: the seven arrays above), to merge
        in those hits: a caller's whole closest-hit query is one pass over the rays.
        """
        o, d = _rays(origins, directions)
        n = o.shape[0]
        out = (np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 2)),
               np.empty(n), np.empty((n, 3)), np.empty(n))
        hits = self._intersect(o, d, tmax, None, out, pre, post)
        return (hits, *out)

    def _intersect(self, origins, directions, tmax, rows, surface, pre=None, post=None):
        n, chunk = self._prepare(origins, directions, tmax, rows)
        if not n or (self._scene is None and surface is None):
            return MeshHits(np.full(n, np.inf), np.full(n, -1, dtype=np.int32),
                            np.full(n, -1, dtype=np.int32), np.zeros(n), np.zeros(n))
        t = np.empty(n)
        geom = np.empty(n, dtype=np.int32)
        prim = np.empty(n, dtype=np.int32)
        u = np.empty(n)
        v = np.empty(n)
        scene = self._scene
        if surface is not None:
            o, d = _rays(origins, directions)
            pos, ns, ng, tex, t64, lift, err = surface

        def work(a: int, b: int) -> None:
            if pre is not None:
                pre(a, b)
            if scene is None:  # no meshes: every ray misses, Embree is not called
                geom[a:b] = prim[a:b] = -1
                t[a:b] = np.inf
                u[a:b] = v[a:b] = 0.0
            else:
                o32, d32, t32 = chunk(a, b)
                r = scene.run(o32, d32, dists=t32, output=1)
                store_hits_kernel(r["geomID"], r["primID"], r["tfar"], r["u"], r["v"], a,
                                  self._face_offset, geom, prim, t, u, v)
            if surface is not None:
                surface_kernel(geom, prim, u, v, o, d, self._vdata, self._faces,
                               self._face_offset, a, b, pos, ns, ng, tex, t64,
                               self._center, lift, err)
            if post is not None:
                post(a, b, geom, surface)

        self.map(work, n)
        return MeshHits(t, geom, prim, u, v)

    def occluded(self, origins, directions, tmax=np.inf, rows=None) -> np.ndarray:
        """True where something lies on the ray within (0, tmax] (any hit, not the closest).

        With ``rows`` (indices, as in `intersect`), only those rays are traced; one
        answer per row.
        """
        n, chunk = self._prepare(origins, directions, tmax, rows)
        out = np.zeros(n, dtype=bool)
        if n and self._scene is not None:
            scene = self._scene

            def work(a: int, b: int) -> None:
                o32, d32, t32 = chunk(a, b)
                out[a:b] = scene.run(o32, d32, dists=t32, query="OCCLUDED") == 0

            self.map(work, n)
        return out

    def _check_hits(self, hits: MeshHits, origins, directions):
        o, d = _rays(origins, directions)
        n = len(hits)
        if o.shape[0] != n:
            raise ValueError(f"{n} hits but {o.shape[0]} rays")
        geom = np.ascontiguousarray(hits.geom, dtype=np.int32)
        if n and (self._scene is None or geom.max() >= len(self._meshes)):
            if (geom >= 0).any():
                raise ValueError("hits refer to meshes this accelerator does not have")
        return n, geom, o, d

    def surface(self, hits: MeshHits, origins, directions, t=None):
        """Surface data at ``hits`` of these rays, recomputed in float64.

        Returns (position (n, 3), shading normal (n, 3), geometric normal (n, 3),
        uv (n, 2)). Each hit is re-intersected in float64 with the triangle Embree
        found, so positions lie on the float64 triangle and on the ray. The shading
        normal interpolates the mesh's per-vertex normals; the geometric normal is the
        face's, outward by winding (not flipped toward the ray). uv is zero for meshes
        without uv. Misses get NaN positions and zero normals and uv.

        ``t``, an optional (n,) float64 array, receives `distances` in the same pass.
        """
        n, geom, o, d = self._check_hits(hits, origins, directions)
        pos = np.empty((n, 3))
        ns = np.empty((n, 3))
        ng = np.empty((n, 3))
        tex = np.empty((n, 2))
        if t is None:
            t = np.empty(n)
        elif t.shape != (n,) or t.dtype != np.float64:
            raise ValueError(f"t must be a float64 array of shape ({n},)")
        if n:
            self._surface_chunks(hits, o, d, pos, ns, ng, tex, t, np.empty((n, 3)),
                                 np.empty(n), geom)
        return pos, ns, ng, tex

    def _surface_chunks(self, hits, o, d, pos, ns, ng, tex, t, lift, err, geom=None):
        geom = np.ascontiguousarray(hits.geom, dtype=np.int32) if geom is None else geom
        prim = np.ascontiguousarray(hits.prim, dtype=np.int32)
        u = np.ascontiguousarray(hits.u, dtype=np.float64)
        v = np.ascontiguousarray(hits.v, dtype=np.float64)
        self.map(lambda a, b: surface_kernel(geom, prim, u, v, o, d, self._vdata, self._faces,
                                               self._face_offset, a, b, pos, ns, ng, tex, t,
                                               self._center, lift, err),
                  len(geom))

    def distances(self, hits: MeshHits, origins, directions) -> np.ndarray:
        """Float64 distance (P - o) . d of each hit's `surface` position P; inf for misses.

        Bit-identical to what ``surface`` gives, without its normals and uv: what a
        shadow ray needs, where Embree's float32 ``hits.t`` is too coarse to restart from.
        """
        n, geom, o, d = self._check_hits(hits, origins, directions)
        t = np.empty(n)
        if n:
            prim = np.ascontiguousarray(hits.prim, dtype=np.int32)
            u = np.ascontiguousarray(hits.u, dtype=np.float64)
            v = np.ascontiguousarray(hits.v, dtype=np.float64)
            self.map(lambda a, b: distance_kernel(geom, prim, u, v, o, d, self._vdata,
                                                    self._faces, self._face_offset, a, b, t),
                      n)
        return t
