"""`Band`: one band of image rows as the driver hands it to an integrator, with the two
ways of running a nogil kernel over its rays."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .build import BuiltScene
from .implicit import TraceStats

__all__ = ["Band"]


@dataclass(frozen=True)
class Band:
    """The samples of a band: sample i belongs to image pixel ``pixels[i // spp]``
    (row-major index), and is sample ``i % spp`` of it. Random numbers are keyed by that
    pixel and sample, never by i, so an image does not depend on how it is banded."""

    built: BuiltScene
    scene: object  # the fray.Scene (max_depth, ambient, background, camera)
    pixels: np.ndarray  # int64
    spp: int
    seed: int
    stats: TraceStats  # counters of the implicit tracer, summed over the render
    # per-sample AOVs (name -> (n_samples, 3)) an integrator computes itself; the driver
    # averages them into pixels in place of its first-hit ones of that name
    aovs: dict = field(default_factory=dict)
    # arrays the bands of one render reuse (`buffer`); the driver passes one dict to all
    buffers: dict = field(default_factory=dict)

    def buffer(self, name: str, shape: tuple, dtype=np.float64) -> np.ndarray:
        """An uninitialised array of `shape` under `name`, reused by the next band of
        the same render: the first rows of one kept buffer (a C-contiguous view, so
        the kernels see one type). A render's first bands had each faulted in ~13 MB
        of fresh pages (27k page faults in a process's first 640x480 x 4 spp render,
        11k in the next). Only for arrays the band is done with when it ends."""
        buf = self.buffers.get(name)
        if buf is None or buf.shape[0] < shape[0] or buf.shape[1:] != tuple(shape[1:]) \
                or buf.dtype != dtype:
            buf = self.buffers[name] = np.empty(shape, dtype)
        return buf[:shape[0]]

    @property
    def n_samples(self) -> int:
        return len(self.pixels) * self.spp

    def each(self, kernel, n, *args):
        """kernel(a, b, *args) over chunks of range(n) on the accelerator's threads: for
        the kernels that write each item's own outputs. Several chunks per thread, taken
        by whichever thread is free, so that a thread the OS preempts or one slowed by
        costlier items (paths that hit glass) does not stall the pass."""
        self.built.accelerator.map(lambda a, b: kernel(a, b, *args), n)

    def in_order(self, kernel, n, *args):
        """kernel(0, n, *args) in one call: for sums where items may share a target."""
        kernel(0, n, *args)
