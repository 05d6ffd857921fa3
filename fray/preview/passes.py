"""The progressive passes of a preview: a quarter-size 1-spp image with one shadow ray
per area light first, then the full size at 1 spp, then the final samples; each pass a
plain `fray.render`, cancellable between bands. The browser page, the notebook's
`fray.show` and tev all use these."""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

__all__ = ["Cancelled", "Pass", "plan", "quick", "render_passes", "upscale"]


class Cancelled(Exception):
    """Raised from `fray.render`'s progress callback to stop a render that a newer one
    replaces (render lets every exception but KeyboardInterrupt through)."""


@dataclass(frozen=True)
class Pass:
    """One pass: its size and samples per pixel; `quick`: one shadow ray per area light;
    `final` for the last one."""

    index: int
    count: int
    width: int
    height: int
    spp: int
    final: bool
    quick: bool = False


def plan(width: int, height: int, spp: int) -> list[Pass]:
    """Quarter size at 1 spp (where that is at least 8 pixels across), full size at
    1 spp, then full size at `spp` if more than 1: each pass is quick next to the one
    after it, so the first pixels come early."""
    sizes = []
    if width >= 32 and height >= 8:
        sizes.append((max(1, width // 4), max(1, height // 4), 1, True))
    sizes.append((width, height, 1, False))
    if spp > 1:
        sizes.append((width, height, spp, False))
    n = len(sizes)
    return [Pass(i, n, w, h, s, i == n - 1, q) for i, (w, h, s, q) in enumerate(sizes)]


def quick(scene):
    """`scene` with one shadow ray per area light: an unbiased but noisier estimate of
    the same image. On the showcase (a 16-sample sphere light) shadow rays are ~3/4 of a
    quarter-size pass's time."""
    lights = [dataclasses.replace(li, samples=1) if getattr(li, "samples", 1) > 1 else li
              for li in scene.lights]
    return dataclasses.replace(scene, lights=type(scene.lights)(lights))


def render_passes(scene, width: int, height: int, spp: int = 1, *,
                  cancel: threading.Event | None = None, **render_kw) -> Iterator[tuple]:
    """Yield (Pass, fray.Image) for each pass of `plan`; raise `Cancelled` as soon as a
    band finishes after `cancel` was set. `render_kw` goes to `fray.render` (seed,
    integrator, scene_path, threads)."""
    from ..engine.renderer import render

    progress: Callable[[int, int], None] | None = None
    if cancel is not None:
        def progress(done, total):
            if cancel.is_set():
                raise Cancelled()

    from ..engine.build import build

    built = {}  # quick or not -> (scene, its build): the later passes share one build
    for p in plan(width, height, spp):
        if cancel is not None and cancel.is_set():
            raise Cancelled()
        if p.quick not in built:
            s = quick(scene) if p.quick else scene
            built[p.quick] = (s, build(s, threads=render_kw.get("threads")))
        s, b = built[p.quick]
        yield p, render(s, p.width, p.height, spp=p.spp, progress=progress, built=b,
                        **render_kw)


def upscale(rgb: np.ndarray, width: int, height: int) -> np.ndarray:
    """`rgb` (h, w, c) blown up to (height, width, c) by nearest pixel: a low-resolution
    pass shown at the size of the final image."""
    h, w = rgb.shape[:2]
    if (h, w) == (height, width):
        return rgb
    rows = np.minimum(np.arange(height) * h // height, h - 1)
    cols = np.minimum(np.arange(width) * w // width, w - 1)
    return rgb[rows][:, cols]
