"""Ray throughput: raw embreex against fray's MeshAccelerator.

Shoots 640x480 coherent primary rays from a pinhole camera at a ~1M-triangle sphere
and prints Mrays/s for raw ``EmbreeScene.run`` (primID only, one thread and split
over two) and for ``MeshAccelerator.intersect + surface``, with their ratios, so the
cost of fray's float64 bookkeeping on top of Embree stays visible.

Run: ``make bench`` or ``.venv/bin/python bench/throughput.py`` (about 40 s on two cores).
The last lines time fray's render pipeline (camera rays + intersection + shading) on the
same mesh against raw Embree on the same camera rays, at the same thread count (1 and
2), both timed in turns so that other load on the machine slows both alike.
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from embreex import rtcore_scene
from embreex.mesh_construction import TriangleMesh

from fray import look_at
from fray.engine.embree import MeshAccelerator
from fray.geometry.mesh import Mesh
from fray.geometry.primitives import sphere

__all__ = ["pinhole_rays", "raw_embree_rate", "accelerator_rate", "full_render_rates", "main"]

WIDTH, HEIGHT = 640, 480


def pinhole_rays(width: int = WIDTH, height: int = HEIGHT, eye=(0.0, 0.0, 3.0),
                 target=(0.0, 0.0, 0.0), fov_deg: float = 40.0):
    """Row-major primary rays through pixel centres: (origins, unit directions), float64."""
    return look_at(eye, target, fov=fov_deg).pixel_rays(width, height)


def _best(fn, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def raw_embree_rate(mesh: Mesh, origins, directions, threads: int = 1,
                    repeats: int = 5) -> float:
    """Mrays/s of bare ``EmbreeScene.run`` (INTERSECT, primID only) on ``mesh``.

    The scene is built and committed before timing; rays are converted to float32
    once and split into ``threads`` contiguous chunks. Best of ``repeats``.
    """
    scene = rtcore_scene.EmbreeScene()
    TriangleMesh(scene, mesh.vertices.astype(np.float32), mesh.faces)
    o = np.ascontiguousarray(origins, dtype=np.float32)
    d = np.ascontiguousarray(directions, dtype=np.float32)
    scene.run(o[:1], d[:1])  # commit the BVH outside the timing
    n = len(o)
    edges = np.linspace(0, n, threads + 1).astype(int)
    chunks = list(zip(edges[:-1], edges[1:], strict=True))
    if threads == 1:
        seconds = _best(lambda: scene.run(o, d), repeats)
    else:
        with ThreadPoolExecutor(threads) as pool:
            def go():
                list(pool.map(lambda ab: scene.run(o[ab[0]:ab[1]], d[ab[0]:ab[1]]), chunks))
            seconds = _best(go, repeats)
    return n / seconds / 1e6


def accelerator_rate(acc: MeshAccelerator, origins, directions, repeats: int = 5,
                     with_surface: bool = True, fused: bool = False) -> float:
    """Mrays/s of ``acc.intersect`` (+ ``acc.surface``) from float64 rays, or of
    ``acc.intersect_surface`` (both in one pass) when ``fused``. Best of repeats."""
    def go():
        if fused:
            acc.intersect_surface(origins, directions)
            return
        hits = acc.intersect(origins, directions)
        if with_surface:
            acc.surface(hits, origins, directions)
    go()  # compile / load the numba kernel outside the timing
    return len(origins) / _best(go, repeats) / 1e6


def _raw_runner(mesh: Mesh, origins, directions, threads: int, tmax=None,
                query: str = "INTERSECT"):
    """A function tracing these rays with bare ``EmbreeScene.run`` on ``threads``
    threads (contiguous chunks), rays converted to float32 and the BVH committed first."""
    scene = rtcore_scene.EmbreeScene()
    TriangleMesh(scene, mesh.vertices.astype(np.float32), mesh.faces)
    o = np.ascontiguousarray(origins, dtype=np.float32)
    d = np.ascontiguousarray(directions, dtype=np.float32)
    t = None if tmax is None else np.asarray(tmax, dtype=np.float32)
    scene.run(o[:1], d[:1])  # commit the BVH outside the timing
    edges = np.linspace(0, len(o), threads + 1).astype(int)
    chunks = list(zip(edges[:-1], edges[1:], strict=True))

    def one(ab):
        a, b = ab
        dists = None if t is None else t[a:b].copy()  # Embree overwrites it
        scene.run(o[a:b], d[a:b], dists=dists, query=query)

    if threads == 1:
        return lambda: one(chunks[0])
    pool = ThreadPoolExecutor(threads)
    return lambda: list(pool.map(one, chunks))


def _render_scene(mesh: Mesh, lights: bool):
    import fray

    return fray.Scene(
        camera=fray.look_at((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), fov=40),
        objects=[fray.obj(mesh, fray.plastic((0.8, 0.5, 0.3)))],
        lights=[fray.point_light((3.0, 3.0, 3.0), intensity=20.0)] if lights else [],
        max_depth=0,
    )


def _render_runner(mesh: Mesh, threads: int, lights: bool):
    """A function running `fray.render`'s per-band work on the whole 640x480 frame at
    1 spp (camera rays + intersection + Whitted shading, + one shadow ray per lit hit with
    `lights`), the scene already built (BVH excluded)."""
    from fray.engine.band import Band
    from fray.engine.build import build
    from fray.engine.implicit import TraceStats
    from fray.engine.integrators import get_integrator
    from fray.engine.renderer import render_band

    scene = _render_scene(mesh, lights)
    band = Band(build(scene, threads=threads), scene,
                np.arange(WIDTH * HEIGHT, dtype=np.int64), 1, 0, TraceStats())
    whitted = get_integrator("whitted")
    return lambda: render_band(band, whitted, WIDTH, HEIGHT)


def _shadow_rays(mesh: Mesh):
    """The shadow rays fray traces for the point-light scene: (origins, dirs, tmax)."""
    from fray.engine.integrators import whitted

    seen = []
    real = whitted.shadow_transmittance

    def spy(built, o, d, tmax, *args, **kw):
        seen.append((o, d, tmax))
        return real(built, o, d, tmax, *args, **kw)

    whitted.shadow_transmittance = spy
    try:
        _render_runner(mesh, 1, True)()
    finally:
        whitted.shadow_transmittance = real
    o, d, tmax = seen[0]
    traced = tmax > 0
    return o[traced], d[traced], tmax[traced]


def _best_interleaved(fns: dict, repeats: int) -> dict:
    """Best wall time of each function, the functions taking turns so that a machine
    busy for a while slows all of them alike."""
    for fn in fns.values():
        fn()  # warm up: numba kernels, BVH commit, pools
    best = dict.fromkeys(fns, np.inf)
    for _ in range(repeats):
        for key, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            best[key] = min(best[key], time.perf_counter() - t0)
    return best


def full_render_rates(mesh: Mesh, origins, directions, threads: int, repeats: int = 7):
    """Camera rays per second (M) at ``threads`` threads of: raw embreex on the primary
    rays ("raw"), fray ambient-only ("ambient"), fray with a point light ("light"), and
    raw embreex on the primary plus the light's shadow rays ("raw+shadow")."""
    so, sd, st = _shadow_rays(mesh)
    raw = _raw_runner(mesh, origins, directions, threads)
    raw_shadow = _raw_runner(mesh, so, sd, threads, tmax=st, query="OCCLUDED")
    fns = {"raw": raw,
           "ambient": _render_runner(mesh, threads, False),
           "light": _render_runner(mesh, threads, True),
           "raw+shadow": lambda: (raw(), raw_shadow())}
    best = _best_interleaved(fns, repeats)
    return {k: WIDTH * HEIGHT / v / 1e6 for k, v in best.items()}, len(so)


