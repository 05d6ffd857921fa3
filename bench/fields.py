"""Implicit fields against their targets (issue 10): fray and POV-Ray 3.7, before and after.

Prints one table: for each target, the median over `--runs` runs (default 5) of the
CPU seconds (user + sys of the child process) and wall seconds of a whole `fray render`
process, the commands of the rows taken in turn, run after run, so that load from other
processes falls on all of them alike. Rows:
- screw, blend 640x480: fray 1 spp vs POV-Ray `-A`, and fray `--aa 0.3` vs POV-Ray
  `+A0.3` (POV-Ray 3.7, `+WT2 -D -GA`, AA method 1 with its default `+R3`; the twins in
  bench/pov/ at the max_gradient POV-Ray reports for them: screw 1.8, blend 7.5);
- warm start: screw at 8x6;
- field150 640x480: a never-seen random 153-node field (new seed each run);
- with `--before DIR`, the same fray rows from another checkout (e.g. the main branch;
  its `--aa` rows are skipped where it has no --aa), as after/before ratios;
- with `--cold`, the first render after a fresh install (showcase 64x48, empty numba
  cache), once: minutes on a loaded machine;
- with `--render-only`, instead: the CPU seconds of `fray.render` alone (no start-up),
  in one warm process per checkout and scene, median of `--runs` renders, alternated.
fray's processes cache their bytecode (a temporary PYTHONPYCACHEPREFIX per checkout), as
a user's install has it (pip, `fray warmup`): where the environment sets
PYTHONDONTWRITEBYTECODE=1 each process would otherwise compile fray's modules from
source (~0.05-0.09 s). `--no-pyc` keeps the environment's setting.

Run: `.venv/bin/python bench/fields.py [--before /work/main] [--runs 5] [--cold]`.
"""

from __future__ import annotations

import argparse
import os
import random
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
POV_GRADIENT = {"screw": 1.8, "blend": 7.5}  # as POV-Ray reports them: no holes
TARGETS = {"screw": 0.5, "blend": 0.5, "screw aa": 0.5, "blend aa": 0.5}


def _fray(tree):
    """The fray command of a checkout (its own sources first on sys.path)."""
    boot = f"import sys; sys.path.insert(0, {str(tree)!r}); from fray.cli import main; " \
           "sys.exit(main())"
    return [sys.executable, "-c", boot]


def _timed(cmd, env=None, cwd=None):
    """(cpu seconds of the child, wall seconds)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=cwd)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed:\n{r.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, wall


def _pov_file(name, out):
    src = (ROOT / "bench/pov" / f"{name}.pov").read_text()
    src = re.sub(r"max_gradient\s+[0-9.]+", f"max_gradient {POV_GRADIENT[name]}", src)
    path = out / f"{name}_pov.pov"
    path.write_text(src)
    return path


def _has_aa(tree):
    """Whether a checkout's CLI has --aa (fray/cli.py before the CLI became a package)."""
    cli = Path(tree) / "fray/cli"
    files = sorted(cli.glob("*.py")) if cli.is_dir() else [Path(tree) / "fray/cli.py"]
    return any("--aa" in f.read_text() for f in files)


def _env(col, out, pyc):
    """A fray column's environment: its own numba cache, and (pyc) its own bytecode cache."""
    env = {**os.environ, "NUMBA_CACHE_DIR": f"/tmp/numba-bench-{col}"}
    if pyc:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = str(out / f"pyc-{col}")
    return env


def commands(out, after, before, pyc=True):
    """{row: {column: (cmd, env)}} of the table."""
    pov = shutil.which("povray")
    trees = {"fray": Path(after)} | ({"before": Path(before)} if before else {})
    env = {k: _env(k, out, pyc) for k in trees}
    rows = {}
    for name in ("screw", "blend"):
        for aa in (False, True):
            row = {}
            for col, tree in trees.items():
                if aa and not _has_aa(tree):
                    continue
                cmd = [*_fray(tree), "render", name, "-o", str(out / f"{col}_{name}.exr"),
                       "--quiet", *(["--aa", "0.3"] if aa else [])]
                row[col] = (cmd, env[col])
            if pov:
                row["POV-Ray"] = ([pov, f"+I{_pov_file(name, out)}", f"+O{out / name}.png",
                                   "+W640", "+H480", "-D", "+WT2", "-GA",
                                   *(["+A0.3"] if aa else ["-A"])], None)
            rows[f"{name} aa" if aa else name] = row
    rows["warm 8x6"] = {col: ([*_fray(t), "render", "screw", "-W", "8", "-H", "6", "-o",
                               str(out / f"{col}_s8.exr"), "--quiet"], env[col])
                        for col, t in trees.items()}
    rows["field150"] = {col: ([*_fray(t), "render", str(ROOT / "bench/scenes/field150.py"),
                               "-o", str(out / f"{col}_f150.exr"), "--quiet", "--set"], env[col])
                        for col, t in trees.items()}
    return rows


