"""Exact quadrics in a numba BVH against Embree on the same shapes tessellated.

Scenes: 10k, 100k, 1M random spheres, and the paper's fern of cones (depth 8: 9,841
cones; depth 10: 88,573). For each: build time (`QuadricAccelerator` from rows, and
`MeshAccelerator` from one mesh of all cones tessellated with ``--segments``, the
tessellation itself timed apart), and trace rates for 640x480 pinhole primary rays and
for 1M random rays (closest hit; the quadric side also returns float64 normals, Embree
only t and ids). Medians of ``--repeat`` runs, wall clock, ``--threads`` threads on
both sides.

Run: ``.venv/bin/python bench/quadrics.py`` (about 2 min on two cores), ``--quick``
for the small scenes only.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from fray.engine import quadric_layout as ql
from fray.engine.bvh import QuadricAccelerator
from fray.engine.embree import MeshAccelerator
from fray.geometry.mesh import Mesh

__all__ = ["fern", "fern_rows", "tessellated_cones", "canonical_cones", "main"]

WIDTH, HEIGHT = 640, 480


def _rot_z(d, degrees):
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    return np.array([c * d[0] - s * d[1], s * d[0] + c * d[1], d[2]])


def fern(p0, p1, r, depth):
    """The paper's ``Fern`` macro: yields (p0, r, p1, 0.8 r) per cone, depth first.

    An explicit stack instead of recursion, so depth is not bounded by Python's."""
    stack = [(np.asarray(p0, float), np.asarray(p1, float), float(r), depth)]
    while stack:
        p0, p1, r, k = stack.pop()
        yield p0, r, p1, 0.8 * r
        if k == 0:
            continue
        d = p1 - p0
        p2 = p0 + 0.5 * d
        stack.append((p1, p1 + 0.9 * _rot_z(d, 3), 0.8 * r, k - 1))
        stack.append((p1, p1 + 0.3 * _rot_z(d, 45), 0.8 * r, k - 1))
        stack.append((p2, p2 + 0.4 * _rot_z(d, -45), 0.9 * r, k - 1))


def fern_rows(depth, p0=(0.0, 0.0, 0.0), p1=(0.0, 1.0, 0.0), r=0.04):
    """Quadric rows of a fern: one `ql.cones` call over the generator's arrays."""
    a, r0, b, r1 = (np.array(x) for x in zip(*fern(p0, p1, r, depth), strict=True))
    return ql.cones(a, r0, b, r1), (a, r0, b, r1)


def tessellated_cones(p0, r0, p1, r1, segments):
    """All cones as one capped mesh, one template broadcast through every cone's frame."""
    _, t, b = _frames(p0, p1)
    phi = 2 * np.pi * np.arange(segments) / segments
    radial = np.cos(phi)[None, :, None] * t[:, None] + np.sin(phi)[None, :, None] * b[:, None]
    ring0 = p0[:, None] + r0[:, None, None] * radial
    ring1 = p1[:, None] + r1[:, None, None] * radial
    verts = np.concatenate([ring0, ring1, p0[:, None], p1[:, None]], axis=1)  # 2s + 2
    s = segments
    j = np.arange(s)
    k = (j + 1) % s
    tmpl = np.concatenate([np.stack([j, k, s + k], 1), np.stack([j, s + k, s + j], 1),
                           np.stack([np.full(s, 2 * s), k, j], 1),
                           np.stack([np.full(s, 2 * s + 1), s + j, s + k], 1)])
    n = len(p0)
    faces = tmpl[None] + (np.arange(n) * (2 * s + 2))[:, None, None]
    return Mesh(verts.reshape(-1, 3), faces.reshape(-1, 3).astype(np.int32))


def _frames(p0, p1):
    """Unit axis and two unit normals to it, per cone (the frame `tessellated_cones` uses)."""
    axis = p1 - p0
    axis = axis / np.linalg.norm(axis, axis=1, keepdims=True)
    helper = np.where((np.abs(axis[:, 0]) < 0.9)[:, None], [1.0, 0, 0], [0, 0, 1.0])
    b = np.cross(axis, helper)
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    return axis, np.cross(b, axis), b


def canonical_cones(p0, r0, p1, r1):
    """The alternative representation: every cone the unit cone (r 1 -> r1/r0 along z)
    under its own local -> world affine map (the XF path), for comparison."""
    axis, t, b = _frames(p0, p1)
    h = np.linalg.norm(p1 - p0, axis=1)
    lin = np.stack([t * r0[:, None], b * r0[:, None], axis * h[:, None]], axis=2)
    xf = np.concatenate([lin, p0[:, :, None]], axis=2).reshape(-1, 12)
    rows = ql.cones([0, 0, 0.0], 1.0, [0, 0, 1.0], r1 / r0, xf=np.arange(len(p0)))
    return rows, xf


