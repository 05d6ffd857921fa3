"""Where the fixed cost of one `fray render` process goes (issues 8 and 10).

    .venv/bin/python bench/startup.py [--runs 5] [--before DIR] [SCENE [-W 8 -H 6] ...]

Each run is a fresh process that times its own stages around the real CLI (`fray render
... --quiet`): imports (numpy, numba, the rest of fray and its CLI), numba's target
set-up (the registries it installs before the first cached kernel loads), the cached
kernel loads themselves, the scene module, the build, the trace (render minus the loads
inside it) and the EXR + PNG save. Prints medians over the runs of CPU seconds
(user + sys, all threads) and wall seconds per stage, the load average, and the kernels
loaded. With `--before DIR` (another checkout, e.g. a `git archive` of main) its
processes alternate with this checkout's, and both columns are printed. Warm cache only:
one untimed render of each first fills it (a private cache per checkout). numpy and
numba are timed inside `import fray`, as the real process imports them. `--pyc` lets
the processes cache bytecode, as a user's install does (this environment may set
PYTHONDONTWRITEBYTECODE=1: then each process compiles fray from source), in a
temporary PYTHONPYCACHEPREFIX, so that neither checkout's tree gets .pyc files.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CHILD = r"""
import builtins, json, sys, time
sys.path.insert(0, sys.argv.pop(1))  # the checkout to time
clock = lambda: (time.process_time(), time.perf_counter())
t = {"start": clock()}
# numpy and numba are imported inside `import fray`, as in the real process (fray sets
# their environment and blocks some of numba's imports first): each stage ends where the
# first import statement naming it returns it fully initialised.
real_import = builtins.__import__
def marking_import(name, *a, **k):
    module = real_import(name, *a, **k)
    if name in ("numpy", "numba") and name not in t and not getattr(
            getattr(sys.modules.get(name), "__spec__", None), "_initializing", True):
        t[name] = clock()
        if "numba" in t:
            builtins.__import__ = real_import
    return module
builtins.__import__ = marking_import
import fray.cli
builtins.__import__ = real_import
t["fray"] = clock()
from numba.core import base, caching
import fray.engine.renderer as R
import fray.io.keep as K
import fray.scene.loader as L

spent = {}  # stage -> [cpu, wall], for stages timed inside the CLI
kernels = []  # (kernel, cpu s, the stage it loaded in)
inside = ["other"]  # the stages open now, innermost last
def timed(stage, fn, record=None):
    def run(*a, **k):
        c0, w0 = clock()
        outer = inside[-1]
        inside.append(stage)
        try:
            return fn(*a, **k)
        finally:
            inside.pop()
            c, w = clock()
            for key in (stage, f"{stage} in {outer}"):
                s = spent.setdefault(key, [0.0, 0.0])
                s[0] += c - c0
                s[1] += w - w0
            if record is not None:
                record(a, c - c0, outer)
    return run

depth = [0]
refresh = base.BaseContext.refresh
def outer_refresh(self):  # refresh recurses; time the outermost call only
    depth[0] += 1
    try:
        return (timed("numba set-up", refresh) if depth[0] == 1 else refresh)(self)
    finally:
        depth[0] -= 1
base.BaseContext.refresh = outer_refresh
caching.Cache.load_overload = timed(
    "kernel loads", caching.Cache.load_overload,
    lambda a, dt, where: kernels.append((a[0]._name.split(" at ")[0][10:], dt, where)))
