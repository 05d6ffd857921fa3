"""The fused SINCOS tape instruction on and off, in one process (issue 10, round 7), and
libm's sin/cos against `fray.expr.trig` (session 7).

    python bench/sincos.py [--runs 5] [--aa 0.3] [--no-render]

The op alone: a numba loop over 8 or 128 arguments storing sin and cos, through libm
(`math.sin`, `math.cos`: one glibc `sincos` per lane) or `trig.sincos_near` (vectorised).
Per instruction: a tape sin(1.4x), cos(1.4x) less the tape 1.4x, interval and point
interpreters at 8 and 128 lanes.  Render: the screw at 640x480, CPU, the fusion switched
per render (`tape._sincos_pairs`), alternated; the images must be identical.  Both
switch the same code's fusion, so no second tree is needed and the load hits both alike.
"""

import argparse
import math
import time

import numba
import numpy as np

import fray
import fray.expr.tape as tape_mod
from fray.expr.kernels import run_intervals, run_points
from fray.expr.trace import X
from fray.expr.trig import sincos_near
from fray.scene.loader import load_scene

FUSE = tape_mod._sincos_pairs


def _fusion(on):
    tape_mod._sincos_pairs = FUSE if on else (lambda order, index: {})


@numba.njit(error_model="numpy")
def _libm_loop(x, s, c, reps):
    for _ in range(reps):
        for k in range(x.shape[0]):
            v = x[k]
            s[k] = math.sin(v)
            c[k] = math.cos(v)


@numba.njit(error_model="numpy")
def _trig_loop(x, s, c, reps):
    for _ in range(reps):
        for k in range(x.shape[0]):
            a, b = sincos_near(x[k])
            s[k] = a
            c[k] = b


def _op_alone(runs):
    rng = np.random.default_rng(1)
    for n in (8, 128):
        x = rng.uniform(-3.0, 3.0, n)
        s, c = np.empty(n), np.empty(n)
        reps = 400000 // n * 8
        t = {"libm": [], "trig": []}
        for r in range(runs + 1):
            for name, loop in (("libm", _libm_loop), ("trig", _trig_loop)):
                t0 = time.process_time()
                loop(x, s, c, reps)
                if r:
                    t[name].append((time.process_time() - t0) / reps / n * 1e9)
        libm, poly = (float(np.median(t[m])) for m in ("libm", "trig"))
        print(f"sin + cos alone {n:4d} lanes: libm {libm:5.1f} ns/lane, trig {poly:5.1f} "
              f"ns/lane, ratio {poly / libm:.2f}")


def _per_instruction(runs):
    e = 1.4 * X
    tapes = {"base": tape_mod.compile_tape([e])}
    for name in ("apart", "fused"):
        _fusion(name == "fused")
        tapes[name] = tape_mod.compile_tape([fray.sin(e), fray.cos(e)])
    _fusion(True)
    rng = np.random.default_rng(0)
    for n in (8, 128):
        lo_in = rng.uniform(-2.0, 2.0, (3, n))
        hi_in = lo_in + rng.uniform(0.0, 0.05, (3, n))
        reps = 40000 if n == 8 else 10000
        t = {}
        for r in range(runs + 1):
            for name, tape in tapes.items():
                lo, hi, regs = (np.zeros((tape.nregs, n)) for _ in range(3))
                t0 = time.process_time()
                for _ in range(reps):
                    run_intervals(tape.code, tape.consts, lo, hi, lo_in, hi_in, n)
                t1 = time.process_time()
                for _ in range(reps):
                    run_points(tape.code, tape.consts, regs, lo_in, n)
                t2 = time.process_time()
                if r:  # the first round compiles and warms
                    t.setdefault((name, "interval"), []).append((t1 - t0) / reps * 1e9)
                    t.setdefault((name, "point"), []).append((t2 - t1) / reps * 1e9)
        for kind in ("interval", "point"):
            base = np.median(t[("base", kind)])
            apart, fused = (np.median(t[(m, kind)]) - base for m in ("apart", "fused"))
            print(f"{kind:8s} {n:4d} lanes: sin + cos {apart / n:5.1f} ns/lane, "
                  f"sincos {fused / n:5.1f} ns/lane, ratio {fused / apart:.2f}")


def _render(runs, aa):
    scene, _ = load_scene("screw")
    kw = {"width": 640, "height": 480, "spp": 1, **({"aa": aa} if aa else {})}
    cpu = {"fused": [], "apart": []}
    for r in range(runs + 1):
        images = {}
        for name in ("fused", "apart") if r % 2 == 0 else ("apart", "fused"):
            _fusion(name == "fused")
            t0 = time.process_time()
            images[name] = np.asarray(fray.render(scene, **kw)["beauty"])
            if r:
                cpu[name].append(time.process_time() - t0)
        assert np.array_equal(images["fused"], images["apart"]), "images differ"
    _fusion(True)
    f, a = (float(np.median(cpu[m])) for m in ("fused", "apart"))
    print(f"screw 640x480{f' aa {aa}' if aa else ''} render CPU s, median of {runs}: "
          f"fused {f:.3f}, apart {a:.3f}, ratio {f / a:.3f} (images identical)")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--aa", type=float, default=None)
    p.add_argument("--no-render", action="store_true", help="the op and instruction rows only")
    args = p.parse_args()
    _op_alone(args.runs)
    _per_instruction(args.runs)
    if not args.no_render:
        _render(args.runs, args.aa)


if __name__ == "__main__":
    main()
