"""fray's path integrator against Mitsuba 3 at equal time, on one twin scene.

The scene (issue 15): three diffuse spheres on a diffuse floor (a 20 x 20 quad) under a
2 x 2 rectangle light of radiance 10, black background, 640x480, path tracing with
fray max_depth 5 (= Mitsuba's 6: Mitsuba counts the camera segment), box pixel filter.
Each renderer runs with each of its samplers named (--fray-samplers, default sobol and
independent; --mitsuba-samplers, default independent, Mitsuba's default, and ldsampler,
its (0, 2)-sequence, the like of fray's sobol). Against a Mitsuba 2048-spp reference
(independent sampler) it prints, at
equal wall time (1) of the render call alone and (2) of the whole process (start to
image in memory: imports, scene load, JIT / numba cache, render), the mean HDR-FLIP
(`flip_evaluator.evaluate(ref, test, "HDR")`) and relMSE (mean (x - ref)^2 /
(ref^2 + 1e-2)) of each renderer's image, raw and after the same OIDN pass (HDR,
albedo + normal guides from each renderer's own AOVs; `fray.engine.denoise.denoise`).

Mitsuba renders `--mitsuba-spp` (default 16) samples; the budgets are the times of its
first sampler's run. fray's samples per pixel for each equal-time budget start from a
linear fit of its time against spp (two calibration runs per sampler), then step by one
sample up or down (the load of a shared machine drifts): the largest that ran within the
budget (+5 %) is kept. Every timed run is a fresh process with warm caches (numba's,
Dr.Jit's kernel cache): a warm-up run of each comes first, and
each configuration runs twice, the faster counting.

Mitsuba and flip-evaluator live in their own venv (FRAY_MITSUBA_PYTHON, default
/tmp/mitsuba-venv/bin/python):
    python3 -m venv /tmp/mitsuba-venv && /tmp/mitsuba-venv/bin/pip install mitsuba \\
        flip-evaluator
and its llvm_ad_rgb variant needs LLVM: on Debian 12 `apt-get install libllvm19`, then
DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 (the default here if that
file exists). Without them the bench says what is missing and exits 0.
Run: `.venv/bin/python bench/vs_mitsuba.py` (about 5-10 min, most of it the reference,
which is kept in --out and reused).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

MITSUBA_PYTHON = os.environ.get("FRAY_MITSUBA_PYTHON", "/tmp/mitsuba-venv/bin/python")
LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"
W, H = 640, 480
MAX_DEPTH = 5  # fray's (pbrt's) meaning; Mitsuba's is this + 1
EPS = 1e-2  # relMSE's epsilon

EYE, TARGET, FOV = (0.0, 2.2, 6.5), (0.0, 0.6, 0.0), 40.0  # vertical fov
FLOOR = (10.0, (0.6, 0.6, 0.6))  # half size, albedo
SPHERES = (((-1.3, 0.5, 0.0), 0.5, (0.7, 0.2, 0.2)),
           ((0.0, 0.7, -0.5), 0.7, (0.2, 0.6, 0.2)),
           ((1.3, 0.5, 0.3), 0.5, (0.2, 0.3, 0.7)))
LIGHT_Y, LIGHT_HALF, RADIANCE = 3.0, 1.0, 10.0  # a 2 x 2 square at y = 3 facing down

MITSUBA_SCRIPT = r"""
import json, os, sys, time
import numpy as np
import mitsuba as mi
mi.set_variant("llvm_ad_rgb")
from mitsuba import ScalarTransform4f as T
a = json.loads(sys.argv[1])
d = {"type": "scene",
     "integrator": {"type": "aov", "aovs": "albedo:albedo,nn:sh_normal",
                    "img": {"type": "path", "max_depth": a["max_depth"] + 1}},
     "sensor": {"type": "perspective", "fov": a["fov"], "fov_axis": "y",
                "to_world": T().look_at(origin=a["eye"], target=a["target"], up=[0, 1, 0]),
                "film": {"type": "hdrfilm", "width": a["w"], "height": a["h"],
                         "rfilter": {"type": "box"}},
                "sampler": {"type": a["sampler"], "sample_count": a["spp"]}},
     "floor": {"type": "rectangle", "to_world": T().rotate([1, 0, 0], -90).scale(a["floor"]),
               "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb",
                                                           "value": a["floor_rgb"]}}},
     "light": {"type": "rectangle",
               "to_world": T().translate([0, a["light_y"], 0]).rotate([1, 0, 0], 90)
                              .scale(a["light_half"]),
               "emitter": {"type": "area", "radiance": {"type": "rgb",
                                                        "value": a["radiance"]}}}}
