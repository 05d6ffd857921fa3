"""Would code generated per field beat fray's tape interpreters? (issue 10, the last idea)

    .venv/bin/python bench/generated_tape.py [--scene screw] [--runs 7]

For each implicit surface of each scene, the value tape's and the gradient tape's
interval enclosures and the value tape's point values are run three ways on the same
inputs: fray's interpreters (`run_intervals`, `run_points`), and numba code generated
for that one tape:
- op-major: the interpreter unrolled. Each instruction is its own lane loop with its
  registers as literals, through the interpreters' own helpers (`_imul`, `_iadd`, ...,
  `_sincos_rows`), so nothing is decoded at run time;
- lane-major: one loop over the lanes, each register a local variable (no memory
  traffic between instructions), through the same scalar helpers (`_imul`, `_isincos`,
  ...).
Only tapes of the common ops (add, sub, mul, neg, abs, min, max, sin and cos) are
generated (others print "-"): `_op_lanes` with a literal op code would inline every op's
code, and numba took ~10 minutes to compile 23 instructions that way.
Outputs are checked bit for bit against the interpreter's. Each cell is the median over
`--runs` of the time per call inside one numba loop (no Python call in the timing), for
a chunk of n lanes, as the marcher's calls have (35-65 lanes typically, at most 1024),
printed as interpreter time / generated time (above 1: generated code is faster), with
the seconds numba took to compile the generated code for that tape. Boxes are random
pieces inside the surface's bounding box, 32 to 4096 eps long, as the marcher's are.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from tape_timing import boxes_loop, per_call, pieces, points_loop

from fray.engine.build import build
from fray.expr.ops import OPCODES, TAPE_ONLY
from fray.scene.loader import load_scene

NAMES = {v: k for k, v in {**OPCODES, **TAPE_ONLY}.items()}
LANES = (16, 64, 256, 1024)
HEAD = """import numba
from fray.expr.intervals import _iabs, _iadd, _iminmax, _imul, _isincos, _isub, _sincos_rows
from fray.expr.scalarmath import fmax, fmin
from fray.expr.trig import sincos

