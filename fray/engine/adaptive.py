"""Adaptive anti-aliasing: more samples only where the image has edges.

After the first pass (one sample at each pixel centre), `refine` marks the pixels whose
colour differs from one of their 4 side neighbours' by more than a threshold (POV-Ray's
+A colour distance |dR| + |dG| + |dB|, colours clipped to [0, 1]; `adaptive_kernels`)
and renders a stratified 2 x 2 grid of jittered samples in each (level 1). A pixel goes
on to level L + 1 while it still differs from a neighbour or its own samples so far
spread by more than the threshold, up to `depth` levels. Where its samples spread, an
edge crosses it: it gets the finer 2^(L+1) x 2^(L+1) grid (16, 64 ... new samples).
Where they agree and only a neighbour differs (an edge along its border, or a sliver the
grid missed), it gets the previous grid again, with new jitter: as POV-Ray's recursive
method 2 (+AM2) subdivides only where samples differ, this spends the fine grids where
the edge is (screw 320x240, --aa 0.3, MAE against 64 spp: 0.64x the CPU of refining
every such pixel to 4 x 4, error 0.00046 against 0.00040; depth 3 0.57x, 0.00034
against 0.00032: bench/aa_quality.py). A pixel's value is the mean of all its samples.

Which pixels are refined is decided on the whole image between levels, and the random
numbers of level L are keyed by (level seed, pixel, sample), so the result depends on the
seed alone: not on the thread count, nor on how the pixels are banded.
"""

from __future__ import annotations

import numpy as np

from .adaptive_kernels import contrast, contrast_at, fold_level
from .band import Band

__all__ = ["refine", "level_seed"]

SAMPLES_PER_BAND = 65536  # camera rays traced at once, as in the first pass


def level_seed(seed, level):
    """The seed of refinement level `level` (>= 1): distinct per level, so a level's
    samples never repeat another level's, and below 2**63 for the kernels."""
    return (int(seed) * 0x9E3779B97F4A7C15 + level * 0xBF58476D1CE4E5B9) % 2**63


def refine(built, scene, shade, trace, width, height, seed, stats, thresh, depth, beauty,
           alpha):
    """Refine `beauty` (H*W, 3) and `alpha` (H*W,) of the first pass in place; returns
    the per-pixel sample counts (H*W,) int64. `trace(band, shade, grid)` renders a band's
    samples (driver.render_band) and returns (radiance, first hits)."""
    n_pix = width * height
    counts = np.ones(n_pix, dtype=np.int64)
    flag = np.zeros(n_pix, dtype=np.bool_)
    each = built.accelerator.map
    each(lambda a, b: contrast(a, b, beauty, width, height, thresh, flag), n_pix, 1)
    sel = np.flatnonzero(flag)
    lo = np.clip(beauty[sel], 0.0, 1.0)  # the pixel-centre sample's colour
    hi = lo.copy()
    edge = np.ones(len(sel), dtype=np.bool_)  # level 1: every flagged pixel, 2 x 2
    buffers = {}  # the bands' ray arrays, reused (`Band.buffer`)
    for level in range(1, depth + 1):
        if len(sel) == 0:
            break
        lseed = level_seed(seed, level)
        spread = np.empty(len(sel))
        for group, grid in ((np.flatnonzero(edge), 2**level),
                            (np.flatnonzero(~edge), 2**(level - 1))):
            n = grid * grid
            step = max(1, SAMPLES_PER_BAND // n)
            for k0 in range(0, len(group), step):
                rows = group[k0:k0 + step]
                pixels = sel[rows]
                band = Band(built, scene, pixels, n, lseed, stats, buffers=buffers)
                rad, first = trace(band, shade, grid)
                fold_level(pixels, rows, n, rad, first.obj, beauty, alpha, counts, lo, hi,
                           spread)
        if level == depth:
            break
        differs = np.empty(len(sel), dtype=np.bool_)
        contrast_at(0, len(sel), sel, beauty, width, height, thresh, differs)
        edge = spread > thresh
        keep = edge | differs
        sel, lo, hi, edge = sel[keep], lo[keep], hi[keep], edge[keep]
    return counts
