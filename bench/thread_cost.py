"""What a second thread costs in CPU (issue 10): a warm screw render at 1 and 2 threads,
the same render's march calls replayed alone, and three fixed loops (alu: a sin chain,
latency-bound, no memory traffic; l2: sums over a 1.5 MiB array per thread; fma:
independent multiply-adds, throughput-bound), alternated in one process, CPU (process
time, all threads) medians. On a quiet machine (wall = CPU at 1 thread) the fixed loops
tell the hardware's share: equal CPU at 1 and 2 threads means independent cores; fma or
l2 dearer at 2 threads means the two CPUs share a core (hyperthreads) or its cache, which
no setting of fray's changes. Under load the other CPU is busy with someone's work
either way, so every row then looks alike: note `uptime`."""

import argparse
import math
import os
import statistics
import time

import numba
import numpy as np

from fray.engine import implicit, renderer
from fray.scene.loader import load_scene


@numba.njit(parallel=True)
def _alu(n, out):
    for w in numba.prange(out.shape[0]):
        x = 0.1 + w
        for _ in range(n):
            x = math.sin(x) * 1.0000001 + 0.3
        out[w] = x


@numba.njit(parallel=True)
def _l2(passes, data, out):
    """Each of two blocks sums its own 1.5 MiB array `passes` times: private on a core's own
    L2 (2 MiB here), shared if the two CPUs are one core's hyperthreads."""
    for w in numba.prange(data.shape[0]):
        acc = 0.0
        for _ in range(passes):
            for i in range(data.shape[1]):
                acc += data[w, i]
        out[w] = acc


@numba.njit(parallel=True)
def _fma(n, lanes, out):
    """Independent multiply-adds over an L1-sized block: throughput-bound (where two
    hyperthreads of one core halve each other), unlike `_alu`'s latency-bound chain."""
    for w in numba.prange(out.shape[0]):
        x = lanes[w]
        for _ in range(n):
            for i in range(x.shape[0]):
                x[i] = x[i] * 0.999999 + 1e-7
        out[w] = x.sum()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--size", type=int, nargs=2, default=(640, 480))
    args = ap.parse_args()
    calls, record = [], [True]
    march = implicit.march

    def recorded(*a, **k):
        if record[0]:
            calls.append(a)
        return march(*a, **k)

    implicit.march = recorded
    scene = load_scene("screw")[0]
    w, h = args.size
    renderer.render(scene, w, h, threads=2)
    record[0] = False
    out = np.zeros(64)
    _alu(10, out)
    data = np.ones((2, 196_608))
    lanes = np.ones((2, 512))
    two = np.zeros(2)
    _l2(1, data, two)
    _fma(1, lanes, two)
    jobs = {
        "render": lambda: renderer.render(scene, w, h, threads=numba.get_num_threads()),
        "replay": lambda: [march(*a) for a in calls],
        "alu": lambda: _alu(200_000, out),
        "l2": lambda: _l2(300, data, two),
        "fma": lambda: _fma(4_000_000, lanes, two),
    }
    rows = {(k, t): [] for k in jobs for t in (1, 2)}
    print(os.popen("uptime").read().strip())
    for _ in range(args.runs):
        for name, job in jobs.items():
            for t in (1, 2):
                numba.set_num_threads(t)
                c, s = time.process_time(), time.perf_counter()
                job()
                rows[name, t].append((time.process_time() - c, time.perf_counter() - s))
    print(os.popen("uptime").read().strip())
    print("job      threads  CPU s   wall s   CPU 2t/1t")
    for name in jobs:
        one = statistics.median(c for c, _ in rows[name, 1])
        for t in (1, 2):
            cpu = statistics.median(c for c, _ in rows[name, t])
            wall = statistics.median(s for _, s in rows[name, t])
            print(f"{name:8s} {t:7d}  {cpu:6.3f}  {wall:6.3f}   {cpu / one:5.2f}")


if __name__ == "__main__":
    main()
