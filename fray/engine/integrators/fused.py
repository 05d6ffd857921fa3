"""The path integrator's fused route: whole paths per sample in one numba kernel
(`fused_kernels.path_kernel`), for scenes the numba BVH can trace alone.

The wavefront route (`path.radiance`) runs a handful of kernels per bounce with NumPy
gathers and compaction between them on the calling thread, while the other threads
wait; here each chunk of samples is traced to the end of its paths on whichever thread
takes it. Eligible (`eligible`): no implicit surfaces (the marcher is not a numba
BVH), no textured material (textures are evaluated per hit by tapes, outside numba),
and meshes of at most MAX_TRIANGLES triangles in all, which go into one numba BVH with
the exact shapes as `quadric_layout.TRIANGLE` rows (float64, Moller-Trumbore); on
bigger meshes Embree's tree wins. Everything else takes the wavefront.

The kernel traces the camera rays too (`path.radiance_and_hits`, which the driver asks
first), so a render makes no NumPy pass per bounce at all. A triangle's hit is the
numba BVH's, so with meshes the image differs from the wavefront's (Embree's hits) in
its last bits (same estimator, same samples: equal in expectation); with exact shapes
only the trace is the same tree's and the image, AOVs included, the wavefront's to the
bit.
"""

from __future__ import annotations

import os
import weakref

import numpy as np

from .. import quadric_layout as ql
from ..tracer import _QUADRIC_OFFSET

__all__ = ["MAX_TRIANGLES", "eligible", "radiance"]

# Largest mesh triangle count (all meshes) the fused route takes (measured, see
# `bench/path_speed.py --mesh`): above it Embree's closest hits pay for the glue.
MAX_TRIANGLES = 20_000
# FRAY_PATH_FUSED=0 keeps every scene on the wavefront (a benchmark's before/after)
ENABLED = os.environ.get("FRAY_PATH_FUSED", "1") != "0"


def eligible(built) -> bool:
    """Whether the fused route can render `built` (see the module docstring)."""
    return (ENABLED and not built.implicits and getattr(built, "texturing", None) is None
            and built.accelerator.n_triangles <= MAX_TRIANGLES)


class _Tables:
    """What `path_kernel` traces: the BVH's arrays and per-row object ids, and for
    triangle rows their vertex normals (tri_of[row]: the row of vertex_normals)."""

    def __init__(self, built) -> None:
        from ..bvh import QuadricAccelerator  # on use, as build.py does

        qacc, meshes = built.quadrics, built.accelerator.meshes
        if not meshes:  # the tracer's own tree: the same hits, to the bit
            acc = qacc if qacc is not None else QuadricAccelerator(
                np.zeros((0, ql.ROW)), map=built.accelerator.map)
            objects = np.asarray(built.quadric_objects if qacc is not None else [], np.int64)
            normals = []
        else:  # one tree over the exact shapes (in their leaf order) and the triangles
            rows, ids, normals = [], [], []
            if qacc is not None:
                _, qrows, _, _, qorder = qacc.tables
                rows.append(qrows)
                ids.append(np.asarray(built.quadric_objects, np.int64)[qorder])
            for mesh, oid in zip(meshes, built.mesh_objects, strict=True):
                f = mesh.faces.astype(np.int64)
                v, vn = mesh.vertices, mesh.shading_normals()
                rows.append(ql.triangles(v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]))
                ids.append(np.full(len(f), oid, np.int64))
                normals.append(np.concatenate([vn[f[:, 0]], vn[f[:, 1]], vn[f[:, 2]]], axis=1))
            # split on every axis: a mesh's large flat triangles (a floor, walls) overlap
            # every plane of the longest axis, and its tree is small (MAX_TRIANGLES)
            acc = QuadricAccelerator(np.concatenate(rows),
                                     qacc.xforms if qacc is not None else None,
                                     map=built.accelerator.map, all_axes=True)
            objects = np.concatenate(ids)
        self.bvh = acc.bvh
        self.nodes, self.prims, self.inv, self.n_bvh, order = acc.tables
        # int32 as the driver's hit ids, so that the per-ray steps `direct` and
        # `scatter_one` see the wavefront's types (one specialization each)
        self.obj_of = np.ascontiguousarray(objects[order], np.int32) if len(order) else \
            np.zeros(1, np.int32)
        if normals:
            self.vertex_normals = np.ascontiguousarray(np.concatenate(normals))
            n_quadric = 0 if qacc is None else qacc.n_prims
            self.tri_of = np.ascontiguousarray(order - n_quadric)  # < 0 for quadric rows
        else:
            self.vertex_normals = np.zeros((1, 9))
            self.tri_of = np.zeros(1, np.int64)


_CACHE: dict = {}  # id(built) -> (weak reference to it, its _Tables)


def _tables(built) -> _Tables:
    """The scene's `_Tables`, made on its first band and kept while it lives."""
    key = id(built)
    hit = _CACHE.get(key)
    if hit is not None and hit[0]() is built:
        return hit[1]
    tables = _Tables(built)
    _CACHE[key] = (weakref.ref(built, lambda _: _CACHE.pop(key, None)), tables)
    return tables


def radiance(band, origins, dirs, first, shared):
    """(radiance (n, 3), camera hits) of the band's n camera rays, as `path.radiance`:
    `first` their closest hits (`tracer.Hits`), or None to trace them here too (the
    hits returned, for the driver's first-hit AOVs); `shared` is the light and sky
    set-up (`path._Shared`); the AOVs go to the arrays it put in band.aovs."""
    from ..tracer import Hits
    from .fused_kernels import path_kernel  # its kernels load on a fused render only

    built, scene = band.built, band.scene
    tb = _tables(built)
    n = len(dirs)
    rad = band.buffer("radiance", (n, 3))  # the band's buffers: see `Band.buffer`
    if not origins.flags.c_contiguous:  # the driver's broadcast eye
        buf = band.buffer("origins", (n, 3))
        np.copyto(buf, origins)
        origins = buf
    dirs = np.ascontiguousarray(dirs)
    camera = first is None
    if camera:
        first = Hits(*(band.buffer(f"hits.{k}", shape, dtype) for k, shape, dtype in (
            ("t", (n,), np.float64), ("obj", (n,), np.int32), ("position", (n, 3), np.float64),
            ("normal", (n, 3), np.float64), ("geo_normal", (n, 3), np.float64),
            ("uv", (n, 2), np.float64), ("offset", (n,), np.float64))))
        first.uv.fill(0.0)  # the path integrator has no uv (no textures on this route)
    hits = [np.ascontiguousarray(x) for x in (first.t, first.obj, first.position,
                                              first.normal, first.geo_normal, first.offset)]
    s = shared

    def work(a, b):
        path_kernel(a, b, origins, dirs, camera, *hits, tb.nodes, tb.prims, tb.inv, tb.n_bvh,
                    tb.obj_of, tb.tri_of, tb.vertex_normals, *tb.bvh.stacks(),
                    _QUADRIC_OFFSET, float(built.scale), s.materials, s.lights,
                    s.area_lights, s.emitter_of, s.tris, s.env, s.env_light, s.cdf, s.pick,
                    s.nee, s.horizon, s.zenith, band.pixels, band.spp, band.seed,
                    s.sampler, scene.max_depth, s.roulette_depth, rad, s.albedo, s.normal)
    band.each(work, n)
    return rad, first
