"""Megapixels per second of fray.image's raster processing at 1024 x 1024, beside
scipy.ndimage / scikit-image on the same float32 inputs.

    .venv/bin/python bench/imageproc.py [--size 1024] [--repeat 3]

Gaussian sigma=3 and median 5x5 on RGB, linear sRGB -> CIE Lab on RGB, and one
Heeger–Bergen iteration on a grey 1024^2 output from a 256^2 sample (pyramid analysis,
per-band histogram matching, collapse, image histogram matching). scikit-image has no
Heeger–Bergen; its reference is the same iteration with skimage.exposure.match_histograms
doing the histogram steps. Best of --repeat runs, in CPU time of this process (all of
these run on one thread; on a shared, loaded machine wall time says more about the load).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy import ndimage
from skimage import color, data, exposure, filters

from fray.image import convert, gaussian, laplacian_pyramid, median
from fray.image.synthesis import collapse, match_histogram


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return min(times)


def hb_iteration(noise, sample, target, levels, matcher):
    bands = laplacian_pyramid(noise, levels)
    out = collapse([matcher(b, t) for b, t in zip(bands, target, strict=True)])
    return matcher(out, sample)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    n = args.size
    grey = np.tile(data.gravel().astype(np.float32) / 255, (n // 512 + 1,) * 2)[:n, :n]
    rgb = np.stack([grey, np.roll(grey, 100, 0) ** 2, 0.5 * np.roll(grey, 50, 1)], axis=-1)
    sample = grey[:256, :256].copy()
    levels = 5
    target = laplacian_pyramid(sample, levels)
    noise = np.random.default_rng(0).standard_normal((n, n)).astype(np.float32)
    encoded = convert(rgb, "linear", "srgb")
    cases = [
        ("Gaussian sigma=3 (RGB)",
         lambda: gaussian(rgb, 3.0),
         "scipy.ndimage.gaussian_filter", lambda: ndimage.gaussian_filter(rgb, (3, 3, 0)),
         "skimage.filters.gaussian", lambda: filters.gaussian(rgb, 3, channel_axis=-1)),
        ("median 5x5 (RGB)",
         lambda: median(rgb, 5),
         "skimage.filters.median", lambda: np.stack(
             [filters.median(rgb[..., c], np.ones((5, 5), bool)) for c in range(3)], -1),
         None, None),
        ("linear sRGB -> Lab",
         lambda: convert(rgb, "linear", "lab"),
         "skimage.color.rgb2lab (sRGB in)", lambda: color.rgb2lab(encoded),
         None, None),
        ("Heeger-Bergen iteration (grey)",
         lambda: hb_iteration(noise, sample, target, levels, match_histogram),
         "same, skimage match_histograms",
         lambda: hb_iteration(noise, sample, target, levels, exposure.match_histograms),
         None, None),
    ]
    mpx = n * n / 1e6
    print(f"{n}x{n}, best of {args.repeat}; Mpixel per CPU second (higher is better)")
    for name, ours, *refs in cases:
        line = f"{name:32s} fray {mpx / best(ours, args.repeat):7.1f}"
        for label, fn in zip(refs[::2], refs[1::2], strict=True):
            if fn is not None:
                line += f" | {label} {mpx / best(fn, args.repeat):7.1f}"
        print(line)


if __name__ == "__main__":
    main()
