"""Polygonizing implicit fields: fray's lazy octree vs scikit-image and fogleman's sdf.

Prints, in one run, wall and CPU (user + sys, all threads) seconds:
- fray (`polygonize`, each method: marching cubes, dual contouring, the paper's marching
  tetrahedra, on the interval-pruned octree) on the paper's screw and blend at depth 8
  (an effective 256^3 grid): time, interval-evaluated cells per second, triangles, mean
  vertex distance to the surface;
- scikit-image's `marching_cubes` on a dense 256^3 grid of the same fields over the
  same cube, the sampling (fray's numba point interpreter, all threads) included;
- fogleman's sdf (PyPI `sdfcad`, which pins numpy < 2, so it runs in its own venv:
  FRAY_SDF_PYTHON, default /tmp/polygon-sdfvenv/bin/python) at 2^22 samples (fogleman's
  default; sdfcad's own is 2^18, so it is passed) on a sphere and a box minus a sphere,
  against fray with its box chosen so that its leaf cell equals sdf's step.

Vertex distance to the surface is |F| / |grad F| (first order; exact for the sphere's
and the box's distance fields).  Times are the best of `--repeat` runs (default 3)
after a warm-up, so no numba compilation is timed.
Bench-only packages: scikit-image is a fray dependency;
`python -m venv /tmp/polygon-sdfvenv && /tmp/polygon-sdfvenv/bin/pip install sdfcad`.
Run: `.venv/bin/python bench/polygonize.py`.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import fray
from fray.expr import compile_tape, gradient
from fray.expr.kernels import eval_points
from fray.polygonize import field_expr, polygonize, root_cube
from fray.scene.loader import load_scene

ROOT = Path(__file__).resolve().parents[1]
SDF_PYTHON = os.environ.get("FRAY_SDF_PYTHON", "/tmp/polygon-sdfvenv/bin/python")

SDF_SCRIPT = r"""
import json, sys, time
import numpy as np
from sdf import box, sphere
from sdf.mesh import _estimate_bounds
shapes = {"sphere": sphere(1.0), "box-minus-sphere": box(2.0) - sphere(1.25)}
samples, repeat = 2**22, int(sys.argv[2])
out = {}
for name, s in shapes.items():
    s.generate(samples=samples, verbose=False)  # warm-up
    best = (float("inf"), 0.0)
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        pts = np.array(s.generate(samples=samples, verbose=False))
        best = min(best, (time.perf_counter() - t, time.process_time() - c))
    (x0, y0, z0), (x1, y1, z1) = _estimate_bounds(s)
    step = ((x1 - x0) * (y1 - y0) * (z1 - z0) / samples) ** (1 / 3)  # as generate() does
    out[name] = (best[0], best[1], step)
    np.save(sys.argv[1] + "/" + name + ".npy", pts)
