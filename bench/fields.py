"""Implicit fields: evaluation cost, whole-process render time, and POV-Ray on the same scenes.

Prints, in one run:
- ns per point of the value and value+gradient tapes of the paper's screw and blend,
  through fray's numba interpreter (1M points, all threads);
- wall time of a fresh `fray render` process at 640x480 for each scene: first with a
  never-seen field (a parameter changed, so nothing about this field was ever cached)
  and then a repeat;
- the same for a random ~150-node field (bench/scenes/field150.py, new seed each run);
- wall time of POV-Ray 3.7 (`povray`, 2 threads, no AA) on equivalent scenes
  (bench/pov/*.pov, max_gradient tuned by hand), if it is installed.

Run: `.venv/bin/python bench/fields.py` (about a minute).
"""

from __future__ import annotations

import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FRAY = [sys.executable, "-m", "fray.cli"]


def _wall(cmd, **kw):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed:\n{r.stderr}")
    return dt


def eval_costs():
    from fray.expr import compile_tape, gradient, trace_scalar
    from fray.expr.kernels import eval_points
    from fray.scene.loader import load_scene

    rng = np.random.default_rng(0)
    pts = rng.uniform(-2, 2, (3, 1_000_000))
    rows = []
    for name in ("screw", "blend"):
        scene, _ = load_scene(name)
        field = scene.objects[0].shape.field
        expr = trace_scalar(field)
        value = compile_tape([expr])
        grad = compile_tape([expr, *gradient(expr)])
        out = []
        for tape in (value, grad):
            eval_points(tape, pts[:, :1000])
            t0 = time.perf_counter()
            eval_points(tape, pts)
            out.append((time.perf_counter() - t0) / pts.shape[1] * 1e9)
        rows.append((name, value.size, grad.size, *out))
    return rows


def field150_nodes():
    from fray.expr import trace_scalar
    from fray.expr.node import nodes_in_order
    from fray.scene.loader import load_scene

    scene, _ = load_scene(str(ROOT / "bench/scenes/field150.py"))
    return len(nodes_in_order([trace_scalar(scene.objects[0].shape.field)]))


def main():
    print("field evaluation (numba tape interpreter, 1M points):")
    for name, nv, ng, tv, tg in eval_costs():
        print(f"  {name:6s} value: {nv:3d} instructions {tv:6.1f} ns/point;"
              f"  value+gradient: {ng:3d} instructions {tg:6.1f} ns/point")
    out = Path(tempfile.mkdtemp())
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    print("\nwhole process, 640x480, 1 spp (wall seconds):")
    print(f"  {'scene':10s} {'never-seen':>10s} {'repeat':>8s} {'POV-Ray 3.7':>12s} "
          f"{'fray/POV':>9s}")
    pov = shutil.which("povray")
    jitter = random.random() * 1e-6
    for name, param in (("screw", "twist"), ("blend", "k"), ("field150", "seed")):
        spec = str(ROOT / "bench/scenes/field150.py") if name == "field150" else name
        base = {"twist": 1.4, "k": 1.7, "seed": 1}[param]
        new = base + jitter if param != "seed" else random.randrange(10**6)
        cmd = [*FRAY, "render", spec, "-o", str(out / f"{name}.exr"), "--quiet"]
        t_new = _wall([*cmd, "--set", f"{param}={new}"], env=env)
        t_rep = _wall([*cmd, "--set", f"{param}={new}"], env=env)
        t_pov = None
        pov_file = ROOT / "bench/pov" / f"{name}.pov"
        if pov and pov_file.exists():
            t_pov = _wall([pov, f"+I{pov_file}", f"+O{out / name}.png", "+W640", "+H480",
                           "-D", "+WT2", "-A", "-GA"], cwd=out)
        pov_s = f"{t_pov:12.2f}" if t_pov else f"{'-':>12s}"
        ratio = f"{t_rep / t_pov:9.2f}" if t_pov else f"{'-':>9s}"
        print(f"  {name:10s} {t_new:10.2f} {t_rep:8.2f} {pov_s} {ratio}")
    print(f"  (field150 is a random smooth union of capsules, {field150_nodes()} DAG nodes)")
    if not pov:
        print("  (POV-Ray not installed: apt-get install povray)")
    shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
