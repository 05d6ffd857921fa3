"""What adaptive anti-aliasing costs over the 1-spp render, before and after, alternated.

One warm worker process per checkout renders each scene at 640x480 with and without
`--aa` on request; the rounds alternate the checkouts (the first one flips each round),
so load from other processes falls on both alike. Reports per case the median render
CPU (process time, all threads) of each checkout, their ratio and the samples, and per
scene the median of the paired differences aa - 1 spp: the refinement's own cost.

Run: `.venv/bin/python bench/aa_cost.py --before DIR [--rounds 9] [--aa 0.3]`.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_WORKER = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
from fray.engine.renderer import render
from fray.scene.loader import load_scene
scenes = {n: load_scene(n)[0] for n in sys.argv[2:]}
for s in scenes.values():
    render(s, 64, 48)
    render(s, 64, 48, aa=0.3)
print("ready", flush=True)
for line in sys.stdin:
    name, aa = line.split()
    aa = None if aa == "-" else float(aa)
    t = time.process_time()
    img = render(scenes[name], 640, 480, aa=aa)
    print(json.dumps([time.process_time() - t, img.metadata.get("samples", 0)]), flush=True)
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True, help="the checkout to compare with")
    ap.add_argument("--after", default=str(ROOT))
    ap.add_argument("--scenes", nargs="+", default=["screw", "blend"])
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--aa", default="0.3")
    args = ap.parse_args()
    trees = {"after": args.after, "before": args.before}
    procs = {k: subprocess.Popen([sys.executable, "-c", _WORKER, t, *args.scenes],
                                 stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
             for k, t in trees.items()}
    for p in procs.values():
        if p.stdout.readline().strip() != "ready":
            sys.exit("a worker failed to start")
    cases = [(s, aa) for s in args.scenes for aa in ("-", args.aa)]
    cpu = {(k, c): [] for k in trees for c in cases}
    samples = {}
    for r in range(args.rounds):
        order = list(trees) if r % 2 == 0 else list(trees)[::-1]
        for c in cases:
            for k in order:
                procs[k].stdin.write(" ".join(c) + "\n")
                procs[k].stdin.flush()
                t, n = json.loads(procs[k].stdout.readline())
                cpu[k, c].append(t)
                samples[k, c] = n
    for p in procs.values():
        p.stdin.close()
        p.wait()
    print(f"render CPU s, 640x480, medians of {args.rounds} alternated rounds")
    for c in cases:
        a, b = (statistics.median(cpu[k, c]) for k in trees)
        label = f"{c[0]} {'1 spp' if c[1] == '-' else '--aa ' + c[1]}"
        extra = f"  samples {samples['after', c]} / {samples['before', c]}" if c[1] != "-" \
            else ""
        print(f"{label:18s} after {a:.3f}  before {b:.3f}  ratio {a / b:.3f}{extra}")
    for s in args.scenes:
        ex = {k: statistics.median(x - y for x, y in zip(cpu[k, (s, args.aa)],
                                                            cpu[k, (s, "-")], strict=True))
              for k in trees}
        print(f"{s:6s} aa extra over 1 spp (paired)  after {ex['after']:.3f}  before "
              f"{ex['before']:.3f}  ratio {ex['after'] / ex['before']:.3f}")


if __name__ == "__main__":
    main()