print(json.dumps(out))
"""

METHODS = ("cubes", "dual", "tetra")


def _best(fn, repeat, warm=True):
    """(wall, cpu) seconds of the fastest of `repeat` runs after a warm-up, and its result."""
    if warm:
        fn()
    best, res = (np.inf, np.inf), None
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        res = fn()
        best = min(best, (time.perf_counter() - t, time.process_time() - c))
    return best, res


def _distance(expr, pts):
    """Mean |F| / |grad F| over the points: their distance to F = 0, to first order."""
    f = eval_points(compile_tape([expr]), pts.T)[0]
    g = eval_points(compile_tape(gradient(expr)), pts.T)
    return float(np.mean(np.abs(f) / np.linalg.norm(g, axis=0)))


def _scene_field(name):
    o = load_scene(name)[0].objects[0]
    return o.shape.field, o.shape.bounds


def _skimage(expr, bounds, n, repeat):
    from skimage.measure import marching_cubes

    origin, side = root_cube(bounds, 8)
    tape = compile_tape([expr])
    step = side / n

    def run():
        g = origin[:, None] + step * np.arange(n + 1)[None, :]
        x, y, z = np.meshgrid(g[0], g[1], g[2], indexing="ij")
        vol = eval_points(tape, np.stack([x.ravel(), y.ravel(), z.ravel()])).reshape(x.shape)
        v, f, _, _ = marching_cubes(vol, 0.0, spacing=(step, step, step))
        return v + origin, f

    return _best(run, repeat, warm=False)  # nothing to compile: eval_points ran already


def equal_cell_bounds(expr, step):
    """(depth, bounds) for which fray's leaf cell is exactly `step`: the field's box grown
    to a cube of step * 2^depth / (1 + 4 / 2^depth) (root_cube adds 2 cells a side)."""
    lo, hi = (np.asarray(b) for b in fray.fields.derive_bounds(expr))
    ext = float((hi - lo).max())
    depth = 1
    while step * 2**depth / (1 + 4 / 2**depth) < ext:
        depth += 1
    half = 0.5 * step * 2**depth / (1 + 4 / 2**depth) * (1 - 1e-9)
    c = 0.5 * (lo + hi)
    return depth, (tuple(c - half), tuple(c + half))


def _row(label, t, ntri, err, cells=None):
    extra = f"  {cells / t[0] / 1e6:6.2f} M cells/s" if cells else ""
    print(f"  {label:36s} {t[0]:7.3f} s wall {t[1]:7.3f} s cpu  {ntri:9d} triangles  "
          f"mean |d| {err:.2e}{extra}")


def _ratio(label, theirs, ours):
    print(f"  {label}: fray is {theirs[0] / ours[0]:.1f}x faster (wall), "
          f"{theirs[1] / ours[1]:.1f}x (cpu)")


def _fray(field, bounds, depth, expr, repeat, methods, label=""):
    """Rows of fray's methods; the cubes time for the ratio."""
    times = {}
    for method in methods:
        t, p = _best(lambda m=method: polygonize(field, depth=depth, bounds=bounds, method=m),
                     repeat)
        _row(f"fray {method}, depth {depth}{label}", t, len(p.faces),
             _distance(expr, p.vertices), p.cells)
        times[method] = t
    return times


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--methods", default=",".join(METHODS),
                    help=f"fray methods to time (default {','.join(METHODS)})")
    args = ap.parse_args()
    methods = args.methods.split(",")
    print(f"numba threads {os.environ.get('NUMBA_NUM_THREADS', os.cpu_count())}, "
          f"{os.cpu_count()} cpus, load average {os.getloadavg()[0]:.1f}")
    for name in ("screw", "blend"):
        field, bounds = _scene_field(name)
        expr, _, _ = field_expr(field)
        if bounds is None:
            bounds = fray.fields.derive_bounds(expr)
        print(f"{name} at an effective 256^3:")
        ours = _fray(field, bounds, 8, expr, args.repeat, methods)
        t, (v, f) = _skimage(expr, bounds, 256, args.repeat)
        _row("skimage marching_cubes, dense", t, len(f), _distance(expr, v))
        for m, tm in ours.items():
            _ratio(f"vs skimage, {m}", t, tm)
    _sdf(args.repeat, methods)
    print(f"load average at the end {os.getloadavg()[0]:.1f}")


def _sdf(repeat, methods):
    shapes = {"sphere": fray.fields.sphere((0, 0, 0), 1.0),
              "box-minus-sphere": fray.fields.box((-1, -1, -1), (1, 1, 1))
              - fray.fields.sphere((0, 0, 0), 1.25)}
    if not Path(SDF_PYTHON).exists():
        print(f"sdf: no interpreter at {SDF_PYTHON} (see the docstring)")
        return
    with tempfile.TemporaryDirectory() as tmp:
        run = subprocess.run([SDF_PYTHON, "-c", SDF_SCRIPT, tmp, str(repeat)],
                             capture_output=True, text=True)
        if run.returncode != 0:
            print("sdf failed:", run.stderr[-500:])
            return
        sdf_times = json.loads(run.stdout.strip().splitlines()[-1])
        for name, field in shapes.items():
            expr, _, _ = field_expr(field)
            pts = np.load(Path(tmp) / f"{name}.npy")
            wall, cpu, step = sdf_times[name]
            print(f"{name} (sdf's 2^22 samples, cell {step:.5f}):")
            _row("sdf (sdfcad) generate", (wall, cpu), len(pts) // 3, _distance(expr, pts))
            depth, bounds = equal_cell_bounds(expr, step)
            ours = _fray(field, bounds, depth, expr, repeat, methods, ", same cell")
            for m, tm in ours.items():
                _ratio(f"vs sdf, {m}", (wall, cpu), tm)


if __name__ == "__main__":
    sys.exit(main())