def pinhole(lo, hi, width=WIDTH, height=HEIGHT, fov=40.0):
    """Primary rays framing the box (lo, hi) from the +z side."""
    c = 0.5 * (lo + hi)
    radius = 0.5 * np.linalg.norm(hi - lo)
    eye = c + np.array([0.0, 0.0, radius / np.tan(np.radians(fov) / 2) * 1.05])
    half = np.tan(np.radians(fov) / 2)
    x = ((np.arange(width) + 0.5) / width * 2 - 1) * half * width / height
    y = (1 - (np.arange(height) + 0.5) / height * 2) * half
    xx, yy = np.meshgrid(x, y)
    d = np.stack([xx, yy, -np.ones_like(xx)], -1).reshape(-1, 3)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.broadcast_to(eye, d.shape).copy(), d


def random_rays(lo, hi, n, seed=0):
    rng = np.random.default_rng(seed)
    o = rng.uniform(lo, hi, (n, 3))
    d = rng.normal(size=(n, 3))
    return o, d / np.linalg.norm(d, axis=1, keepdims=True)


def _median(f, repeat):
    times, out = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


def bench_scene(name, rows, cones, args):
    """One table row: builds and trace rates of quadrics and (for cones) Embree."""
    row = {"scene": name, "n": len(rows)}
    build, acc = _median(lambda: QuadricAccelerator(rows, threads=args.threads), args.repeat)
    row["q_build"] = build
    lo, hi = acc.bounds
    primary = pinhole(lo, hi)
    rand = random_rays(lo, hi, args.rays)
    tp, (t, _, _) = _median(lambda: acc.intersect(*primary), args.repeat)
    row["q_primary"] = len(t) / tp / 1e6
    row["hit"] = float(np.isfinite(t).mean())
    tr, _ = _median(lambda: acc.intersect(*rand), args.repeat)
    row["q_random"] = args.rays / tr / 1e6
    if cones is not None:
        crows, xf = canonical_cones(*cones)
        build, cacc = _median(lambda: QuadricAccelerator(crows, xf, threads=args.threads),
                              args.repeat)
        row["m_build"] = build
        tp, (tm, _, _) = _median(lambda: cacc.intersect(*primary), args.repeat)
        row["m_primary"] = len(tm) / tp / 1e6
        row["m_mask_diff"] = float((np.isfinite(tm) != np.isfinite(t)).mean())
        del cacc
        tess, mesh = _median(lambda: tessellated_cones(*cones, args.segments), 1)
        row["tessellate"] = tess
        row["triangles"] = mesh.n_faces
        eb, emb = _median(lambda: MeshAccelerator([mesh], threads=args.threads), 1)
        row["e_build"] = eb
        tp, hits = _median(lambda: emb.intersect(*primary), args.repeat)
        row["e_primary"] = len(hits) / tp / 1e6
        mismatch = (hits.hit != np.isfinite(t)).mean()
        row["mask_diff"] = float(mismatch)
        tr, _ = _median(lambda: emb.intersect(*rand), args.repeat)
        row["e_random"] = args.rays / tr / 1e6
        del emb, mesh
    return row


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--rays", type=int, default=1_000_000)
    ap.add_argument("--segments", type=int, default=16, help="cone tessellation for Embree")
    ap.add_argument("--quick", action="store_true", help="10k spheres and fern depth 8 only")
    args = ap.parse_args(argv)
    QuadricAccelerator(np.concatenate([ql.spheres([0, 0, 0.0], 1.0),
                                       ql.cones([0, 0, 0.0], 1.0, [0, 1, 0.0], 0.5)]),
                       threads=args.threads).intersect([0, 0, 5.0], [0, 0, -1.0])  # compile
    rng = np.random.default_rng(1)
    rows = []
    for n in (10_000,) if args.quick else (10_000, 100_000, 1_000_000):
        spheres = ql.spheres(rng.uniform(-1, 1, (n, 3)), 0.3 / n ** (1 / 3))
        rows.append(bench_scene(f"spheres {n // 1000}k", spheres, None, args))
    for depth in (8,) if args.quick else (8, 10):
        start = time.perf_counter()
        cones, params = fern_rows(depth)
        gen = time.perf_counter() - start
        r = bench_scene(f"fern depth {depth}", cones, params, args)
        r["generate"] = gen
        rows.append(r)
    print(f"threads {args.threads}, {WIDTH}x{HEIGHT} primary rays, {args.rays:,} random rays, "
          f"Embree cones at {args.segments} segments; rates in Mrays/s, times in s")
    head = ("scene", "n", "q_build", "q_primary", "q_random", "hit", "m_build", "m_primary",
            "tessellate", "e_build", "e_primary", "e_random", "mask_diff")
    print(" | ".join(f"{h:>11}" for h in head))
    for r in rows:
        cells = []
        for h in head:
            v = r.get(h, "")
            cells.append(f"{v:>11.3g}" if isinstance(v, float) else f"{v!s:>11}")
        print(" | ".join(cells))
    for r in rows:
        if "generate" in r:
            print(f"{r['scene']}: generator + ql.cones {r['generate']:.3f} s, "
                  f"{r['triangles']:,} triangles for Embree")


if __name__ == "__main__":
    main()