L.load_scene = timed("scene()", L.load_scene)
R.build = timed("build", R.build)
K.save_final = timed("save", K.save_final)
render = timed("render", R.render)
fray.render = render
code = fray.cli.main(sys.argv[1:])
t["end"] = clock()
print(json.dumps({"t": t, "spent": spent, "kernels": kernels, "code": code}))
"""


def _child(tree, argv):
    env = {**os.environ, "NUMBA_CACHE_DIR": f"/tmp/numba-startup-bench-{Path(tree).name}"}
    r = subprocess.run([sys.executable, "-c", CHILD, str(tree), *argv], capture_output=True,
                       text=True, cwd=tree, env=env)
    if r.returncode != 0:
        raise RuntimeError(r.stderr[-2000:])
    return json.loads(r.stdout.strip().splitlines()[-1])


def _whole(tree, argv):
    """{"whole process": (cpu, wall)} of a plain `fray render` of checkout `tree`."""
    env = {**os.environ, "NUMBA_CACHE_DIR": f"/tmp/numba-startup-bench-{Path(tree).name}"}
    boot = f"import sys; sys.path.insert(0, {str(tree)!r}); from fray.cli import main; " \
           "sys.exit(main())"
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", boot, *argv], check=True, cwd=tree, env=env,
                   capture_output=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    return {"whole process": (cpu, wall)}


def stages(run):
    """{stage: (cpu, wall)} of one child's record."""
    t, s = run["t"], run["spent"]
    d = lambda a, b: (t[b][0] - t[a][0], t[b][1] - t[a][1])  # noqa: E731
    g = lambda key: s.get(key, [0.0, 0.0])  # noqa: E731
    setup, loads = g("numba set-up"), g("kernel loads")
    build, render = g("build"), g("render")
    in_build, in_render = g("kernel loads in build"), g("kernel loads in render")
    # set-up runs inside the first load, the loads inside build or render, build in render
    out = {"import numpy": d("start", "numpy"), "import numba": d("numpy", "numba"),
           "import fray + cli": d("numba", "fray"), "numba set-up": tuple(setup),
           "kernel loads": tuple(loads[i] - setup[i] for i in (0, 1)),
           "scene()": tuple(g("scene()")),
           "build": tuple(build[i] - in_build[i] for i in (0, 1)),
           "trace": tuple(render[i] - build[i] - in_render[i] for i in (0, 1)),
           "save": tuple(g("save"))}
    total = d("start", "end")
    out["other"] = tuple(total[i] - sum(v[i] for v in out.values()) for i in (0, 1))
    out["total (after interpreter start)"] = total
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--before", help="another checkout to time alternately")
    ap.add_argument("--pyc", action="store_true",
                    help="let Python cache bytecode (unset PYTHONDONTWRITEBYTECODE)")
    ap.add_argument("scene", nargs="?", default="screw")
    args, extra = ap.parse_known_args()
    extra = extra or ["-W", "8", "-H", "6"]
    trees = {"this": ROOT} | ({"before": Path(args.before).resolve()} if args.before else {})
    runs = {k: [] for k in trees}
    whole = {k: [] for k in trees}
    with tempfile.TemporaryDirectory() as tmp:
        if args.pyc:
            os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
            os.environ["PYTHONPYCACHEPREFIX"] = f"{tmp}/pyc"
        argv = ["render", args.scene, *extra, "--quiet", "-o", f"{tmp}/out.exr"]
        for tree in trees.values():
            _child(tree, argv)  # fills the numba cache
        load = [os.getloadavg()[0]]
        for _ in range(args.runs):
            for k, tree in trees.items():
                runs[k].append(_child(tree, argv))
                whole[k].append(_whole(tree, argv))
        load.append(os.getloadavg()[0])
    print(f"`fray render {args.scene} {' '.join(extra)} --quiet`, medians of {args.runs} "
          f"alternating runs, load average {load[0]:.1f} -> {load[1]:.1f}, bytecode cached: "
          f"{args.pyc or 'PYTHONDONTWRITEBYTECODE' not in os.environ}; CPU s (wall s)")
    kernels = {k: runs[k][-1]["kernels"] for k in trees}
    runs = {k: [stages(r) | w for r, w in zip(v, whole[k], strict=True)] for k, v in runs.items()}
    print("| stage | " + " | ".join(trees) + " |\n" + "| --- " * (len(trees) + 1) + "|")
    for stage in runs["this"][0]:
        cells = []
        for k in trees:
            cpu = statistics.median(t[stage][0] for t in runs[k])
            wall = statistics.median(t[stage][1] for t in runs[k])
            cells.append(f"{cpu:.3f} ({wall:.3f})")
        print(f"| {stage} | " + " | ".join(cells) + " |")
    for k in trees:
        print(f"kernels loaded ({k}; CPU ms, stage):", ", ".join(
            f"{n} {1000 * dt:.0f} ({where})" for n, dt, where in kernels[k]))


if __name__ == "__main__":
    main()