JIT = numba.njit(cache=False, error_model="numpy", _nrt=False)
"""
INTERVAL = {  # lane-major interval ops: result (rl, rh) from l{a}, h{a}, l{b}, h{b}
    "add": "_iadd(l{a}, h{a}, l{b}, h{b})", "sub": "_isub(l{a}, h{a}, l{b}, h{b})",
    "mul": "_imul(l{a}, h{a}, l{b}, h{b})", "abs": "_iabs(l{a}, h{a})",
    "max": "_iminmax(l{a}, h{a}, l{b}, h{b}, True)", "neg": "-h{a}, -l{a}",
    "min": "_iminmax(l{a}, h{a}, l{b}, h{b}, False)",
}
POINT = {"add": "v{a} + v{b}", "sub": "v{a} - v{b}", "mul": "v{a} * v{b}",
         "neg": "-v{a}", "abs": "abs(v{a})", "max": "fmax(v{a}, v{b})",
         "min": "fmin(v{a}, v{b})"}


def _op_major(tape, name):
    """Interval code, one lane loop per instruction (the interpreter unrolled); None if
    the tape has an op this generator does not write."""
    out = ["@JIT", f"def {name}(consts, lo, hi, inlo, inhi, n):"]
    for i, (op, d, a, b, _) in enumerate(tape.code):
        kind = NAMES[op]
        v = repr(float(tape.consts[i]))
        if kind == "var":
            out += ["    for k in range(n):",
                    f"        lo[{d}, k] = inlo[{a}, k]", f"        hi[{d}, k] = inhi[{a}, k]"]
        elif kind == "const":
            out += ["    for k in range(n):", f"        lo[{d}, k] = {v}",
                    f"        hi[{d}, k] = {v}"]
        elif kind == "sincos":
            out.append(f"    _sincos_rows(lo, hi, {a}, {d}, {b}, n, True, False)")
        elif kind in ("sin", "cos"):
            out.append(f"    _sincos_rows(lo, hi, {a}, {d}, {d}, n, False, {kind == 'cos'})")
        elif kind in INTERVAL:  # (`_op_lanes` would inline every op's code: minutes to compile)
            expr = INTERVAL[kind].replace("l{a}, h{a}", "lo[{a}, k], hi[{a}, k]").replace(
                "l{b}, h{b}", "lo[{b}, k], hi[{b}, k]").replace("-h{a}, -l{a}",
                                                                "-hi[{a}, k], -lo[{a}, k]")
            out += ["    for k in range(n):", f"        rl, rh = {expr.format(a=a, b=b)}",
                    f"        lo[{d}, k] = rl", f"        hi[{d}, k] = rh"]
        else:
            return None
    return out


def _lane_major(tape, name, points):
    """Interval (or point) code, one loop over the lanes, registers as locals; None if
    the tape has an op this generator does not write."""
    table = POINT if points else INTERVAL
    args = "consts, regs, inp, n" if points else "consts, lo, hi, inlo, inhi, n"
    out = ["@JIT", f"def {name}({args}):", "    for k in range(n):"]
    for i, (op, d, a, b, _) in enumerate(tape.code):
        kind = NAMES[op]
        if kind == "var":
            out.append(f"        v{d} = inp[{a}, k]" if points else
                       f"        l{d} = inlo[{a}, k]; h{d} = inhi[{a}, k]")
        elif kind == "const":
            v = repr(float(tape.consts[i]))
            out.append(f"        v{d} = {v}" if points else f"        l{d} = {v}; h{d} = {v}")
        elif kind == "sincos":
            out.append(f"        v{d}, v{b} = sincos(v{a})" if points else
                       f"        l{d}, h{d}, l{b}, h{b} = _isincos(l{a}, h{a})")
        elif kind in table:
            expr = table[kind].format(a=a, b=b)
            out.append(f"        v{d} = {expr}" if points else f"        l{d}, h{d} = {expr}")
        else:
            return None
    for o in tape.outs:
        out.append(f"        regs[{o}, k] = v{o}" if points else
                   f"        lo[{o}, k] = l{o}; hi[{o}, k] = h{o}")
    return out


def _driver(name, args):
    return ["@JIT", f"def drive_{name}({args}, reps):", "    for _ in range(reps):",
            f"        {name}({args})"]


def _module(lines, folder, stem):
    path = Path(folder) / f"{stem}.py"
    path.write_text(HEAD + "\n".join(lines) + "\n")
    spec = importlib.util.spec_from_file_location(stem, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _compare(label, tape, kinds, inputs, runs, folder):
    """One row per generated kind: interpreter / generated time per lane count."""
    inlo, inhi, mid = inputs
    width = inlo.shape[1]
    for kind in kinds:
        points = kind == "points lane-major"
        lines = (_lane_major(tape, "gen", points) if "lane" in kind
                 else _op_major(tape, "gen"))
        if lines is None:
            print(f"| {label} | {kind} | {tape.size} | - | " + " | ".join("-" * len(LANES)))
            continue
        args = "consts, regs, inp, n" if points else "consts, lo, hi, inlo, inhi, n"
        t = time.process_time()
        mod = _module(lines + _driver("gen", args), folder,
                      f"gen_{abs(hash((label, kind))) % 10**9}")
        regs = [np.zeros((tape.nregs, width)) for _ in range(4)]
        if points:
            mod.drive_gen(tape.consts, regs[0], mid, width, 1)
            compile_s = time.process_time() - t
            points_loop(tape.code, tape.consts, regs[1], mid, width, 1)
            same = all(np.array_equal(regs[0][o], regs[1][o], equal_nan=True) for o in tape.outs)
            ours = (tape.code, tape.consts, regs[1], mid)
            theirs = (tape.consts, regs[0], mid)
            gen, interp = mod.drive_gen, points_loop
        else:
            mod.drive_gen(tape.consts, regs[0], regs[1], inlo, inhi, width, 1)
            compile_s = time.process_time() - t
            boxes_loop(tape.code, tape.consts, regs[2], regs[3], inlo, inhi, width, 1)
            same = all(np.array_equal(regs[0][o], regs[2][o], equal_nan=True)
                       and np.array_equal(regs[1][o], regs[3][o], equal_nan=True)
                       for o in tape.outs)
            ours = (tape.code, tape.consts, regs[2], regs[3], inlo, inhi)
            theirs = (tape.consts, regs[0], regs[1], inlo, inhi)
            gen, interp = mod.drive_gen, boxes_loop
        if not same:
            raise SystemExit(f"{label} {kind}: generated code differs from the interpreter")
        cells = []
        for n in LANES:
            ti = per_call(interp, ours, n, runs)
            tg = per_call(gen, theirs, n, runs)
            cells.append(f"{ti / tg:.2f} ({1e9 * ti / n:.0f} ns)")
        print(f"| {label} | {kind} | {tape.size} | {compile_s:.1f} | " + " | ".join(cells))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", action="append", help="scene name or file (default: screw)")
    ap.add_argument("--runs", type=int, default=7)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    print(f"interpreter time / generated code time, median of {args.runs}; in brackets the "
          "interpreter's ns per lane")
    print("| tape | generated | instructions | compile s | "
          + " | ".join(f"n={n}" for n in LANES) + " |")
    print("| --- " * (4 + len(LANES)) + "|")
    with tempfile.TemporaryDirectory() as folder:
        sys.path.insert(0, folder)
        for name in args.scene or ["screw"]:
            for surface in build(load_scene(name)[0]).implicits:
                inputs = pieces(surface, max(LANES), rng)
                for label, tape in ((f"{name} value", surface.value_tape),
                                    (f"{name} gradient", surface.grad_tape)):
                    kinds = ["intervals op-major", "intervals lane-major"]
                    if tape is surface.value_tape:
                        kinds.append("points lane-major")
                    _compare(label, tape, kinds, inputs, args.runs, folder)


if __name__ == "__main__":
    main()