for k, (c, r, rgb) in enumerate(a["spheres"]):
    d[f"s{k}"] = {"type": "sphere", "center": c, "radius": r,
                  "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": rgb}}}
scene = mi.load_dict(d)
passes = max(1, a["spp"] // 256)  # the reference in passes of at most 256 spp
spp = a["spp"] // passes
t1 = time.perf_counter()
acc = 0.0
for p in range(passes):
    acc = acc + np.array(mi.render(scene, spp=spp, seed=a["seed"] + p), dtype=np.float64)
img = acc / passes
t2 = time.perf_counter()
t3 = time.time()
np.save(a["out"], img.astype(np.float32))  # colour, albedo, normal
print(json.dumps({"render_s": t2 - t1,
                  "process_s": t3 - float(os.environ["FRAY_BENCH_T0"])}))
"""

FLIP_SCRIPT = r"""
import json, sys
import numpy as np
import flip_evaluator as flip
ref = np.load(sys.argv[1])[..., :3]
print(json.dumps([float(flip.evaluate(ref, np.load(p), "HDR")[1]) for p in sys.argv[2:]]))
"""


def fray_scene(floor="mesh"):
    """The twin in fray; its floor a two-triangle mesh (Embree) or, with floor="box", an
    exact box whose top face is that square (the quadric BVH, like the spheres)."""
    import fray
    from fray.geometry.mesh import Mesh

    s, albedo = FLOOR
    if floor == "box":
        shape = fray.shapes.box((-s, -1.0, -s), (s, 0.0, s))
    else:
        shape = Mesh(np.array([[-s, 0, -s], [s, 0, -s], [s, 0, s], [-s, 0, s]], dtype=float),
                     np.array([[0, 2, 1], [0, 3, 2]]))
    objs = [fray.obj(shape, fray.Material(color=albedo))]
    objs += [fray.obj(fray.shapes.sphere(c, r), fray.Material(color=rgb))
             for c, r, rgb in SPHERES]
    h = LIGHT_HALF
    light = fray.rect_light((-h, LIGHT_Y, -h), (2 * h, 0, 0), (0, 0, 2 * h),
                            intensity=RADIANCE * (2 * h) ** 2)  # radiance = I / area
    return fray.Scene(fray.look_at(EYE, TARGET, fov=FOV), tuple(objs), (light,),
                      background=(0, 0, 0), max_depth=MAX_DEPTH)


def _fray_worker(spp, seed, out, w, h, sampler):
    """One fray render in this (fresh) process: image + albedo + normal to `out`."""
    t0 = float(os.environ["FRAY_BENCH_T0"])
    from dataclasses import replace

    import fray

    scene = replace(fray_scene(), sampler=sampler)
    t1 = time.perf_counter()
    img = fray.render(scene, w, h, spp=spp, seed=seed, integrator="path")
    t2, t3 = time.perf_counter(), time.time()
    np.save(out, np.concatenate([img.beauty, img["albedo"], img["normal"]], axis=-1))
    print(json.dumps({"render_s": t2 - t1, "process_s": t3 - t0}))


REPEAT = 2  # timed runs of each configuration; the fastest counts (the load drifts)


def _run(cmd, env=None, repeat=1):
    """The JSON the command prints last; with repeat > 1, each time the fastest run's."""
    best = None
    for _ in range(repeat):
        t0 = time.time()
        c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        r = subprocess.run(cmd, capture_output=True, text=True,
                           env={**os.environ, **(env or {}), "FRAY_BENCH_T0": repr(t0)})
        c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        if r.returncode:
            sys.exit(f"vs_mitsuba: {cmd[0]} failed:\n{r.stderr[-2000:]}")
        out = json.loads(r.stdout.strip().splitlines()[-1])
        if isinstance(out, dict):  # the whole process's CPU time
            out["cpu_s"] = c1.ru_utime - c0.ru_utime + c1.ru_stime - c0.ru_stime
        best = out if best is None else {k: min(v, out[k]) for k, v in best.items()}
    return best


def _mitsuba(spp, seed, out, repeat=REPEAT, sampler="independent"):
    args = {"w": W, "h": H, "spp": spp, "seed": seed, "out": str(out), "max_depth": MAX_DEPTH,
            "sampler": sampler,
            "eye": list(EYE), "target": list(TARGET), "fov": FOV, "floor": FLOOR[0],
            "floor_rgb": list(FLOOR[1]), "light_y": LIGHT_Y, "light_half": LIGHT_HALF,
            "radiance": [RADIANCE] * 3, "spheres": [list(s) for s in SPHERES]}
    env = {"DRJIT_LIBLLVM_PATH": os.environ.get("DRJIT_LIBLLVM_PATH", LLVM)}
    return _run([MITSUBA_PYTHON, "-c", MITSUBA_SCRIPT, json.dumps(args)], env, repeat)


def _fray(spp, seed, out, repeat=REPEAT, sampler="sobol"):
    return _run([sys.executable, __file__, "--fray-worker", str(spp), str(seed), str(out),
                 str(W), str(H), sampler], repeat=repeat)


def _missing() -> str | None:
    if not Path(MITSUBA_PYTHON).exists():
        return f"no Mitsuba venv at {MITSUBA_PYTHON} (set FRAY_MITSUBA_PYTHON)"
    llvm = os.environ.get("DRJIT_LIBLLVM_PATH", LLVM)
    if not Path(llvm).exists():
        return f"no LLVM library at {llvm} (apt-get install libllvm19, or set DRJIT_LIBLLVM_PATH)"
    r = subprocess.run([MITSUBA_PYTHON, "-c", "import mitsuba, flip_evaluator"],
                       capture_output=True, text=True)
    if r.returncode:
        return f"{MITSUBA_PYTHON} cannot import mitsuba and flip_evaluator: " \
               f"{r.stderr.strip().splitlines()[-1] if r.stderr.strip() else r.returncode}"
    return None


def rel_mse(ref, x):
    return float(np.mean((x - ref) ** 2 / (ref ** 2 + EPS)))


def _spp_for(budget, calib):
    """Largest spp whose fitted time (a + b spp over the calibration runs) fits budget."""
    (s0, t0), (s1, t1) = calib
    b = (t1 - t0) / (s1 - s0)
    a = t0 - b * s0
    return max(1, int((budget - a) / b)) if b > 0 else s1


def _equal_time(key, budget, calib, path, sampler, tries=4):
    """(spp, run) of fray's largest run within `budget` seconds (+5 %) of `key`
    (render_s or process_s): from the fitted spp, one step up while runs fit and one
    down while they do not (a shared machine's load drifts; each run is a best of two)."""
    spp, best, tried = _spp_for(budget, calib), None, {}
    for _ in range(tries):
        r = tried[spp] = _fray(spp, 4, path.with_suffix(f".{spp}.npy"), sampler=sampler)
        fits = r[key] <= 1.05 * budget
        if fits and (best is None or spp > best[0]):
            best = (spp, r)
        nxt = spp + 1 if fits else spp - 1
        if nxt < 1 or nxt in tried:
            break
        spp = nxt
    if best is None:  # even one sample ran over: report the smallest try as it is
        spp = min(tried)
        best = (spp, tried[spp])
    path.with_suffix(f".{best[0]}.npy").replace(path)
    return best


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="/tmp/fray-vs-mitsuba")
    p.add_argument("--mitsuba-spp", type=int, default=16)
    p.add_argument("--ref-spp", type=int, default=2048)
    p.add_argument("--fray-samplers", default="sobol,independent",
                   help="fray's samplers to run, comma-separated")
    p.add_argument("--mitsuba-samplers", default="independent,ldsampler",
                   help="Mitsuba's samplers (independent, ldsampler, multijitter, orthogonal, "
                        "stratified), comma-separated; the first sets the time budgets")
    p.add_argument("--keys", default="render,process",
                   help="equal-time budgets: render (the render call's wall time), process "
                        "(the whole process's), cpu (the whole process's user + sys: "
                        "equal work, robust to a shared machine's load), comma-separated")
    p.add_argument("--fray-worker", nargs=6, help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.fray_worker:
        spp, seed, out, w, h, sampler = a.fray_worker
        return _fray_worker(int(spp), int(seed), out, int(w), int(h), sampler)
    why = _missing()
    if why:
        print(f"vs_mitsuba: skipped: {why}")
        return 0
    from fray.engine.denoise import denoise

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    ref_path = out / f"ref_{a.ref_spp}.npy"
    if not ref_path.exists():
        print(f"reference: Mitsuba {a.ref_spp} spp ...", flush=True)
        r = _mitsuba(a.ref_spp, 1000, ref_path, repeat=1)
        print(f"  {r['render_s']:.1f} s", flush=True)
    ref = np.load(ref_path)[..., :3].astype(np.float64)

    fray_samplers = a.fray_samplers.split(",")
    runs = {}
    for k, sampler in enumerate(a.mitsuba_samplers.split(",")):
        path = out / f"mitsuba_{sampler}.npy"
        _mitsuba(a.mitsuba_spp, 1, path, 1, sampler)  # warm Dr.Jit's kernel cache
        runs[f"mitsuba {sampler}"] = (a.mitsuba_spp, _mitsuba(a.mitsuba_spp, 2, path,
                                                              sampler=sampler), path)
        if k == 0:
            budget = runs[f"mitsuba {sampler}"][1]
    for sampler in fray_samplers:
        _fray(1, 1, out / "warm_fray.npy", 1, sampler)  # warm numba's cache
        calib = [(s, _fray(s, 3, out / f"cal{s}.npy", sampler=sampler)) for s in (2, 8)]
        for key in [f"{k}_s" for k in a.keys.split(",")]:
            path = out / f"fray_{sampler}_{key}.npy"
            spp, r = _equal_time(key, budget[key], [(s, r[key]) for s, r in calib], path,
                                 sampler)
            runs[f"fray {sampler} ({key[:-2]})"] = (spp, r, path)

    rows, files = [], []
    for name, (spp, r, path) in runs.items():
        x = np.load(path).astype(np.float64)
        col, alb, nrm = x[..., :3], x[..., 3:6], x[..., 6:9]
        t = time.perf_counter()
        den = denoise(col, alb, nrm).astype(np.float64)
        oidn_s = time.perf_counter() - t
        for kind, img in (("raw", col), ("oidn", den)):
            f = out / f"eval_{len(files)}.npy"
            np.save(f, img.astype(np.float32))
            files.append(f)
            rows.append([name, spp, r["render_s"], r["process_s"], r["cpu_s"], kind,
                         rel_mse(ref, img), oidn_s if kind == "oidn" else 0.0])
    flips = _run([MITSUBA_PYTHON, "-c", FLIP_SCRIPT, str(ref_path), *map(str, files)])
    print(f"\n{W}x{H}, max_depth {MAX_DEPTH} (fray) / {MAX_DEPTH + 1} (Mitsuba), reference "
          f"Mitsuba {a.ref_spp} spp; load average {os.getloadavg()[0]:.1f}, "
          f"{os.cpu_count()} cores")
    for name, (_, _, path) in runs.items():
        print(f"mean {name} - Mitsuba-ref radiance: "
              f"{np.load(path)[..., :3].mean() - ref.mean():+.4f} (ref mean {ref.mean():.4f})")
    print(f"{'renderer (equal time)':30s} {'spp':>4s} {'render s':>8s} {'process s':>9s} "
          f"{'CPU s':>6s} {'pass':>5s} {'HDR-FLIP':>8s} {'relMSE':>8s} {'OIDN s':>6s}")
    for row, fl in zip(rows, flips, strict=True):
        name, spp, rs, ps, cs, kind, rm, ds = row
        print(f"{name:30s} {spp:4d} {rs:8.2f} {ps:9.2f} {cs:6.2f} {kind:>5s} {fl:8.4f} "
              f"{rm:8.4f} {ds:6.2f}")
    print("(render/process s: wall, the fastest of two runs; CPU s: the process's user + sys)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
