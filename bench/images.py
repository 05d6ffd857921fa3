"""Functional images: Mpixel/s of fray.image's two evaluators at 1024x1024, 4 spp.

Prints, for each image, the rate of the tape evaluator (traced once, numba interpreter,
all threads) and of the NumPy evaluator (the function on arrays of samples, tiles):
- the whirl chain: scenes/whirl.py's float chain alone (6 self-compositions of the
  displacement-map whirl, 64 copies of the first map in the traced DAG);
- the closed-form whirl of a checker (fi.whirl, a few dozen ops);
- a bilinearly sampled 512x512 raster, rotated (NumPy only: the tape has no lookup).
Each figure is the best of `--repeat` runs after one warm-up (compilation excluded).

Run: `.venv/bin/python bench/images.py [--size 1024] [--spp 4] [--repeat 2]`.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scenes"))

import whirl  # noqa: E402  (scenes/whirl.py)

import fray.image as fi  # noqa: E402


def _rate(fn, size, spp, backend, repeat):
    fi.render_image(fn, 16, 16, spp=spp, backend=backend)  # compile / warm up
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fi.render_image(fn, size, size, spp=spp, seed=1, backend=backend)
        best = min(best, time.perf_counter() - t0)
    return size * size / best / 1e6, best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--spp", type=int, default=4)
    ap.add_argument("--repeat", type=int, default=2)
    a = ap.parse_args(argv)
    amount = math.tan(math.radians(180.0) / 2**6)
    images = {
        "whirl chain (6 doublings)": (fi.warp(whirl.picture(), whirl.chain(6, amount, 0.95)),
                                      ("tape", "numpy")),
        "closed-form whirl": (fi.whirl(fi.checker(0.1, (1, 0.5, 0), 0.9), 200, 0.9),
                              ("tape", "numpy")),
        "sampled raster, rotated": (
            fi.rotate(fi.sample(np.random.default_rng(1).uniform(0, 1, (512, 512, 3))), 30),
            ("numpy",)),
    }
    print(f"{a.size}x{a.size}, {a.spp} spp, best of {a.repeat}")
    for name, (fn, backends) in images.items():
        for b in backends:
            mpx, t = _rate(fn, a.size, a.spp, b, a.repeat)
            print(f"  {name:28s} {b:6s} {mpx:7.3f} Mpixel/s  ({t:.2f} s)", flush=True)


if __name__ == "__main__":
    main()
