"""fray on a local Dask cluster (issue 16): 1 vs 2 workers, and what a task costs.

Prints, for a LocalCluster of 1 and then 2 worker processes (TLS, one thread each):
- startup: the cluster up and every worker past its first task (numba cache loaded);
- per-task overhead: a task that does nothing (the scheduler's round trip), a 1-pixel
  tile of a scene the worker has cached (fixed cost of a tile: build + set-up + the
  result's return), the scene's import + scene() on a worker that has not seen it, and
  the transfer of a 256x256 tile's planes (3.4 MB) back to the client;
- an animation of `--frames` frames (default 24) written to disk, and a tiled still
  (default 480x270 in 128-pixel tiles; `--full`: 1920x1080 in 256-pixel tiles and
  640x480 frames), each the wall time of the batch on warm workers, their CPU time
  (user + sys summed over the workers) and the speed-up of 2 workers over 1.
The load average is printed with the figures: on a shared machine they move with it.

Run: `.venv/bin/python bench/distributed.py [--full] [--scene screw] [--frames 24]`.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# This file's name is the package's: its folder must not shadow `distributed` (here, or
# in the worker processes, which are given this sys.path).
sys.path[:] = [str(ROOT)] + [p for p in sys.path
                             if Path(p or ".").resolve() != Path(__file__).resolve().parent]


def _cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _nothing(*_):
    return None


def _planes(n):
    import numpy as np

    return np.zeros(n // 4, dtype=np.float32)


def _workers_cpu(client):
    return sum(client.run(_cpu).values())


def _batch(client, calls):
    """(wall s, worker CPU s) of running `calls` [(fn, args, key)] to completion."""
    from fray.distributed.progress import run_all

    cpu0 = _workers_cpu(client)
    t0 = time.perf_counter()
    futures = [client.submit(fn, *a, key=k) for fn, a, k in calls]
    run_all(client, futures, lambda r: None, timeout=3600, quiet=True)
    wall = time.perf_counter() - t0
    for f in futures:
        f.release()
    return wall, _workers_cpu(client) - cpu0


def _per_task(client, job, n=40):
    """Median seconds per task of `n` sequential round trips of each kind."""
    from fray.distributed.tasks import make_job, render_tile

    out = {}
    inside = []  # fray.render's own time for the 1-pixel tile, on the worker
    for name, fn, args in (("no-op task", _nothing, ()),
                           ("1-pixel tile, scene cached", render_tile, (job, (0, 0, 1, 1))),
                           ("3.4 MB result returned", _planes, (256 * 256 * 13 * 4,))):
        times = []
        for i in range(n):
            t0 = time.perf_counter()
            r = client.submit(fn, *args, key=f"bench-{name}-{i}-{time.time_ns()}").result(60)
            times.append(time.perf_counter() - t0)
            if fn is render_tile:
                inside.append(r.metadata["render_time"])
        out[name] = statistics.median(times[2:])
        if fn is render_tile:
            out["  of which render() on the worker"] = statistics.median(inside[2:])
    t0 = time.perf_counter()  # many at once: the scheduler's cost per task, pipelined
    batch = client.map(_nothing, range(20 * n), key=[f"bench-map-{i}-{time.time_ns()}"
                                                     for i in range(20 * n)])
    client.gather(batch)
    out["no-op task, 800 in flight (per task)"] = (time.perf_counter() - t0) / (20 * n)
    fresh = []  # the scene never seen: a different digest each time (a comment appended)
    for i in range(5):
        p = Path(tempfile.mkdtemp()) / "scene.py"
        p.write_text(Path(job.path).read_text() + f"\n# bench {i} {time.time_ns()}\n")
        j = make_job(p, width=job.width, height=job.height)
        img = client.submit(render_tile, j, (0, 0, 1, 1), key=f"bench-fresh-{i}").result(60)
        fresh.append(img.metadata["scene_time"])
    out["scene import + scene() (first time)"] = statistics.median(fresh)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true",
                    help="1920x1080 still in 256-pixel tiles, 640x480 frames")
    ap.add_argument("--scene", default="screw")
    ap.add_argument("--frames", type=int, default=24)
    args = ap.parse_args()
    os.environ.setdefault("NUMBA_CACHE_DIR", str(Path(tempfile.gettempdir()) / "numba-bench"))

    from fray.distributed.assembly import Mosaic, tile_grid
    from fray.distributed.cluster import connect
    from fray.distributed.progress import run_all
    from fray.distributed.tasks import frame_key, make_job, render_frame, render_tile, tile_key
    from fray.scene.loader import find_scene

    still = (1920, 1080, 256) if args.full else (480, 270, 128)
    frame_size = (640, 480) if args.full else (160, 120)
    path = find_scene(args.scene)
    print(f"scene {args.scene}; frames {args.frames} at {frame_size[0]}x{frame_size[1]}; "
          f"still {still[0]}x{still[1]} in {still[2]}-pixel tiles; "
          f"load average {os.getloadavg()[0]:.2f}", flush=True)
    results = {}
    for n in (1, 2):
        t0 = time.perf_counter()
        with connect(workers=n) as client:
            client.wait_for_workers(n, timeout=120)
            warm = make_job(path, width=8, height=6)
            client.run(lambda: None)
            for i, w in enumerate(client.scheduler_info()["workers"]):  # numba cache loaded
                client.submit(render_tile, warm, (0, 0, 8, 6), workers=[w],
                              key=f"warm-{i}").result(300)
            startup = time.perf_counter() - t0
            costs = _per_task(client, make_job(path, width=still[0], height=still[1]))
            out = Path(tempfile.mkdtemp())
            fjob = make_job(path, width=frame_size[0], height=frame_size[1])
            anim = _batch(client, [(render_frame, (fjob, k, str(out / f"f{k:04d}.exr")),
                                    frame_key(fjob, k)) for k in range(args.frames)])
            sjob = make_job(path, width=still[0], height=still[1])
            grid = tile_grid(still[0], still[1], still[2])
            mosaic = Mosaic(still[0], still[1])
            cpu0 = _workers_cpu(client)
            t1 = time.perf_counter()
            futures = [client.submit(render_tile, sjob, reg, key=tile_key(sjob, r, c))
                       for (r, c), reg in grid]
            run_all(client, futures, mosaic.add, timeout=3600, quiet=True)
            tiled = (time.perf_counter() - t1, _workers_cpu(client) - cpu0)
        results[n] = anim, tiled
        print(f"\n{n} worker(s): startup {startup:.2f} s (load {os.getloadavg()[0]:.2f})")
        for name, s in costs.items():
            print(f"  {name:38s} {s * 1000:8.1f} ms")
        print(f"  animation {args.frames} frames: {anim[0]:7.2f} s wall, {anim[1]:7.2f} s "
              f"worker CPU, {anim[0] / args.frames * 1000:.0f} ms/frame")
        print(f"  still {len(grid)} tiles:          {tiled[0]:7.2f} s wall, {tiled[1]:7.2f} s "
              f"worker CPU, {tiled[0] / len(grid) * 1000:.0f} ms/tile", flush=True)
    (a1, s1), (a2, s2) = results[1], results[2]
    print(f"\nspeed-up 2 vs 1 worker: animation {a1[0] / a2[0]:.2f}x, still {s1[0] / s2[0]:.2f}x"
          f" (load average {os.getloadavg()[0]:.2f}; 2 cores shared)")


if __name__ == "__main__":
    main()