def main() -> None:
    import numba

    t0 = time.perf_counter()
    mesh = sphere(radius=1.0, segments=1000, rings=501)
    t_mesh = time.perf_counter() - t0
    origins, directions = pinhole_rays()
    n = len(origins)
    print(f"mesh: {mesh.n_faces:,} triangles (built in {t_mesh:.2f} s); "
          f"{WIDTH}x{HEIGHT} = {n:,} primary rays")

    raw1 = raw_embree_rate(mesh, origins, directions, threads=1)
    raw2 = raw_embree_rate(mesh, origins, directions, threads=2)
    rates = {}
    for threads in (1, 2):
        t0 = time.perf_counter()
        acc = MeshAccelerator([mesh], threads=threads)
        t_build = time.perf_counter() - t0
        hit = acc.intersect(origins, directions).hit.mean()
        rates[threads] = (accelerator_rate(acc, origins, directions, with_surface=False),
                          accelerator_rate(acc, origins, directions),
                          accelerator_rate(acc, origins, directions, fused=True))
        print(f"MeshAccelerator(threads={threads}): built in {t_build:.2f} s, "
              f"{100 * hit:.0f}% of rays hit")

    print(f"{'':38s} {'Mrays/s':>8s} {'vs raw 1T':>10s}")
    rows = [("raw embreex run, primID, 1 thread", raw1),
            ("raw embreex run, primID, 2 threads", raw2)]
    for threads, (isect, full, fused) in rates.items():
        rows.append((f"intersect, {threads} thread(s)", isect))
        rows.append((f"intersect + surface, {threads} thread(s)", full))
        rows.append((f"intersect_surface, {threads} thread(s)", fused))
    for label, rate in rows:
        print(f"{label:38s} {rate:8.2f} {rate / raw1:9.2f}x")
    print(f"2-thread speed-up: raw {raw2 / raw1:.2f}x, "
          f"intersect_surface {rates[2][2] / rates[1][2]:.2f}x; "
          f"intersect_surface / raw at 2 threads: {rates[2][2] / raw2:.2f}")

    print()
    print(f"fray.render on the same mesh, {WIDTH}x{HEIGHT}, 1 spp, scene build excluded; "
          "Mrays/s count camera rays.\n"
          "fray/raw: against raw embreex (primID) on the same camera rays at the same "
          "thread count;\nfray/same: against raw embreex on all the rays fray traces there "
          "(camera + shadow rays).")
    print(f"  {'threads':7s}  {'scene':40s} {'fray':>6s} {'raw':>6s} {'fray/raw':>9s} "
          f"{'same':>6s} {'fray/same':>9s}")
    n_shadow = 0
    for threads in (1, 2):
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        r, n_shadow = full_render_rates(mesh, origins, directions, threads)
        for key, same, what in (("ambient", "raw", "ambient only"),
                                ("light", "raw+shadow",
                                 "point light (+1 shadow ray per lit hit)")):
            print(f"  {threads:7d}  {what:40s} {r[key]:6.2f} {r['raw']:6.2f} "
                  f"{r[key] / r['raw']:9.2f} {r[same]:6.2f} {r[key] / r[same]:9.2f}")
    print(f"(the point light adds {n_shadow:,} shadow rays, OCCLUDED queries: with them "
          "even raw embreex\nreaches only the 'same' rate, so fray/raw cannot exceed "
          "same/raw there)")


if __name__ == "__main__":
    main()
