"""numba kernels of adaptive anti-aliasing (`adaptive.refine`): which pixels differ from
a neighbour.

The neighbours are the 4 that share a side, as POV-Ray's +A compares each pixel with the
one to its left and the one above (and refines both). The 8-neighbourhood refined 1.4x the
pixels (screw 640x480 --aa 0.3: 6,722 against 4,781) for no less error (screw 320x240,
MAE against 64 spp: 0.000459 at 1.490 spp against 0.000458 at 1.386; bench/aa_quality.py):
a pixel that only a diagonal neighbour differs from has an edge through its corner,
which covers little of it.
"""

import numba

__all__ = ["contrast", "contrast_at"]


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
