"""Fig. 10's whirl from displacement maps; left float, right 8 bits per step (an image)."""

import math

import numpy as np

import fray.image as fi
from fray.expr import lt

# Section 4 of the paper: a linear gradient in y used as the x displacement and its
# transpose on y rotate an image (x -> x + a y, y -> y - a x, "with some rescaling");
# weighting both by a radial gradient makes the rotation fade out: a whirl. The paper
# then distorted displacement maps by other displacement maps and found that GIMP's
# 8 bits per step soon made the noise unbearable. Here each of `depth` steps composes
# the whirl map with itself (W <- W o W: the map displaced by itself), doubling the
# turn; the right half stores every intermediate map, like GIMP, as an 8-bit image
# over its range, the left half keeps float precision. Same chain, same source.


def picture():
    """The source: a checker tinted by a diagonal gradient under a grid of thin dark
    lines (thin lines show a misplaced pixel best)."""
    tint = fi.linear_gradient((-1, -1), (1, 1), (0.95, 0.45, 0.05), (0.05, 0.25, 0.9))
    grid = fi.add(fi.stripes(0.125, 0.0, duty=0.15), fi.stripes(0.125, 90.0, duty=0.15))
    return fi.where(grid, 0.02, fi.where(fi.checker(0.25), tint, 0.85))


def whirl_map(amount, radius):
    """Fig. 10's first step: the rotation maps (linear gradients) times a radial weight."""
    gx = fi.linear_gradient((-1, 0), (1, 0), -1.0, 1.0, extend="none")  # the value x
    gy = fi.linear_gradient((0, -1), (0, 1), -1.0, 1.0, extend="none")  # the value y
    weight = fi.radial_gradient(radius=radius)  # 1 at the centre, 0 from `radius` on
    return fi.displacement(fi.multiply(gy, weight), fi.multiply(gx, weight, -1.0), amount)


def _range(w, n=129):
    """The largest displacement of warp w over the panel: the amount a GIMP user
    would give the stored map so that its 8 bits span exactly its values."""
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n))
    u, v = w(x, y)
    return float(max(np.abs(u - x).max(), np.abs(v - y).max()))


def chain(depth, amount, radius, bits=None):
    """`depth` self-compositions of the whirl map, each stored in `bits` bits if given."""
    w = whirl_map(amount, radius)
    if bits:
        w = fi.quantize_warp(w, bits, _range(w))
    for _ in range(depth):
        w = fi.compose(w, w)
        if bits:
            w = fi.quantize_warp(w, bits, _range(w))
    return w


def image(depth=6, turn=180.0, radius=0.95, bits=8):
    """Float chain (left) beside the same chain at `bits` bits per step (right).

    `turn` is the whirl's angle at the centre after `depth` doublings, in degrees."""
    amount = math.tan(math.radians(turn) / 2**depth)  # the first step turns atan(a)
    src = picture()
    exact = fi.warp(src, chain(depth, amount, radius))
    coarse = fi.quantize(fi.warp(fi.quantize(src, bits), chain(depth, amount, radius, bits)),
                         bits)
    left, right = fi.translate(exact, -1.0, 0.0), fi.translate(coarse, 1.0, 0.0)
    return fi.where(lambda x, y: lt(x, 0.0), left, right)
