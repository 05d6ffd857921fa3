"""CPU a render spends outside the march kernels (issue 10, session 8).

    .venv/bin/python bench/outside_march.py [--before DIR] [--rounds 4] [--runs 5] [SCENE]

One process per checkout and round (alternated with --before): it renders the scene at
640x480 once with the real marcher, recording each `march` call's results, then renders
it --runs times more with `march` answering from the record (copies), so each timed
render does everything but march: camera rays, clipping, gathers, normals, offsets,
light samples, shadow bookkeeping, sums, AOVs. Prints each round's median CPU seconds
(process time, all threads) and the ratio. The image is checked to be the recorded one.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CHILD = r"""
import sys, time, statistics
sys.path.insert(0, sys.argv[1])
import numpy as np
from fray.engine import implicit, renderer
from fray.scene.loader import load_scene
real, rec, pos, play = implicit.march, [], [0], [False]
def march(*a, **k):
    if not play[0]:
        r = real(*a, **k)
        rec.append((len(a[3]), tuple(np.array(x) for x in r)))
        return r
    n, r = rec[pos[0]]
    assert n == len(a[3])
    pos[0] += 1
    return tuple(x.copy() for x in r)
implicit.march = march
scene = load_scene(sys.argv[2])[0]
renderer.render(scene, 64, 48)
rec.clear()
ref = renderer.render(scene, 640, 480).beauty
play[0] = True
cpu = []
for _ in range(int(sys.argv[3])):
    pos[0] = 0
    t = time.process_time()
    img = renderer.render(scene, 640, 480)
    cpu.append(time.process_time() - t)
    assert np.array_equal(img.beauty, ref)
print(statistics.median(cpu))
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene", nargs="?", default="screw")
    ap.add_argument("--before", help="another checkout to alternate with")
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    trees = {"this": ROOT} | ({"before": Path(args.before)} if args.before else {})
    rows = {k: [] for k in trees}
    for r in range(args.rounds):
        for name, tree in trees.items():
            out = subprocess.run([sys.executable, "-c", CHILD, str(tree), args.scene,
                                  str(args.runs)], capture_output=True, text=True, check=True,
                                 cwd="/", env={**os.environ, "PYTHONPATH": str(tree)})
            rows[name].append(float(out.stdout.split()[-1]))
        cells = "  ".join(f"{k} {v[-1]:.4f}" for k, v in rows.items())
        ratio = f"  this/before {rows['this'][-1] / rows['before'][-1]:.2f}" if args.before \
            else ""
        print(f"round {r + 1}: {cells}{ratio}  (load {os.getloadavg()[0]:.1f})", flush=True)
    med = {k: statistics.median(v) for k, v in rows.items()}
    print(f"{args.scene} 640x480, CPU s outside march, median over {args.rounds} rounds of "
          f"medians of {args.runs}: " + "  ".join(f"{k} {v:.4f}" for k, v in med.items())
          + (f"  this/before {med['this'] / med['before']:.2f}" if args.before else ""))


if __name__ == "__main__":
    main()
