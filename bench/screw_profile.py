"""Where the screw's render time goes (issue 10): CPU per phase of one 640x480 render.

`--scene SPEC` profiles another scene (a name or a scene file, as `fray render` takes).

Wraps, from Python, the march calls (by kind: closest-hit from outside the box, any-hit
from outside, rays starting inside), `closest_hit`, `shadow_transmittance`, the surface
normals and spawn offsets, and reports per-render CPU medians (process time: both
threads) over --runs renders in one warm process, per call and per ray.
`--save FILE` keeps the last render's march inputs (npz) for replays.
"""

import argparse
import statistics
import time
from collections import defaultdict

import numpy as np

from fray.engine import implicit, renderer
from fray.engine.integrators import whitted
from fray.scene.loader import load_scene

T = defaultdict(float)  # phase -> CPU s in the current render
N = defaultdict(int)  # phase -> rays (or calls) in the current render
SAVED = []
SAVE = [False]  # keep this render's march calls
RAYS = set()  # phases counted in rays, not calls


def _timed(name, fn, count=None):
    def wrapper(*a, **k):
        t = time.process_time()
        r = fn(*a, **k)
        T[name] += time.process_time() - t
        N[name] += count(a, k) if count else 1
        return r
    if count:
        RAYS.add(name)
    return wrapper


def _march_kind(a):
    refine, first = a[8], a[11] if len(a) > 11 else np.inf
    if np.isfinite(first):
        return "march inside-box start (mvf)"
    return "march camera closest-hit" if refine else "march shadow any-hit"


def _march(fn):
    def wrapper(*a, **k):
        name = _march_kind(a)
        t = time.process_time()
        r = fn(*a, **k)
        T[name] += time.process_time() - t
        N[name] += len(a[3])
        RAYS.add(name)
        if SAVE[0]:
            SAVED.append((name, a, r))
        return r
    return wrapper


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--size", type=int, nargs=2, default=(640, 480))
    ap.add_argument("--save", help="npz of the last render's march calls")
    ap.add_argument("--scene", default="screw", help="scene name or file (default: screw)")
    args = ap.parse_args()
    implicit.march = _march(implicit.march)
    S = implicit.ImplicitSurface
    S.intersect = _timed("intersect (all, incl. march)", S.intersect)
    S.normals = _timed("surface normals (grad tape)", S.normals)
    S.spawn_offsets = _timed("spawn offsets (value tape)", S.spawn_offsets)
    renderer.closest_hit = _timed("closest_hit (camera)", renderer.closest_hit)
    whitted.closest_hit = _timed("closest_hit (secondary)", whitted.closest_hit)
    whitted.shadow_transmittance = _timed(
        "shadow_transmittance", whitted.shadow_transmittance,
        lambda a, k: int(np.count_nonzero(np.asarray(a[3]) > 0)))
    scene = load_scene(args.scene)[0]
    w, h = args.size
    renderer.render(scene, 64, 48)
    renderer.render(scene, w, h)
    rows = defaultdict(list)
    nrays = {}
    for i in range(args.runs):
        T.clear()
        N.clear()
        SAVE[0] = bool(args.save) and i == args.runs - 1
        t = time.process_time()
        renderer.render(scene, w, h)
        T["render total"] = time.process_time() - t
        for k, v in T.items():
            rows[k].append(v)
        nrays = dict(N)
    med = {k: statistics.median(v) for k, v in rows.items()}
    tot = med["render total"]
    print(f"{args.scene} {w}x{h}, median CPU s of {args.runs} renders (process time, both threads)")
    for k in sorted(med, key=lambda k: -med[k]):
        n = nrays.get(k, 0)
        per = (f"  {1e6 * med[k] / n:6.2f} us/ray ({n} rays)" if k in RAYS
               else f"  ({n} calls)" if n else "")
        print(f"  {k:34s} {med[k]:.3f}  {med[k] / tot:5.1%}{per}")
    if args.save:
        out = {}
        for j, (name, a, r) in enumerate(SAVED):
            out[f"{j}_kind"] = np.array(name)
            for q, x in zip(("origins", "dirs", "t0", "t1"), a[3:7], strict=True):
                out[f"{j}_{q}"] = x
            # (use_mvf, eps, refine, max_steps, guess, first, monotone): march's order
            out[f"{j}_args"] = np.array([float(a[2]), a[7], a[8], a[9], a[10],
                                         float(a[11] if len(a) > 11 else np.inf),
                                         float(a[12] if len(a) > 12 else 0.0)])
            out[f"{j}_t"] = r[0]
            out[f"{j}_status"] = r[1]
        np.savez(args.save, **out)


if __name__ == "__main__":
    main()
