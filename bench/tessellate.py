"""Tessellation throughput: a 1000 x 1000 torus with exact normals.

Prints vertices per second for the whole `tessellate` call and where the time
goes: evaluating the points (numba tape), the extra cost of the exact normals
(partials + cross product, fused into the same tape), welding/stitching the
grid (seams, poles, orientation), and finishing (singular normals, uv and the
validated Mesh, whose own checks are timed separately).

    .venv/bin/python bench/tessellate.py [n] [repeats]
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from fray.geometry.mesh import Mesh
from fray.geometry.surfaces import torus
from fray.geometry.tessellate import _Sampler, tessellate


def best(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times), float(np.median(times))


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    sf = torus(2.0, 0.7)
    tessellate(sf, resolution=(16, 16))  # trace, compile the tapes, load numba's cache

    runs = []
    for _ in range(repeats):
        st: dict = {}
        t0 = time.perf_counter()
        mesh = tessellate(sf, resolution=(n, n), stats=st)
        st["total"] = time.perf_counter() - t0
        runs.append(st)
    fastest = min(runs, key=lambda s: s["total"])

    smp = _Sampler(sf)
    s, t = np.meshgrid(np.linspace(*sf.s_range, n + 1), np.linspace(*sf.t_range, n + 1),
                       indexing="ij")
    s, t = s.ravel(), t.ravel()
    spans = (sf.s_range[1] - sf.s_range[0], sf.t_range[1] - sf.t_range[0])
    t_pos, _ = best(lambda: smp.points(s, t), repeats)
    t_pn, _ = best(lambda: smp.points_normals(s, t, spans), repeats)
    t_mesh, _ = best(lambda: Mesh(mesh.vertices, mesh.faces, mesh.normals, mesh.uv), repeats)

    total = fastest["total"]
    med = float(np.median([r["total"] for r in runs]))
    print(f"torus {n}x{n}: {mesh.n_vertices:,} vertices, {mesh.n_faces:,} faces, "
          f"normals {fastest['normals']}, {os.cpu_count()} CPUs")
    print(f"  tessellate: best {total * 1e3:7.1f} ms   median {med * 1e3:7.1f} ms   "
          f"-> {mesh.n_vertices / total / 1e6:.2f} M vertices/s")
    print(f"  evaluation (points only)      {t_pos * 1e3:7.1f} ms")
    print(f"  normals (extra, exact)        {max(t_pn - t_pos, 0.0) * 1e3:7.1f} ms")
    print(f"  welding + stitching           {fastest['weld_s'] * 1e3:7.1f} ms")
    print(f"  finish (crease/pole normals,  {fastest['finish_s'] * 1e3:7.1f} ms"
          f"   of which Mesh validation {t_mesh * 1e3:.1f} ms")
    print("          uv, Mesh)")


if __name__ == "__main__":
    main()