_RENDER_ONLY = """
import statistics, sys, time
sys.path.insert(0, sys.argv[1])
from fray.engine.renderer import render
from fray.scene.loader import load_scene
scene = load_scene(sys.argv[2])[0]
aa = float(sys.argv[4]) if sys.argv[4] != "-" else None
render(scene, 64, 48, aa=aa)
cpu = []
for _ in range(int(sys.argv[3])):
    t = time.process_time()
    render(scene, 640, 480, aa=aa)
    cpu.append(time.process_time() - t)
print(statistics.median(cpu))
"""


def render_only(after, before, runs, rounds):
    """Median CPU of fray.render alone, per scene and checkout (the trace, no start-up):
    `rounds` warm processes per checkout, the checkouts alternated (the order swapped each
    round), each the median of `runs` renders; the median of those medians. One process
    per checkout run back to back read 1.31 on unchanged code (session 8): the machine's
    speed drifts between two processes as much as the changes measured."""
    trees = {"fray": after} | ({"before": before} if before else {})
    rows = [("screw", "-"), ("blend", "-"), (str(ROOT / "bench/scenes/field150.py"), "-"),
            ("screw", "0.3"), ("blend", "0.3")]
    print(f"render-only CPU s, median over {rounds} alternated warm processes of each one's"
          f" median of {runs} renders, 640x480")
    for scene, aa in rows:
        meds = {col: [] for col, tree in trees.items() if aa == "-" or _has_aa(tree)}
        for k in range(rounds):
            for col in (list(meds) if k % 2 == 0 else list(meds)[::-1]):
                env = {**os.environ, "NUMBA_CACHE_DIR": f"/tmp/numba-bench-{col}"}
                r = subprocess.run([sys.executable, "-c", _RENDER_ONLY, str(trees[col]), scene,
                                    str(runs), aa], capture_output=True, text=True, env=env,
                                   check=True)
                meds[col].append(float(r.stdout.split()[-1]))
        med = {col: statistics.median(v) for col, v in meds.items()}
        ratio = f"  fray/before {med['fray'] / med['before']:.2f}" if len(med) == 2 else ""
        cells = "  ".join(f"{c} {v:.3f}" for c, v in med.items())
        print(f"{Path(scene).stem:9s}{' aa ' + aa if aa != '-' else '':8s}{cells}{ratio}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", help="another checkout to compare with")
    ap.add_argument("--after", default=str(ROOT), help="the checkout measured (default: this)")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--cold", action="store_true", help="also time a first run")
    ap.add_argument("--render-only", action="store_true",
                    help="only the render's own CPU, in-process (no start-up)")
    ap.add_argument("--rounds", type=int, default=3,
                    help="--render-only: warm processes per checkout, alternated")
    ap.add_argument("--no-pyc", action="store_true",
                    help="fray's processes keep the environment's bytecode setting")
    args = ap.parse_args()
    if args.render_only:
        return render_only(args.after, args.before, args.runs, args.rounds)
    out = Path(tempfile.mkdtemp())
    rows = commands(out, args.after, args.before, pyc=not args.no_pyc)
    times = {(r, c): [] for r, cols in rows.items() for c in cols}
    for run in range(args.runs + 1):  # run 0 warms the numba caches, not timed
        for r, cols in rows.items():
            for c, (cmd, env) in cols.items():
                if r == "field150":
                    cmd = [*cmd, f"seed={random.randrange(10**6)}"]
                t = _timed(cmd, env=env, cwd=out)
                if run:
                    times[r, c].append(t)
    print(f"median of {args.runs} alternating runs; CPU s (wall s); load average "
          f"{os.getloadavg()[0]:.1f} at the end; fray bytecode cached: {not args.no_pyc}")
    cols = ["fray", "before", "POV-Ray"]
    print(f"{'target':10s}" + "".join(f"{c:>16s}" for c in cols) +
          f"{'fray/POV cpu':>14s}{'fray/before':>13s}  goal")
    goals = {**{k: "fray/POV <= 0.5" for k in TARGETS}, "warm 8x6": "<= 0.35 s",
             "field150": "<= 1.2 s"}
    for r, cols_ in rows.items():
        med = {c: (statistics.median(x[0] for x in times[r, c]),
                   statistics.median(x[1] for x in times[r, c])) for c in cols_}
        cells = "".join(f"{f'{med[c][0]:.2f} ({med[c][1]:.2f})' if c in med else '-':>16s}"
                        for c in cols)
        pov = f"{med['fray'][0] / med['POV-Ray'][0]:14.2f}" if "POV-Ray" in med else \
            f"{'-':>14s}"
        bef = f"{med['fray'][0] / med['before'][0]:13.2f}" if "before" in med else f"{'-':>13s}"
        print(f"{r:10s}{cells}{pov}{bef}  {goals[r]}")
    if args.cold:
        cache = out / "cold-cache"
        env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
        cpu, wall = _timed([*_fray(args.after), "render", "showcase", "-W", "64", "-H", "48", "-o",
                            str(out / "cold.exr"), "--quiet"], env=env)
        print(f"first run (empty numba cache, showcase 64x48): {cpu:.1f} s CPU, {wall:.1f} s "
              "wall; goal <= 20 s or progress lines (fray warmup)")
    shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
