"""Render time of the path integrator on bench/vs_mitsuba.py's twin scene, for one or
more fray source trees, in alternating fresh processes (a before/after comparison on a
shared machine whose load drifts).

Each run is a new process that imports fray from its tree, renders once small (numba's
cache, the pools) and then times one render call (wall and the process's CPU time);
the trees take turns, `--repeat` runs each, and the medians are printed with the load
average. Run from a fray checkout:
    .venv/bin/python bench/path_speed.py [--tree DIR ...] [--size 640 480] [--spp 4]
        [--threads N] [--floor mesh|box] [--wavefront]
(no --tree: this checkout). --wavefront sets FRAY_PATH_FUSED=0 in the workers: every
tree renders by the path integrator's wavefront route, not the fused one.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _worker(tree, w, h, spp, threads, floor):
    sys.meta_path[:] = [f for f in sys.meta_path if "__editable__" not in
                        getattr(f, "__module__", "") + getattr(f, "__name__", "")]
    sys.path[:0] = [tree, str(HERE)]
    from vs_mitsuba import fray_scene

    import fray

    assert Path(fray.__file__).is_relative_to(tree), fray.__file__
    scene = fray_scene(floor)
    threads = threads or None
    fray.render(scene, 32, 24, spp=1, seed=1, integrator="path", threads=threads)
    c0, t0 = time.process_time(), time.perf_counter()
    fray.render(scene, w, h, spp=spp, seed=1, integrator="path", threads=threads)
    print(json.dumps({"wall": time.perf_counter() - t0, "cpu": time.process_time() - c0}))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tree", action="append", help="a fray source tree (repeatable)")
    p.add_argument("--size", nargs=2, type=int, default=(640, 480))
    p.add_argument("--spp", type=int, default=4)
    p.add_argument("--threads", type=int, default=0, help="0: all CPUs")
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--floor", choices=("mesh", "box"), default="mesh",
                   help="the twin's floor: a mesh (Embree) or an exact box (quadric BVH)")
    p.add_argument("--wavefront", action="store_true",
                   help="keep the path integrator on its wavefront route (FRAY_PATH_FUSED=0)")
    p.add_argument("--worker", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    w, h = a.size
    if a.worker:
        return _worker(a.worker, w, h, a.spp, a.threads, a.floor)
    trees = [str(Path(t).resolve()) for t in (a.tree or [HERE.parent])]
    runs = {t: [] for t in trees}
    loads = [os.getloadavg()[0]]
    env = dict(os.environ, FRAY_PATH_FUSED="0") if a.wavefront else None
    for _ in range(a.repeat):
        for t in trees:
            r = subprocess.run([sys.executable, __file__, "--worker", t, "--size", str(w),
                                str(h), "--spp", str(a.spp), "--threads", str(a.threads),
                                "--floor", a.floor],
                               capture_output=True, text=True, env=env)
            if r.returncode:
                sys.exit(f"path_speed: {t}: {r.stderr[-2000:]}")
            runs[t].append(json.loads(r.stdout.strip().splitlines()[-1]))
            loads.append(os.getloadavg()[0])
    route = ", wavefront route" if a.wavefront else ""
    print(f"{w}x{h}, {a.spp} spp, {a.floor} floor{route}, threads {a.threads or os.cpu_count()}, "
          f"load average {min(loads):.1f}-{max(loads):.1f}, medians of {a.repeat}")
    for t, rs in runs.items():
        wall = sorted(r["wall"] for r in rs)
        cpu = sorted(r["cpu"] for r in rs)
        m = len(rs) // 2
        print(f"  {t}: wall {wall[m]:.3f} s (min {wall[0]:.3f}, max {wall[-1]:.3f}), "
              f"CPU {cpu[m]:.3f} s (min {cpu[0]:.3f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
