"""Kernel-only time of the path integrator's fused route: one render's
`fused_kernels.path_kernel` calls replayed on one thread, in thread CPU time per sample.

`bench/path_speed.py` times whole renders (camera rays, bands, pixel means, the
pools); this times only the kernel, which numba's frames hide from py-spy. Each run is
a fresh process per tree (alternating, as path_speed.py): it renders the twin scene of
bench/vs_mitsuba.py once at --size x --spp on one thread, recording the kernel's
arguments, then calls the kernel on them again --calls times and prints the median
per sample. --part switches parts off to see what they cost: `camera` (max_depth 0:
camera hit, emission, AOVs) or `no-nee` (no next-event estimation). Run from a fray
checkout:
    .venv/bin/python bench/path_replay.py [--tree DIR ...] [--floor mesh|box] [--part P]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
MAX_DEPTH, NEE = 38, 31  # positions of max_depth and nee in path_kernel's arguments


def _worker(tree, w, h, spp, floor, part, calls):
    sys.path[:0] = [tree, str(HERE)]
    import numpy as np
    from vs_mitsuba import fray_scene

    import fray
    import fray.engine.integrators.fused_kernels as fk

    assert Path(fray.__file__).is_relative_to(tree), fray.__file__
    scene = fray_scene(floor)
    kernel, recorded = fk.path_kernel, []

    def record(*args):  # copies: the driver reuses its band buffers (`Band.buffer`)
        recorded.append([a.copy() if isinstance(a, np.ndarray) else a for a in args])
        return kernel(*args)

    fk.path_kernel = record
    img = fray.render(scene, w, h, spp=spp, seed=1, integrator="path", threads=1)
    fk.path_kernel = kernel
    for args in recorded:
        if part == "camera":
            args[MAX_DEPTH] = 0
        elif part == "no-nee":
            args[NEE] = False
    n = sum(args[1] - args[0] for args in recorded)
    per_sample = []
    for _ in range(calls):
        t0 = time.thread_time_ns()
        for args in recorded:
            kernel(*args)
        per_sample.append((time.thread_time_ns() - t0) / n)
    print(json.dumps({"ns": statistics.median(per_sample), "samples": n,
                      "mean": float(img.beauty.mean())}))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tree", action="append", help="a fray source tree (repeatable)")
    p.add_argument("--size", nargs=2, type=int, default=(640, 480))
    p.add_argument("--spp", type=int, default=4)
    p.add_argument("--floor", choices=("mesh", "box"), default="mesh")
    p.add_argument("--part", choices=("all", "camera", "no-nee"), default="all")
    p.add_argument("--calls", type=int, default=5, help="replays per process")
    p.add_argument("--repeat", type=int, default=5, help="processes per tree")
    p.add_argument("--worker", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    w, h = a.size
    if a.worker:
        return _worker(a.worker, w, h, a.spp, a.floor, a.part, a.calls)
    trees = [str(Path(t).resolve()) for t in (a.tree or [HERE.parent])]
    runs = {t: [] for t in trees}
    loads = [os.getloadavg()[0]]
    for _ in range(a.repeat):
        for t in trees:
            r = subprocess.run([sys.executable, __file__, "--worker", t, "--size", str(w),
                                str(h), "--spp", str(a.spp), "--floor", a.floor, "--part",
                                a.part, "--calls", str(a.calls)], capture_output=True, text=True)
            if r.returncode:
                sys.exit(f"path_replay: {t}: {r.stderr[-2000:]}")
            runs[t].append(json.loads(r.stdout.strip().splitlines()[-1]))
            loads.append(os.getloadavg()[0])
    print(f"{w}x{h}, {a.spp} spp, {a.floor} floor, part {a.part}, path_kernel on one thread, "
          f"load average {min(loads):.1f}-{max(loads):.1f}, medians of {a.repeat} x {a.calls}")
    for t, rs in runs.items():
        ns = sorted(r["ns"] for r in rs)
        print(f"  {t}: {statistics.median(ns):.1f} ns per sample (min {ns[0]:.1f}, "
              f"max {ns[-1]:.1f}), {rs[0]['samples']} samples, mean {rs[0]['mean']:.9f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
