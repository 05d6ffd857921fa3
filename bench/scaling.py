"""Scenes of many objects: fern depth 6-11 and galaxy 10k-1M, against POV-Ray 3.7.

    .venv/bin/python bench/scaling.py [--runs 3] [--quick]

Per case, one subprocess times the stages (scene(), build(), then render of that built
scene = trace; 640x480 1 spp, 2 threads; the first build also loads the cached kernels);
then whole processes (`fray render` and, for the fern, `povray +WT2 -A -D` on
bench/pov/fern.pov, the same macro and camera) run alternately `--runs` times: medians
of wall time, of CPU time (user + sys, all threads) and of peak memory (getrusage of
each child), and the load average at the start and end (other work on the machine
inflates wall times; CPU times less so). `--only fern` runs the fern rows alone;
`--before DIR` also runs the `fray render` of another checkout (e.g. a `git archive` of
main) in the same alternation, with its own numba cache, as a "before" column.
`--pyc` lets the fray processes cache their bytecode, as a user's install does (this
environment may set PYTHONDONTWRITEBYTECODE=1, and then every fray module is compiled
from source in every process: ~0.05 s of CPU), in a temporary PYTHONPYCACHEPREFIX; an
untimed run of each checkout comes first.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FRAY = str(Path(sys.executable).with_name("fray"))
POV = ROOT / "bench" / "pov" / "fern.pov"
W, H, THREADS = 640, 480, 2
CASES = [("fern", "depth", d) for d in (6, 8, 10, 11)] + \
        [("galaxy", "count", n) for n in (10_000, 100_000, 1_000_000)]

STAGES = """
import json, resource, sys, time
sys.path.insert(0, {scenes!r})
import fray
from fray.engine.build import build
mod = __import__({name!r})
t0 = time.perf_counter(); sc = mod.scene(**{{{key!r}: {value!r}}}); t1 = time.perf_counter()
b = build(sc, threads={threads}); t2 = time.perf_counter()
n = len(b.names)
import fray.engine.renderer as R
R.build = lambda scene, threads=None: b  # render the scene just built: trace time only
fray.render(sc, {w}, {h}, threads={threads}); t3 = time.perf_counter()
print(json.dumps({{"scene": t1 - t0, "build": t2 - t1, "trace": t3 - t2,
                  "objects": n,
                  "rss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}}))
"""


def _run(cmd, cwd=None, env=None):
    """(wall seconds, peak bytes, stdout, CPU seconds) of one child process."""
    t = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, text=True)
    out = p.stdout.read()
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    wall = time.perf_counter() - t
    if p.returncode != 0:
        raise RuntimeError(f"{cmd[:3]} exited {p.returncode}")
    return wall, usage.ru_maxrss * 1024, out, usage.ru_utime + usage.ru_stime


def _stages(name, key, value):
    code = STAGES.format(scenes=str(ROOT / "scenes"), name=name, key=key, value=value,
                         threads=THREADS, w=W, h=H)
    return json.loads(_run([sys.executable, "-c", code])[2].strip().splitlines()[-1])


def _fray(name, key, value, out, tree=None):
    """One `fray render` process: this checkout's command, or that of checkout `tree`."""
    argv = ["render", name, "--set", f"{key}={value}", "-W", str(W), "-H", str(H),
            "--spp", "1", "--threads", str(THREADS), "--quiet", "-o", out]
    if tree is None:
        return _run([FRAY, *argv], cwd=ROOT)
    boot = f"import sys; sys.path.insert(0, {str(tree)!r}); from fray.cli import main; " \
           "sys.exit(main())"
    env = {**os.environ, "NUMBA_CACHE_DIR": f"/tmp/numba-scaling-{Path(tree).name}"}
    return _run([sys.executable, "-c", boot, *argv], cwd=tree, env=env)


def _povray(depth, tmp):
    return _run(["povray", f"+I{POV}", f"+O{tmp}/pov.png", f"+WT{THREADS}", "-A", "-D",
                 f"+W{W}", f"+H{H}", f"Declare=Depth={depth}"], cwd=tmp)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="skip fern 11 and galaxy 1M")
    ap.add_argument("--only", choices=("fern", "galaxy"), help="one scene's rows")
    ap.add_argument("--before", type=Path, help="another checkout, timed alternately")
    ap.add_argument("--pyc", action="store_true",
                    help="let Python cache bytecode (unset PYTHONDONTWRITEBYTECODE)")
    args = ap.parse_args()
    pov = shutil.which("povray")
    cases = [c for c in CASES if not (args.quick and c[2] in (11, 1_000_000))
             and args.only in (None, c[0])]
    print(f"load average at start: {os.getloadavg()[0]:.1f}; bytecode cached: "
          f"{args.pyc or 'PYTHONDONTWRITEBYTECODE' not in os.environ}")
    print("| scene | objects | scene() s | build s | trace s | fray whole s (CPU s) "
          "| fray peak MiB | POV-Ray whole s (CPU s) | POV-Ray peak MiB "
          "| fray / POV-Ray wall (CPU) | build us/object | peak KiB/object |"
          + (" before whole s (CPU s) | before / POV-Ray wall (CPU) |" if args.before else ""))
    print("| --- " * (14 if args.before else 12) + "|")
    with tempfile.TemporaryDirectory() as tmp:
        if args.pyc:  # in a folder of its own: the checkouts' trees stay without .pyc
            os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
            os.environ["PYTHONPYCACHEPREFIX"] = f"{tmp}/pyc"
        for name, key, value in cases:
            st = _stages(name, key, value)
            fw, fm, fc, pw, pm, pc, bw, bc = [], [], [], [], [], [], [], []
            _fray(name, key, value, f"{tmp}/fray.exr")  # untimed: caches filled
            if args.before:
                _fray(name, key, value, f"{tmp}/before.exr", args.before)
            for _ in range(args.runs):
                if args.before:
                    w, _, _, c = _fray(name, key, value, f"{tmp}/before.exr", args.before)
                    bw.append(w)
                    bc.append(c)
                w, m, _, c = _fray(name, key, value, f"{tmp}/fray.exr")
                fw.append(w)
                fm.append(m)
                fc.append(c)
                if pov and name == "fern":
                    w, m, _, c = _povray(value, tmp)
                    pw.append(w)
                    pm.append(m)
                    pc.append(c)
            med = statistics.median
            n = st["objects"]
            pov_cols = (f"{med(pw):.2f} ({med(pc):.2f}) | {med(pm) / 2**20:.0f} | "
                        f"{med(fw) / med(pw):.2f} ({med(fc) / med(pc):.2f})"
                        if pw else "- | - | -")
            before_cols = ""
            if bw:
                before_cols = f" {med(bw):.2f} ({med(bc):.2f}) | " + (
                    f"{med(bw) / med(pw):.2f} ({med(bc) / med(pc):.2f}) |" if pw else "- |")
            print(f"| {name} {key}={value} | {n:,} | {st['scene']:.2f} | {st['build']:.2f} | "
                  f"{st['trace']:.2f} | {med(fw):.2f} ({med(fc):.2f}) | {med(fm) / 2**20:.0f} | "
                  f"{pov_cols} | {1e6 * st['build'] / n:.1f} | {med(fm) / 1024 / n:.2f} |"
                  + before_cols, flush=True)
    print(f"load average at end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
