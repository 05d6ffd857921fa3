"""numba kernels of adaptive anti-aliasing (`adaptive.refine`): which pixels differ from
a neighbour, and a level's samples folded into the image.

The neighbours are the 4 that share a side, as POV-Ray's +A compares each pixel with the
one to its left and the one above (and refines both). The 8-neighbourhood refined 1.4x the
pixels (screw 640x480 --aa 0.3: 6,722 against 4,781) for no less error (screw 320x240,
MAE against 64 spp: 0.000459 at 1.490 spp against 0.000458 at 1.386; bench/aa_quality.py):
a pixel that only a diagonal neighbour differs from has an edge through its corner,
which covers little of it.
"""

import numba

from .kernels import hits_among

__all__ = ["contrast", "contrast_at", "fold_level"]


@numba.njit(inline="always", cache=True)
def _differs(rgb, p, width, height, thresh):
    """Whether pixel p's clipped colour differs from one of its 4 side neighbours' by
    more than `thresh`, difference = |dR| + |dG| + |dB| (POV-Ray's colour distance)."""
    y = p // width
    x = p - y * width
    for k in range(4):
        xx = x + (1, -1, 0, 0)[k]
        yy = y + (0, 0, 1, -1)[k]
        if xx < 0 or xx >= width or yy < 0 or yy >= height:
            continue
        q = yy * width + xx
        d = 0.0
        for c in range(3):
            u = min(max(rgb[p, c], 0.0), 1.0)
            v = min(max(rgb[q, c], 0.0), 1.0)
            d += abs(u - v)
        if d > thresh:
            return True
    return False


@numba.njit(cache=True, nogil=True)
def contrast(a, b, rgb, width, height, thresh, out):
    """out[p] = whether pixel p (row-major) differs from a side neighbour, p in a..b."""
    for p in range(a, b):
        out[p] = _differs(rgb, p, width, height, thresh)


@numba.njit(cache=True, nogil=True)
def contrast_at(a, b, pixels, rgb, width, height, thresh, out):
    """out[i] = whether pixel pixels[i] differs from a side neighbour, i in a..b: between
    levels only the pixels still refined are asked, not the whole image."""
    for i in range(a, b):
        out[i] = _differs(rgb, pixels[i], width, height, thresh)


@numba.njit(inline="always", cache=True)
def _min_nan(x, y):
    """np.minimum's value: NaN if either is NaN."""
    if x != x or y != y:
        return x + y
    return x if x < y else y


@numba.njit(inline="always", cache=True)
def _max_nan(x, y):
    """np.maximum's value: NaN if either is NaN."""
    if x != x or y != y:
        return x + y
    return x if x > y else y


@numba.njit(cache=True, nogil=True)
def fold_level(pixels, rows, n, rad, obj, beauty, alpha, counts, lo, hi, spread):
    """Fold one level's samples into the image: for each i, pixel pixels[i] (refine's row
    rows[i]) takes its n new samples rad[i n : (i + 1) n] into its mean colour and alpha
    (hits: obj >= 0) and its sample count; lo[rows[i]], hi[rows[i]] widen to the clipped
    colours' range and spread[rows[i]] is its sum over channels.  The same arithmetic in
    the same order as NumPy's per-level arrays did (one pass instead of ~15 array
    operations on fancy-indexed copies: screw 640x480 --aa 0.3, ~1.3 ms per 5,000
    pixels in `_clipped_range` alone)."""
    for i in range(len(pixels)):
        p = pixels[i]
        r = rows[i]
        c = counts[p]
        s0 = i * n
        hits = hits_among(obj, s0, n)
        for ch in range(3):
            s = rad[s0, ch]
            for k in range(1, n):
                s += rad[s0 + k, ch]
            beauty[p, ch] = (beauty[p, ch] * c + s) / (c + n)
            low = _min_nan(_max_nan(rad[s0, ch], 0.0), 1.0)  # np.clip's value
            high = low
            for k in range(1, n):
                v = _min_nan(_max_nan(rad[s0 + k, ch], 0.0), 1.0)
                low = _min_nan(low, v)
                high = _max_nan(high, v)
            lo[r, ch] = _min_nan(lo[r, ch], low)
            hi[r, ch] = _max_nan(hi[r, ch], high)
        alpha[p] = (alpha[p] * c + hits) / (c + n)
        counts[p] = c + n
        spread[r] = (hi[r, 0] - lo[r, 0]) + (hi[r, 1] - lo[r, 1]) + (hi[r, 2] - lo[r, 2])
