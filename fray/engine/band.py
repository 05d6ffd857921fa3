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
