"""How well OIDN denoises fray's twin of `vs_mitsuba.py` at a fixed spp, per source tree.

Fixed-spp errors do not depend on the machine's load, so this compares denoising guides
(albedo and normal AOVs) between trees (`--tree BASE --tree .`) on a shared machine. Each
tree renders the twin (`vs_mitsuba.fray_scene()`, max_depth 5) in a fresh process with
its own code (PYTHONPATH), at `--spp` with `--sampler`, once per seed of `--seeds`; with
Mitsuba 3 installed (see `vs_mitsuba.py`) Mitsuba renders it as often at `--mitsuba-spp`
(independent). Against the Mitsuba reference (`--ref`, vs_mitsuba's 2048-spp image, not
made here; for another `--view`, Mitsuba's at `--ref-spp`, made in --out) it prints the
mean relMSE and HDR-FLIP of each image raw, after `fray.engine.denoise.denoise` (OIDN,
noisy guides) and after OIDN with its guides prefiltered (`prefilter=True`), the relMSE
split into the light with the pixels near it and the rest; also fray's colour denoised
with Mitsuba's guides. PNG crops of the top rows (first seed; x4, clipped to [0, 1.5])
go to --out. Run: `.venv/bin/python bench/denoise_guides.py --tree /tmp/base --tree .`.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import vs_mitsuba as vm  # noqa: E402

FRAY_SCRIPT = r"""
import json, sys
from dataclasses import replace
import numpy as np
a = json.loads(sys.argv[1])
sys.path.insert(0, a["bench"])
import fray
import vs_mitsuba as vm
vm.EYE, vm.TARGET = tuple(a["eye"]), tuple(a["target"])
scene = replace(vm.fray_scene(), sampler=a["sampler"])
img = fray.render(scene, a["w"], a["h"], spp=a["spp"], seed=a["seed"], integrator="path")
np.save(a["out"], np.concatenate([img.beauty, img["albedo"], img["normal"]], axis=-1))
"""


def _render_fray(tree, spp, seed, sampler, view, out):
    """The twin by tree's own code in a fresh process: (H, W, 9) colour, albedo, normal."""
    tree = Path(tree).resolve()
    args = {"bench": str(tree / "bench"), "eye": view[0], "target": view[1], "w": view[2],
            "h": view[3], "sampler": sampler, "spp": spp, "seed": seed, "out": str(out)}
    r = subprocess.run([sys.executable, "-c", FRAY_SCRIPT, json.dumps(args)],
                       capture_output=True, text=True, cwd=tree,  # -c: cwd is sys.path[0]
                       env={**os.environ, "PYTHONPATH": str(tree)})
    if r.returncode:
        sys.exit(f"denoise_guides: fray ({tree}) failed:\n{r.stderr[-2000:]}")
    return np.load(out).astype(np.float64)


def _render_mitsuba(spp, seed, view, out):
    """Mitsuba's render of the twin seen from view (vs_mitsuba's script)."""
    vm.EYE, vm.TARGET, vm.W, vm.H = tuple(view[0]), tuple(view[1]), view[2], view[3]
    vm._mitsuba(spp, seed, out, repeat=1)
    return np.load(out).astype(np.float64)


