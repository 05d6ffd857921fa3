"""Polygonizing implicit fields: fray's lazy octree vs scikit-image and fogleman's sdf.

Prints, in one run:
- fray (`polygonize`, marching tetrahedra on the interval-pruned octree) on the paper's
  screw and blend at depth 8 (an effective 256^3 grid): time, interval-evaluated cells
  per second, triangles, mean vertex distance to the surface;
- scikit-image's `marching_cubes` on a dense 256^3 grid of the same fields over the
  same cube, the sampling (fray's numba point interpreter, all threads) included;
- fogleman's sdf (PyPI `sdfcad`, which pins numpy < 2, so it runs in its own venv:
  FRAY_SDF_PYTHON, default /tmp/polygon-sdfvenv/bin/python) at its default 2^22
  samples on a sphere and a box minus a sphere, against fray at the same cell size.

Vertex distance to the surface is |F| / |grad F| (first order; exact for the sphere's
and the box's distance fields).  Times are the best of `--repeat` runs (default 2)
after a warm-up, so no numba compilation is timed.
Bench-only packages (not in pyproject): `pip install scikit-image` in fray's venv;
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
out = {}
for name, s in shapes.items():
    s.generate(verbose=False)  # warm-up
    t = time.perf_counter()
    pts = np.array(s.generate(verbose=False))
    (x0, y0, z0), (x1, y1, z1) = _estimate_bounds(s)
    step = ((x1 - x0) * (y1 - y0) * (z1 - z0) / 2**22) ** (1 / 3)  # as generate() does
    out[name] = (time.perf_counter() - t, step)
    np.save(sys.argv[1] + "/" + name + ".npy", pts)
print(json.dumps(out))
"""


def _best(fn, repeat):
    fn()
    best, res = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        res = fn()
        best = min(best, time.perf_counter() - t)
    return best, res


def _distance(expr, pts):
    """Mean |F| / |grad F| over the points: their distance to F = 0, to first order."""
    f = eval_points(compile_tape([expr]), pts.T)[0]
    g = eval_points(compile_tape(gradient(expr)), pts.T)
    return float(np.mean(np.abs(f) / np.linalg.norm(g, axis=0)))


def _scene_field(name):
    o = load_scene(name)[0].objects[0]
    return o.shape.field, o.shape.bounds


def _skimage(expr, bounds, n):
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

    return _best(run, 1)


def p_cell(field, depth):
    """fray's leaf cell side at `depth` for a field's derived box."""
    expr, _, _ = field_expr(field)
    return root_cube(fray.fields.derive_bounds(expr), depth)[1] / 2**depth


def _row(label, t, ntri, err, cells=None):
    extra = f"  {cells / t / 1e6:6.2f} M cells/s" if cells else ""
    print(f"  {label:34s} {t:7.3f} s  {ntri:9d} triangles  mean |d| {err:.2e}{extra}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()
    print(f"numba threads {os.environ.get('NUMBA_NUM_THREADS', os.cpu_count())}, "
          f"{os.cpu_count()} cpus")
    for name in ("screw", "blend"):
        field, bounds = _scene_field(name)
        expr, _, _ = field_expr(field)
        if bounds is None:
            from fray.fields import derive_bounds

            bounds = derive_bounds(expr)
        print(f"{name} at an effective 256^3:")
        t, p = _best(lambda f=field, b=bounds: polygonize(f, depth=8, bounds=b), args.repeat)
        _row("fray lazy octree, tetra", t, len(p.faces), _distance(expr, p.vertices), p.cells)
        try:
            t, (v, f) = _skimage(expr, bounds, 256)
            _row("skimage marching_cubes, dense", t, len(f), _distance(expr, v))
        except ImportError:
            print("  skimage: not installed (pip install scikit-image)")
    _sdf(args.repeat)


def _sdf(repeat):
    shapes = {"sphere": fray.fields.sphere((0, 0, 0), 1.0),
              "box-minus-sphere": fray.fields.box((-1, -1, -1), (1, 1, 1))
              - fray.fields.sphere((0, 0, 0), 1.25)}
    sdf_times = None
    with tempfile.TemporaryDirectory() as tmp:
        if Path(SDF_PYTHON).exists():
            run = subprocess.run([SDF_PYTHON, "-c", SDF_SCRIPT, tmp], capture_output=True,
                                 text=True)
            if run.returncode == 0:
                sdf_times = json.loads(run.stdout.strip().splitlines()[-1])
            else:
                print("sdf failed:", run.stderr[-500:])
        else:
            print(f"sdf: no interpreter at {SDF_PYTHON} (see the docstring)")
        for name, field in shapes.items():
            expr, _, _ = field_expr(field)
            print(f"{name} (sdf's 2^22 samples):")
            depths = (7,)
            if sdf_times:
                pts = np.load(Path(tmp) / f"{name}.npy")
                t, step = sdf_times[name]
                _row(f"sdf (sdfcad) generate, cell {step:.4f}", t, len(pts) // 3,
                     _distance(expr, pts))
                # fray at the depth whose leaf cell is nearest to sdf's, and one finer
                _, side = root_cube(fray.fields.derive_bounds(expr), 8)
                d = int(round(np.log2(side / step)))
                depths = (d, d + 1)
            for depth in depths:
                t, p = _best(lambda f=field, d=depth: polygonize(f, depth=d), repeat)
                _row(f"fray octree, depth {depth}, cell {p_cell(field, depth):.4f}", t,
                     len(p.faces),
                     _distance(expr, p.vertices), p.cells)


if __name__ == "__main__":
    sys.exit(main())
