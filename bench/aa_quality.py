"""Adaptive anti-aliasing: error against a many-sample render, and its CPU, per checkout.

For each scene, one process per checkout (warm: a small render first) renders the
scene at `--size` with `--aa T --aa-depth D` and with uniform 1, 2 and 4 spp, each
`--runs` times in turn; it reports the median CPU seconds of the render (process time,
all threads) and the mean absolute error of the beauty (clipped to [0, 1], as a display
shows it) against a uniform `--ref-spp` render of the same checkout. The uniform rows
place the adaptive one: equal error at less CPU is the gain.

Run: `.venv/bin/python bench/aa_quality.py [--before DIR] [--scenes screw blend]`.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_WORKER = """
import json, statistics, sys, time
import numpy as np
sys.path.insert(0, sys.argv[1])
from fray.engine.renderer import render
from fray.scene.loader import load_scene
scene, w, h, ref_spp, runs, aa, depth = (load_scene(sys.argv[2])[0], int(sys.argv[3]),
    int(sys.argv[4]), int(sys.argv[5]), int(sys.argv[6]), float(sys.argv[7]), int(sys.argv[8]))
ref = np.clip(render(scene, w, h, spp=ref_spp, seed=99).beauty, 0, 1)
cases = {f"aa {aa} depth {depth}": dict(aa=aa, aa_depth=depth),
         "uniform 1 spp": dict(spp=1), "uniform 2 spp": dict(spp=2), "uniform 4 spp": dict(spp=4)}
render(scene, 32, 24, aa=aa, aa_depth=depth)
cpu = {k: [] for k in cases}
err = {}
for _ in range(runs):
    for k, kw in cases.items():
        t = time.process_time()
        img = render(scene, w, h, **kw)
        cpu[k].append(time.process_time() - t)
        err[k] = float(np.abs(np.clip(img.beauty, 0, 1) - ref).mean())
        if "aa" in kw:
            err[k + " samples"] = int(img.metadata["samples"])
print(json.dumps({k: [statistics.median(v), err[k]] for k, v in cpu.items()}
                 | {"samples": err[f"aa {aa} depth {depth} samples"]}))
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", help="another checkout to compare with")
    ap.add_argument("--after", default=str(ROOT))
    ap.add_argument("--scenes", nargs="+", default=["screw", "blend"])
    ap.add_argument("--size", type=int, nargs=2, default=(320, 240))
    ap.add_argument("--ref-spp", type=int, default=64)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--aa", type=float, default=0.3)
    ap.add_argument("--aa-depth", type=int, default=2)
    args = ap.parse_args()
    trees = {"after": args.after} | ({"before": args.before} if args.before else {})
    w, h = args.size
    print(f"{w}x{h}, MAE of the clipped beauty against uniform {args.ref_spp} spp; "
          f"median CPU s of {args.runs} renders")
    for scene in args.scenes:
        for col, tree in trees.items():
            r = subprocess.run([sys.executable, "-c", _WORKER, str(tree), scene, str(w),
                                str(h), str(args.ref_spp), str(args.runs), str(args.aa),
                                str(args.aa_depth)], capture_output=True, text=True,
                               check=True)
            res = json.loads(r.stdout.splitlines()[-1])
            samples = res.pop("samples")
            for k, (cpu, mae) in res.items():
                extra = f"  {samples / (w * h):.3f} spp" if k.startswith("aa") else ""
                print(f"{scene:6s} {col:6s} {k:18s} cpu {cpu:6.3f}  MAE {mae:.6f}{extra}")


if __name__ == "__main__":
    main()
