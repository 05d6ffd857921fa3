"""The tape interpreters' speed per lane, this checkout against another (issue 10).

    .venv/bin/python bench/tape_speed.py --before DIR [--scene screw ...] [--rounds 5]

For each implicit surface of each scene (default: screw, blend, field150), its value and
gradient tapes as each checkout's `compile_tape` makes them, run by that checkout's
interpreters: `run_intervals` on boxes and `run_points` on points, for a chunk of n
lanes (the marcher's calls have 35-65 typically, up to 1024). Boxes are random pieces
inside the surface's bounding box, 32 to 4096 eps long, as the marcher's are; the same
for both checkouts. Each round is one fresh process per checkout, alternated; a cell is
the median over the rounds of the nanoseconds per lane (itself the median of 7 timed
loops inside numba, no Python call in the timing). Also checks that both checkouts'
outputs are bit-identical.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LANES = (16, 64, 256, 1024)

CHILD = r"""
import json, sys, hashlib
sys.path.insert(0, sys.argv[1])  # the checkout to time, then bench/ for tape_timing
sys.path.insert(1, sys.argv[3] + "/bench")
import numpy as np
from fray.engine.build import build
from fray.scene.loader import load_scene
from tape_timing import boxes_loop, per_call, pieces, points_loop

out, digest = {}, hashlib.sha256()
for name in json.loads(sys.argv[2]):
    scene = load_scene(name)[0] if name != "field150" else load_scene(
        sys.argv[3] + "/bench/scenes/field150.py")[0]
    for s, surface in enumerate(build(scene).implicits):
        width = max(json.loads(sys.argv[4]))
        inlo, inhi, mid = pieces(surface, width, np.random.default_rng(s))
        for label, tape in (("value", surface.value_tape), ("gradient", surface.grad_tape)):
            lo, hi, regs = (np.zeros((tape.nregs, width)) for _ in range(3))
            for n in json.loads(sys.argv[4]):
                key = f"{name} {label}"
                out[f"{key} intervals {n}"] = 1e9 / n * per_call(
                    boxes_loop, (tape.code, tape.consts, lo, hi, inlo, inhi), n)
                out[f"{key} points {n}"] = 1e9 / n * per_call(
                    points_loop, (tape.code, tape.consts, regs, mid), n)
            for o in tape.outs:
                for a in (lo[o], hi[o], regs[o]):
                    digest.update(a.tobytes())
            out[f"{name} {label} instructions"] = len(tape.code)
            out[f"{name} {label} registers"] = tape.nregs
out["digest"] = digest.hexdigest()
print(json.dumps(out))
"""


def _run(tree, scenes):
    r = subprocess.run([sys.executable, "-c", CHILD, str(tree), json.dumps(scenes), str(ROOT),
                        json.dumps(LANES)], capture_output=True, text=True, cwd=tree)
    if r.returncode != 0:
        raise SystemExit(f"{tree}: {r.stderr[-2000:]}")
    return json.loads(r.stdout.splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True, help="another checkout")
    ap.add_argument("--scene", action="append", help="screw, blend, field150 (default: all)")
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args(argv)
    scenes = args.scene or ["screw", "blend", "field150"]
    trees = {"this": ROOT, "before": Path(args.before).resolve()}
    runs = {k: [] for k in trees}
    for _ in range(args.rounds):
        for k, tree in trees.items():
            runs[k].append(_run(tree, scenes))
    same = runs["this"][0]["digest"] == runs["before"][0]["digest"]
    print(f"ns per lane, median of {args.rounds} alternated processes; outputs "
          f"{'bit-identical' if same else 'DIFFER'} between the checkouts")
    print("| tape | instructions (registers) | evaluation | "
          + " | ".join(f"n={n}: this / before" for n in LANES) + " |")
    print("| --- " * (3 + len(LANES)) + "|")
    first = runs["this"][0]
    for key in [k for k in first if k.endswith(" instructions")]:
        tape = key.removesuffix(" instructions")
        size = f"{first[key]} ({first[tape + ' registers']} vs " \
               f"{runs['before'][0][tape + ' registers']})"
        for kind in ("intervals", "points"):
            cells = []
            for n in LANES:
                a = statistics.median(r[f"{tape} {kind} {n}"] for r in runs["this"])
                b = statistics.median(r[f"{tape} {kind} {n}"] for r in runs["before"])
                cells.append(f"{a:.1f} / {b:.1f} ({a / b:.2f})")
            print(f"| {tape} | {size} | {kind} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