def _flips(ref_path, images, out):
    """HDR-FLIP of each image against the reference (Mitsuba's venv), or NaNs without it."""
    if vm._missing():
        return [float("nan")] * len(images)
    files = []
    for k, img in enumerate(images):
        f = out / f"flip_{k}.npy"
        np.save(f, img.astype(np.float32))
        files.append(str(f))
    r = subprocess.run([vm.MITSUBA_PYTHON, "-c", vm.FLIP_SCRIPT, str(ref_path), *files],
                       capture_output=True, text=True)
    if r.returncode:
        sys.exit(f"denoise_guides: flip failed:\n{r.stderr[-2000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def _png(path, img, rows, cols, zoom=4, top=1.5):
    """A crop of img, clipped to [0, top] and scaled to 8 bits, each pixel zoom x zoom."""
    from PIL import Image as PILImage

    crop = np.clip(img[rows, cols] / top, 0.0, 1.0) ** (1 / 2.2)
    crop = np.repeat(np.repeat(crop, zoom, axis=0), zoom, axis=1)
    PILImage.fromarray((crop * 255 + 0.5).astype(np.uint8)).save(path)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tree", action="append", default=[],
                   help="a source tree to render with (repeatable; default: this one)")
    p.add_argument("--spp", type=int, default=10)
    p.add_argument("--seeds", default="4", help="fray's seeds, comma-separated (Mitsuba's: "
                   "2, 3, ...); the errors are their means")
    p.add_argument("--sampler", default="sobol")
    p.add_argument("--mitsuba-spp", type=int, default=16, help="0: no Mitsuba render")
    p.add_argument("--ref", default="/tmp/fray-vs-mitsuba/ref_2048.npy",
                   help="the reference of vs_mitsuba's view (not made here)")
    p.add_argument("--view", default=None,
                   help="another view 'ex,ey,ez,tx,ty,tz,W,H' (eye, target, size): its "
                        "reference is Mitsuba's at --ref-spp, made in --out")
    p.add_argument("--ref-spp", type=int, default=1024)
    p.add_argument("--out", default="/tmp/fray-denoise-guides")
    p.add_argument("--edge-px", type=int, default=4,
                   help="pixels within this many of the light (reference > 2) are its edge")
    a = p.parse_args(argv)
    from fray.engine.denoise import denoise

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    view = (list(vm.EYE), list(vm.TARGET), vm.W, vm.H)
    ref_path = Path(a.ref)
    if a.view:
        v = [float(x) for x in a.view.split(",")]
        view = (v[0:3], v[3:6], int(v[6]), int(v[7]))
        ref_path = out / f"ref_{a.view.replace(',', '_')}_{a.ref_spp}.npy"
        if not ref_path.exists():
            if vm._missing():
                sys.exit(f"denoise_guides: {vm._missing()}")
            print(f"reference: Mitsuba {a.ref_spp} spp ...", flush=True)
            _render_mitsuba(a.ref_spp, 1000, view, ref_path)
    if not ref_path.exists():
        sys.exit(f"denoise_guides: no reference at {ref_path} (run bench/vs_mitsuba.py)")
    ref = np.load(ref_path).astype(np.float64)
    ref_col = ref[..., :3]
    seeds = [int(x) for x in a.seeds.split(",")]
    runs = {}  # name: one (H, W, 9) image per seed
    for k, tree in enumerate(a.tree or [str(HERE.parent)]):
        runs[f"fray[{k}] {a.sampler} {a.spp} spp"] = [
            _render_fray(tree, a.spp, sd, a.sampler, view, out / f"fray_{k}_{sd}.npy")
            for sd in seeds]
    if a.mitsuba_spp and not vm._missing():
        runs[f"mitsuba independent {a.mitsuba_spp} spp"] = [
            _render_mitsuba(a.mitsuba_spp, 2 + j, view, out / f"mitsuba_{j}.npy")
            for j in range(len(seeds))]
    mitsuba = next((x for n, x in runs.items() if n.startswith("mitsuba")), None)

    from scipy.ndimage import binary_dilation

    rows, images = [], []
    light = ref_col.mean(axis=-1) > 2.0  # the light seen (radiance 10; nothing else > 2)
    edge = binary_dilation(light, iterations=a.edge_px)
    lit = edge & ~light & (ref_col.mean(axis=-1) > 0.05)  # partly covered by the light

    def add(name, imgs):
        errs = [(img - ref_col) ** 2 / (ref_col ** 2 + vm.EPS) for img in imgs]
        rows.append((name, np.mean([e.mean() for e in errs]),
                     np.mean([e[edge].sum() / e.size for e in errs]),
                     np.mean([e[~edge].sum() / e.size for e in errs]),
                     np.mean([img[lit].mean() for img in imgs])))
        images.append(imgs)

    for name, xs in runs.items():
        add(f"{name} raw", [x[..., :3] for x in xs])
        add(f"{name} oidn", [denoise(x[..., :3], x[..., 3:6], x[..., 6:9]).astype(np.float64)
                             for x in xs])
        add(f"{name} oidn prefiltered", [
            denoise(x[..., :3], x[..., 3:6], x[..., 6:9], prefilter=True).astype(np.float64)
            for x in xs])
        if mitsuba is not None and name.startswith("fray"):
            add(f"{name} oidn, Mitsuba's guides", [
                denoise(x[..., :3], m[..., 3:6], m[..., 6:9]).astype(np.float64)
                for x, m in zip(xs, mitsuba, strict=True)])
    flat = _flips(ref_path, [img for imgs in images for img in imgs], out)
    flips = [float(np.mean(flat[k * len(seeds):(k + 1) * len(seeds)]))
             for k in range(len(images))]
    cols = slice(200, 260)
    f32 = np.float32
    _png(out / "edge_ref.png", ref_col.astype(f32), slice(0, 12), cols)
    for k, imgs in enumerate(images):
        _png(out / f"edge_{k}.png", imgs[0].astype(f32), slice(0, 12), cols)
    print(f"{view[2]}x{view[3]}, eye {view[0]}, target {view[1]}, reference {ref_path}; "
          f"means over {len(seeds)} seed(s); relMSE split: the light and pixels within "
          f"{a.edge_px} of it / the rest (shares of the mean); 'part lit': the mean of the "
          f"{lit.sum()} pixels the light partly covers (reference {ref_col[lit].mean():.3f})")
    print(f"{'#':>2s} {'image':58s} {'HDR-FLIP':>8s} {'relMSE':>8s} {'edge':>8s} "
          f"{'rest':>8s} {'part lit':>8s}")
    for k, ((name, rm, re, rr, r1), fl) in enumerate(zip(rows, flips, strict=True)):
        print(f"{k:2d} {name:58s} {fl:8.4f} {rm:8.5f} {re:8.5f} {rr:8.5f} {r1:8.3f}")
    print(f"(PNG crops of rows 0-11, columns {cols.start}-{cols.stop - 1}, first seed: "
          f"{out}/edge_#.png)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
