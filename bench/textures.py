"""Texture costs: ns per evaluation on the tape interpreter (noise, fBm(6), wood,
marble, Worley F1, T_Wood7's colour) and the cost of texturing over a plain render.

    .venv/bin/python bench/textures.py [--points N] [--size WxH] [--repeat R]

Evaluations are timed with `eval_points` (numba's threads) on N random points, best of
R after a warm-up; renders are best of R at the given size, 1 spp, same scene with a
constant and a textured material on the sphere and floor.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import fray
from fray.expr import compile_tape
from fray.expr.kernels import eval_points
from fray.geometry.primitives import plane, sphere
from fray.materials.woods import T_Wood7
from fray.textures import color_map, fbm, marble, noise3, wood, worley
from fray.textures.texture import VARIABLES, trace_texture


def _best(fn, repeat):
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def eval_cost(n, repeat):
    rng = np.random.default_rng(1)
    inp = np.zeros((len(VARIABLES), n))
    inp[:3] = rng.uniform(-10, 10, (3, n))
    cases = [("noise", noise3, 1), ("fbm(6)", fbm, 1), ("wood", wood, 1),
             ("marble", marble, 1), ("worley F1", worley, 1),
             ("T_Wood7 colour", T_Wood7.color, 3)]
    for name, tex, ch in cases:
        tape = compile_tape(trace_texture(tex, ch), VARIABLES)
        t = _best(lambda tape=tape: eval_points(tape, inp), repeat)
        print(f"{name:16s} {tape.size:4d} ops  {1e9 * t / n:8.1f} ns/point")


def _scene(textured):
    floor_mat = fray.Material(color=color_map(lambda x, y, z: marble(x, y, z),
                                              [(0.0, (0.8, 0.8, 0.8)),
                                               (1.0, (0.2, 0.2, 0.2))])) if textured \
        else fray.matte((0.5, 0.5, 0.5))
    ball_mat = T_Wood7 if textured else fray.Material(color=(0.5, 0.3, 0.1), specular=0.15,
                                                      shininess=30.0)
    return fray.Scene(camera=fray.look_at((0, 1.5, 4.0), (0, 0.8, 0), fov=45),
                      objects=[fray.obj(plane(size=50.0), floor_mat),
                               fray.obj(sphere((0, 0.9, 0), 0.9, segments=96, rings=48),
                                        ball_mat)],
                      lights=[fray.point_light((3, 5, 4), intensity=30.0)])


def render_cost(w, h, repeat):
    res = {}
    for textured in (False, True):
        scene = _scene(textured)
        res[textured] = _best(lambda scene=scene: fray.render(scene, w, h, spp=1), repeat)
    print(f"render {w}x{h} 1 spp: plain {res[False]:.3f} s, textured {res[True]:.3f} s "
          f"(+{100 * (res[True] / res[False] - 1):.0f}%, "
          f"{1e9 * (res[True] - res[False]) / (w * h):.0f} ns per pixel)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--size", default="320x240")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    eval_cost(args.points, args.repeat)
    w, h = (int(v) for v in args.size.split("x"))
    render_cost(w, h, args.repeat)


if __name__ == "__main__":
    main()
