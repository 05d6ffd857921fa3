"""Ray throughput: raw embreex against fray's MeshAccelerator.

Shoots 640x480 coherent primary rays from a pinhole camera at a ~1M-triangle sphere
and prints Mrays/s for raw ``EmbreeScene.run`` (primID only, one thread and split
over two) and for ``MeshAccelerator.intersect + surface``, with their ratios, so the
cost of fray's float64 bookkeeping on top of Embree stays visible.

Run: ``make bench`` or ``.venv/bin/python bench/throughput.py`` (about 30 s on two cores).
The last lines time the whole `fray.render` pipeline on the same mesh, as a fraction of
raw Embree at the same thread count.
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from embreex import rtcore_scene
from embreex.mesh_construction import TriangleMesh

from fray.geometry.mesh import Mesh
from fray.geometry.primitives import sphere
from fray.render.embree import MeshAccelerator

__all__ = ["pinhole_rays", "raw_embree_rate", "accelerator_rate", "main"]

WIDTH, HEIGHT = 640, 480


def pinhole_rays(width: int = WIDTH, height: int = HEIGHT, eye=(0.0, 0.0, 3.0),
                 target=(0.0, 0.0, 0.0), fov_deg: float = 40.0):
    """Row-major primary rays through pixel centres: (origins, unit directions), float64."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, [0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    half = np.tan(np.radians(fov_deg) / 2)
    x = ((np.arange(width) + 0.5) / width * 2 - 1) * half * width / height
    y = (1 - (np.arange(height) + 0.5) / height * 2) * half
    d = forward + x[None, :, None] * right + y[:, None, None] * up
    d = d.reshape(-1, 3)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.broadcast_to(eye, d.shape).copy(), d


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
                     with_surface: bool = True) -> float:
    """Mrays/s of ``acc.intersect`` (+ ``acc.surface``) from float64 rays. Best of repeats."""
    def go():
        hits = acc.intersect(origins, directions)
        if with_surface:
            acc.surface(hits, origins, directions)
    go()  # compile / load the numba kernel outside the timing
    return len(origins) / _best(go, repeats) / 1e6


def full_render_rate(mesh: Mesh, threads: int, lights: bool, repeats: int = 3):
    """Mrays/s (camera rays per second) of `fray.render` on `mesh` at 640x480, 1 spp,
    scene build (BVH) excluded: camera rays + intersection + shading (+ one shadow ray
    per hit when `lights`)."""
    import fray
    from fray.render import renderer

    scene = fray.Scene(
        camera=fray.look_at((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), fov=40),
        objects=[fray.obj(mesh, fray.plastic((0.8, 0.5, 0.3)))],
        lights=[fray.point_light((3.0, 3.0, 3.0), intensity=20.0)] if lights else [],
        max_depth=0,
    )
    built = renderer.build(scene, threads=threads)
    pixels = np.arange(WIDTH * HEIGHT, dtype=np.int64)
    stats = renderer.TraceStats()

    def go():
        renderer._shade_band(built, scene, pixels, WIDTH, HEIGHT, 1, 0, stats)

    go()
    return WIDTH * HEIGHT / _best(go, repeats) / 1e6


def main() -> None:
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
                          accelerator_rate(acc, origins, directions))
        print(f"MeshAccelerator(threads={threads}): built in {t_build:.2f} s, "
              f"{100 * hit:.0f}% of rays hit")

    print(f"{'':38s} {'Mrays/s':>8s} {'vs raw 1T':>10s}")
    rows = [("raw embreex run, primID, 1 thread", raw1),
            ("raw embreex run, primID, 2 threads", raw2)]
    for threads, (isect, full) in rates.items():
        rows.append((f"intersect, {threads} thread(s)", isect))
        rows.append((f"intersect + surface, {threads} thread(s)", full))
    for label, rate in rows:
        print(f"{label:38s} {rate:8.2f} {rate / raw1:9.2f}x")
    import numba

    print()
    print("fray.render on the same mesh, 640x480, 1 spp (BVH build excluded):")
    for threads in (1, 2):
        numba.set_num_threads(threads)
        raw = raw1 if threads == 1 else raw2
        for lights in (False, True):
            rate = full_render_rate(mesh, threads, lights)
            what = "with a point light (+1 shadow ray/hit)" if lights else "ambient only"
            print(f"  {threads} thread(s), {what:40s} {rate:6.2f} Mrays/s = "
                  f"{rate / raw:.2f} of raw embree at {threads} thread(s)")
    print(f"2-thread speed-up: raw {raw2 / raw1:.2f}x, "
          f"intersect+surface {rates[2][1] / rates[1][1]:.2f}x; "
          f"intersect+surface / raw at 2 threads: {rates[2][1] / raw2:.2f}")


if __name__ == "__main__":
    main()
