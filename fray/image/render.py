"""Evaluate a functional image over a pixel grid with supersampling, into a fray.Image.

Two evaluators, same samples (stratified jitter from the counter-based RNG):
- "numpy" calls the function on NumPy arrays of sample positions, a tile of
  rows at a time; any Python works, rasters included (bilinear numba kernel).
- "tape" traces the function once to fray's expression DAG and runs the tape point
  interpreter in a parallel numba kernel; no rasters (the tape has no lookup op).
"auto" (the default) takes the tape, 3-4x faster on the whirl chain (bench/images.py),
and falls back to NumPy where the function cannot be traced (a raster, Python `if`).
"""

from __future__ import annotations

import math
import time
import traceback
from pathlib import Path

import numpy as np

from ..engine.image import Image
from ..expr.node import Expr
from ..expr.tape import compile_tape
from ..expr.trace import X, Y, describe
from ..expr.vec import Vec
from .core import ImageError, ImageFn
from .kernels import sample_positions, tape_image
from .raster import default_window

__all__ = ["BACKENDS", "render_image", "strata"]

BACKENDS = ("auto", "tape", "numpy")
_TILE_SAMPLES = 1 << 15  # samples per NumPy call: temporaries stay in cache (1.5x vs 2^18)


def strata(spp: int) -> tuple[int, int]:
    """(nx, ny) with nx * ny == spp and nx <= ny as close to square as spp allows."""
    nx = max(1, math.isqrt(spp))
    while spp % nx:
        nx -= 1
    return nx, spp // nx


def _origin(exc: BaseException, fn) -> str:
    """Where an image function failed: the innermost frame outside fray's own code."""
    pkg = str(Path(__file__).resolve().parents[1])
    frames = traceback.extract_tb(exc.__traceback__)
    user = [f for f in frames if not str(Path(f.filename).resolve()).startswith(pkg)]
    f = (user or frames or [None])[-1]
    return f"{f.filename}:{f.lineno}" if f is not None else describe(fn)


def _call(fn, x, y):
    try:
        return fn(x, y)
    except ImageError:
        raise
    except Exception as e:
        raise ImageError(f"{_origin(e, fn)}: error in the image function: "
                         f"{type(e).__name__}: {e}") from None


def _wrong_channels(fn, n):
    return ImageError(f"{describe(fn)} returned {n} channels, expected 1 (grey) or 3 (RGB)")


def _components(v, fn) -> list:
    """The channels of an image function's value: 1 (grey) or 3 (RGB)."""
    if isinstance(v, Vec | tuple | list) or (isinstance(v, np.ndarray) and v.ndim == 2):
        comps = list(v)  # a (k, n) array: k channels
        if len(comps) != 3:
            raise _wrong_channels(fn, len(comps))
        return comps
    return [v]


def _eval_numpy(fn, width, height, nx, ny, seed, jitter, win):
    x0, y0, x1, y1 = win
    dx, dy = (x1 - x0) / width, (y1 - y0) / height
    spp = nx * ny
    rows = max(1, _TILE_SAMPLES // (width * spp))
    out = None
    for r0 in range(0, height, rows):
        nr = min(rows, height - r0)
        n = nr * width * spp
        xs, ys = np.empty(n), np.empty(n)
        sample_positions(r0, nr, width, nx, ny, seed, jitter, x0, y1, dx, dy, xs, ys)
        comps = _components(_call(fn, xs, ys), fn)
        try:
            vals = np.stack([np.broadcast_to(np.asarray(c, dtype=np.float64), (n,))
                             for c in comps], axis=-1)
        except (ValueError, TypeError) as e:
            raise ImageError(f"{describe(fn)} returned values of the wrong shape: {e}") \
                from None
        if out is None:
            out = np.empty((height, width, vals.shape[1]), dtype=np.float32)
        out[r0:r0 + nr] = vals.reshape(nr, width, spp, -1).mean(axis=2)
    return out


def _trace(fn):
    """The tape of fn over (x, y), or None where fn is not traceable (rasters, `if`)."""
    try:
        v = fn(X, Y)
    except Exception:  # rasters, `if` on a value; a real bug the NumPy evaluator reports
        return None
    comps = _components(v, fn)
    if not any(isinstance(c, Expr) for c in comps):
        comps = [float(np.asarray(c)) for c in comps]
    return compile_tape(comps, variables=("x", "y"))


def _eval_tape(tape, width, height, nx, ny, seed, jitter, win):
    x0, y0, x1, y1 = win
    out = np.empty((height, width, len(tape.outs)))
    tape_image(tape.code, tape.consts, tape.nregs, tape.outs, height, width, nx, ny, seed,
               jitter, x0, y1, (x1 - x0) / width, (y1 - y0) / height, out)
    return out.astype(np.float32)


def render_image(fn: ImageFn, width: int, height: int, spp: int = 1, seed: int = 0,
                 window=None, backend: str = "auto", jitter: bool | None = None,
                 metadata: dict | None = None) -> Image:
    """The image `fn` over `window` (x0, y0, x1, y1; default y in [-1, 1], square
    pixels) as a width x height fray.Image, each pixel the mean of `spp` stratified
    samples. `jitter` (default: spp > 1) places them randomly in their strata, the same
    for the same seed; without it they sit at the strata centres (spp=1: pixel centres).
    Grey images fill the three channels."""
    if backend not in BACKENDS:
        raise ImageError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if width <= 0 or height <= 0 or spp <= 0:
        raise ImageError(f"width, height and spp must be positive, got {width}, {height}, "
                         f"{spp}")
    if not callable(fn):
        raise ImageError(f"an image is a function (x, y) -> colour, got {type(fn).__name__}")
    win = default_window(width, height) if window is None else tuple(map(float, window))
    jitter = spp > 1 if jitter is None else bool(jitter)
    nx, ny = strata(spp)
    seed64 = int(seed) & 0xFFFFFFFFFFFFFFFF
    t0 = time.perf_counter()
    tape = None if backend == "numpy" else _trace(fn)
    if tape is None and backend == "tape":
        _call(fn, X, Y)  # raises the reason as an ImageError
        raise ImageError(f"{describe(fn)} cannot be traced for the tape evaluator")
    if tape is None:
        backend = "numpy"
        pixels = _eval_numpy(fn, width, height, nx, ny, seed64, jitter, win)
    else:
        backend = "tape"
        pixels = _eval_tape(tape, width, height, nx, ny, seed64, jitter, win)
    elapsed = time.perf_counter() - t0
    beauty = np.repeat(pixels, 3, axis=2) if pixels.shape[2] == 1 else pixels
    meta = {"spp": spp, "seed": seed, "render_time": elapsed, "image_backend": backend,
            "window": " ".join(repr(v) for v in win), "image_channels": pixels.shape[2],
            **(metadata or {})}
    return Image(beauty, metadata=meta)
