"""What runs on a worker: one frame or one tile of a scene module named by its path.

A task gets a `Job` (the scene file's path and content hash, its parameters and the
render settings: a few hundred bytes) and imports the scene itself. Functions of a
module loaded by path cannot be unpickled on a worker, and an Embree scene cannot be
pickled at all, so neither ever travels. Each worker process keeps the last few scenes
it made and built, keyed by content hash, parameters and time, so the tiles of a still
import, run and build the scene (BVH, Embree) once per worker. Tasks are pure: the same
job and key give the same pixels (random numbers are keyed by pixel), so a retry or a
recomputation after a lost worker is harmless, and a frame is written atomically, so
readers never see half of one.
"""

from __future__ import annotations

import ast
import hashlib
import json
import time
from collections import OrderedDict
from dataclasses import dataclass, field, replace
from pathlib import Path

__all__ = ["Job", "make_job", "frame_key", "tile_key", "render_tile", "render_frame"]

_KEEP = 4  # scenes a worker keeps: a still's, plus a few frames' during retries
_scenes: OrderedDict = OrderedDict()  # per worker process: cache key -> fray.Scene


@dataclass(frozen=True)
class Job:
    """Everything a task needs besides its frame or tile: small, picklable, hashable."""

    path: str  # absolute: every worker must see the file there (a shared folder)
    digest: str  # sha256 of the file's bytes, checked on the worker
    params: str  # repr of the sorted --set items: hashable, and literals round-trip
    width: int
    height: int
    spp: int = 1
    seed: int = 0
    integrator: str | None = None  # None: the scene's own
    sampler: str | None = None  # None: the scene's own
    aa: float | None = None
    aa_depth: int = 2
    half: bool = False
    denoise: bool = False  # frames only: a still's tiles are denoised once assembled
    fps: float = 24.0
    threads: int | None = 1  # a worker's thread is one core; None: all (not in pixels)
    token: str = field(default="", compare=False)  # short hash of all the above

    def __post_init__(self):
        if not self.token:
            text = json.dumps([self.digest, self.params, self.width, self.height, self.spp,
                               self.seed, self.integrator, self.aa, self.aa_depth, self.half,
                               self.fps, self.denoise, self.sampler])
            object.__setattr__(self, "token", hashlib.sha256(text.encode()).hexdigest()[:8])


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def make_job(path, params=None, **settings) -> Job:
    """The `Job` of the scene file at `path` with `params` (its --set values)."""
    path = Path(path).resolve()
    return Job(str(path), _digest(path), repr(tuple(sorted((params or {}).items()))),
               **settings)


def frame_key(job: Job, frame: int) -> str:
    """The task key of a frame: `frame-0012-<job token>`, the same on every run of the
    job (so a resubmission finds the scheduler's copy) and distinct between jobs."""
    return f"frame-{frame:04d}-{job.token}"


def tile_key(job: Job, row: int, col: int) -> str:
    """The task key of the tile in tile row `row`, column `col`: `tile-0003-0004-<token>`."""
    return f"tile-{row:04d}-{col:04d}-{job.token}"


def _scene(job: Job, t=None, frame=None):
    """[fray.Scene, its BuiltScene or None] of the job at (t, frame), made once per
    worker and kept (the build is made by the first render)."""
    from ..scene.loader import SceneError, load_scene

    path = Path(job.path)
    try:
        digest = _digest(path)
    except OSError as e:
        raise SceneError(f"{path}: cannot read the scene file on this worker "
                         f"({e.strerror or e}); workers need the same shared folder") from None
    if digest != job.digest:
        raise SceneError(f"{path}: the scene file on this worker differs from the client's "
                         "(edited meanwhile, or not a shared folder)")
    key = (job.digest, job.params, job.sampler, t, frame)
    if key in _scenes:
        _scenes.move_to_end(key)
        return _scenes[key]
    scene, _ = load_scene(str(path), dict(ast.literal_eval(job.params)), t=t, frame=frame)
    if job.sampler:  # --sampler, as `fray render` applies it
        scene = replace(scene, sampler=job.sampler)
    kept = _scenes[key] = [scene, None]
    while len(_scenes) > _KEEP:
        _scenes.popitem(last=False)
    return kept


def _render(job: Job, t=None, frame=None, region=None):
    """Render the job's scene (built once per worker, so a still's tiles share the
    BVH and Embree build), or raise the scene's error as one SceneError line naming its
    file:line."""
    import fray

    from ..engine.build import build
    from ..scene.loader import SceneError, where

    start = time.perf_counter()
    kept = _scene(job, t, frame)
    made = time.perf_counter() - start
    try:
        if kept[1] is None:
            kept[1] = build(kept[0], threads=job.threads)
        built = kept[1]
        counted = getattr(built.texturing, "nan_hits", 0)  # by earlier tiles
        img = fray.render(kept[0], job.width, job.height, spp=job.spp, seed=job.seed,
                          threads=job.threads, scene_path=job.path, integrator=job.integrator,
                          aa=job.aa, aa_depth=job.aa_depth, region=region, built=built)
    except fray.RenderInterrupted:  # Ctrl-C in a render here: the frame is not kept
        raise KeyboardInterrupt from None
    except Exception as e:  # raised by the scene's code (a field) or about its content
        raise SceneError(f"{where(e, Path(job.path))}: {type(e).__name__}: {e}") from None
    img.metadata["scene_time"] = round(made, 4)
    img.metadata["texture_nan_hits"] -= counted
    return img


def render_tile(job: Job, region):
    """The `fray.Image` of the still's tile `region` (x0, y0, x1, y1); the client
    assembles the tiles (`assembly.Mosaic`)."""
    return _render(job, region=tuple(region))


def render_frame(job: Job, frame: int, out: str) -> dict:
    """Render frame `frame` (t = frame / fps) and write it to `out` atomically; returns
    a small summary (the pixels stay on the shared disk, not in the scheduler)."""
    t = frame / job.fps
    img = _render(job, t=t, frame=frame)
    if job.denoise:
        from ..engine.denoise import denoise_image

        img = denoise_image(img)
    img.metadata.update(frame=frame, t=t)
    img.save(out, half=job.half, preview=False)
    st = img.stats
    return {"frame": frame, "path": out, "render_time": img.metadata["render_time"],
            "scene_time": img.metadata["scene_time"], "step_limit": st.step_limit,
            "nan_rays": st.nan_rays}
