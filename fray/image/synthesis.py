"""Heeger–Bergen texture synthesis (SIGGRAPH '95) on a Laplacian pyramid.

Start from noise and alternate two projections until the noise has the sample's
statistics: match the histogram of each pyramid band to the sample's band, rebuild the
image, match the image histogram. Colour samples are first decorrelated by PCA (the
paper's colour extension), each principal channel synthesised on its own. The output
may have any size (histograms are matched by quantile, so sizes need not agree);
`tileable=True` runs every filter with "wrap" borders so the output tiles seamlessly.
Deterministic: the noise is numpy's PCG64 stream of `seed`.

The statistic that says "same texture" is `band_distances`: the Kolmogorov–Smirnov
distance (largest gap between the two cumulative histograms, 0..1) of each band, one
per pyramid level and channel, output against sample.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .core import ImageError
from .filters import as_array, binomial_kernel, separable

__all__ = ["laplacian_pyramid", "collapse", "match_histogram", "synthesize",
           "band_distances", "default_levels"]

_BINOMIAL = binomial_kernel(4)  # Burt and Adelson's 1-4-6-4-1 / 16


def _reduce(a, mode):
    return separable(a, _BINOMIAL, mode)[::2, ::2]


def _expand(a, shape, mode):
    up = np.zeros(shape, a.dtype)
    up[::2, ::2] = a
    return separable(up, 2 * _BINOMIAL, mode)  # 2 per axis restores the mean


def laplacian_pyramid(img, levels: int, mode: str = "reflect") -> list[np.ndarray]:
    """`levels` band-pass images, finest first, then the low-pass residual; `collapse`
    inverts it exactly (to rounding) whatever the sizes."""
    g = as_array(img)
    bands = []
    for _ in range(levels):
        small = _reduce(g, mode)
        bands.append(g - _expand(small, g.shape, mode))
        g = small
    return bands + [g]


def collapse(bands: list[np.ndarray], mode: str = "reflect") -> np.ndarray:
    """The image whose `laplacian_pyramid` is `bands`."""
    g = bands[-1]
    for band in reversed(bands[:-1]):
        g = band + _expand(g, band.shape, mode)
    return g


def match_histogram(values, target) -> np.ndarray:
    """`values` remapped, order kept, so that their histogram is `target`'s: the k-th
    smallest of n values becomes target's quantile (k + 1/2) / n. Same sizes: exactly
    target's values, permuted."""
    v = np.asarray(values)
    t = np.sort(np.asarray(target, dtype=v.dtype).ravel())
    order = np.argsort(v, axis=None)  # introsort: deterministic, faster than stable
    n, m = order.size, t.size
    if n == m:
        new = t
    else:
        new = np.interp((np.arange(n) + 0.5) / n, (np.arange(m) + 0.5) / m, t).astype(v.dtype)
    out = np.empty(n, v.dtype)
    out[order] = new
    return out.reshape(v.shape)


def default_levels(*shapes, tileable: bool = False) -> int:
    """Pyramid depth: coarsest band about 8 pixels on the smallest side; tileable outputs
    only as deep as their sides halve evenly (else the wrap breaks at coarse levels)."""
    side = min(min(s[:2]) for s in shapes)
    levels = max(1, int(math.log2(side)) - 3)
    if tileable:
        for s in shapes[-1:]:
            for n in s[:2]:
                levels = min(levels, max(1, (n & -n).bit_length() - 1))
    return levels


def _pca(a):
    """Principal axes of the channels: decorrelated channels, mean and basis to undo it."""
    flat = a.reshape(-1, a.shape[2]).astype(np.float64)
    mean = flat.mean(axis=0)
    _, basis = np.linalg.eigh(np.cov(flat - mean, rowvar=False))
    return ((flat - mean) @ basis).reshape(a.shape).astype(a.dtype), mean, basis


def _synth_channel(sample, shape, rng, iterations, levels, mode, step):
    target = laplacian_pyramid(sample, levels, mode)
    out = match_histogram(rng.standard_normal(shape).astype(sample.dtype), sample)
    for _ in range(iterations):
        bands = laplacian_pyramid(out, levels, mode)
        out = collapse([match_histogram(b, t) for b, t in zip(bands, target, strict=True)],
                       mode)
        out = match_histogram(out, sample)
        step()
    return out


def synthesize(sample, width: int, height: int, seed: int = 0, iterations: int = 5,
               levels: int | None = None, tileable: bool = False,
               progress: Callable[[int, int], None] | None = None) -> np.ndarray:
    """A width x height texture with the sample's band histograms, (H, W) or (H, W, C)
    like the sample. `progress(done, total)` is called after each channel iteration."""
    a = as_array(sample)
    if int(width) != width or int(height) != height or width < 1 or height < 1:
        raise ImageError(f"synthesis size must be whole numbers >= 1, got {width}x{height}")
    if int(iterations) != iterations or iterations < 1:
        raise ImageError(f"iterations must be a whole number >= 1, got {iterations}")
    if min(a.shape[:2]) < 8:
        raise ImageError(f"a texture sample needs at least 8x8 pixels, got {a.shape[:2]}")
    shape = (int(height), int(width))
    mode = "wrap" if tileable else "reflect"
    levels = default_levels(a.shape, shape, tileable=tileable) if levels is None else levels
    if int(levels) != levels or levels < 1:
        raise ImageError(f"pyramid levels must be a whole number >= 1, got {levels}")
    rng = np.random.default_rng(seed)
    grey = a.ndim == 2
    chans, mean, basis = (a[..., None], None, None) if grey else _pca(a)
    total, done = iterations * chans.shape[2], [0]

    def step():
        done[0] += 1
        if progress is not None:
            progress(done[0], total)

    out = np.stack([_synth_channel(np.ascontiguousarray(chans[..., c]), shape, rng,
                                   iterations, int(levels), mode, step)
                    for c in range(chans.shape[2])], axis=-1)
    if grey:
        return out[..., 0]
    return (out.astype(np.float64) @ basis.T + mean).astype(a.dtype)


def _ks(a, b) -> float:
    """Kolmogorov–Smirnov distance of two samples' value distributions."""
    a, b = np.sort(a.ravel()), np.sort(b.ravel())
    grid = np.concatenate([a, b])
    return float(np.max(np.abs(np.searchsorted(a, grid, side="right") / a.size
                               - np.searchsorted(b, grid, side="right") / b.size)))


def band_distances(output, sample, levels: int, mode: str = "reflect") -> list[float]:
    """KS distance of every band (finest first, residual last; channels in turn, in the
    sample's PCA axes for colour) of `output` against `sample`."""
    o, s = as_array(output), as_array(sample)
    if s.ndim == 3:
        _, mean, basis = _pca(s)
        s = ((s.reshape(-1, s.shape[2]) - mean) @ basis).reshape(s.shape)
        o = ((o.reshape(-1, o.shape[2]) - mean) @ basis).reshape(o.shape)
    else:
        o, s = o[..., None], s[..., None]
    return [_ks(bo, bs) for c in range(s.shape[2])
            for bo, bs in zip(laplacian_pyramid(o[..., c], levels, mode),
                              laplacian_pyramid(s[..., c], levels, mode), strict=True)]
