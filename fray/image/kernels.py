"""numba kernels of functional images: stratified sample positions, bilinear raster
lookup, and a whole-image driver for the tape interpreter.

Sample positions come from the counter-based RNG (seed, pixel, sample, dim), so an image
is bit-identical for any tile size or thread count.
"""

import math

import numba
import numpy as np

from ..engine.rng import uniform
from ..expr.kernels import CHUNK, run_points

__all__ = ["BORDER_MODES", "sample_positions", "bilinear", "tape_image"]

# border modes of a raster lookup outside its pixels (codes frozen into the kernel)
BORDER_MODES = {"clamp": 0, "wrap": 1, "mirror": 2, "constant": 3}


@numba.njit(cache=True, inline="always")
def _position(row, col, s, width, nx, ny, seed, jitter, x0, y1, dx, dy):
    """(x, y) of sample `s` of pixel (row, col): stratum (s % nx, s // nx), jittered."""
    sx = s % nx
    sy = s // nx
    if jitter:
        pix = row * width + col
        u = (sx + uniform(seed, pix, s, 0)) / nx
        v = (sy + uniform(seed, pix, s, 1)) / ny
    else:
        u = (sx + 0.5) / nx
        v = (sy + 0.5) / ny
    return x0 + (col + u) * dx, y1 - (row + v) * dy


@numba.njit(cache=True, parallel=True)
def sample_positions(row0, nrows, width, nx, ny, seed, jitter, x0, y1, dx, dy, xs, ys):
    """Fill xs, ys (nrows * width * nx * ny) with the sample positions of rows row0.., in
    pixel-major order (all samples of a pixel are adjacent)."""
    spp = nx * ny
    for r in numba.prange(nrows):
        row = row0 + r
        for col in range(width):
            base = (r * width + col) * spp
            for s in range(spp):
                x, y = _position(row, col, s, width, nx, ny, seed, jitter, x0, y1, dx, dy)
                xs[base + s] = x
                ys[base + s] = y


@numba.njit(cache=True, inline="always")
def _index(i, n, mode):
    """Pixel index i brought inside [0, n) by the border mode; -1 means 'outside'."""
    if 0 <= i < n:
        return i
    if mode == 0:
        return 0 if i < 0 else n - 1
    if mode == 1:
        return i % n
    if mode == 2:
        p = i % (2 * n)
        return p if p < n else 2 * n - 1 - p
    return -1


@numba.njit(cache=True, parallel=True, error_model="numpy")
def bilinear(data, px, py, mode, border, out):
    """Bilinear lookup of `data` (H, W, C) at continuous pixel coordinates (px, py): pixel
    (i, j) covers [j, j+1) x [i, i+1), so its centre (j + 0.5, i + 0.5) returns it exactly.
    Writes out (n, C); NaN coordinates give NaN."""
    h, w, nc = data.shape
    for k in numba.prange(px.shape[0]):
        fx = px[k] - 0.5
        fy = py[k] - 0.5
        if not (math.isfinite(fx) and math.isfinite(fy)):
            for c in range(nc):
                out[k, c] = np.nan
            continue
        jf = math.floor(fx)
        i_f = math.floor(fy)
        tx = fx - jf
        ty = fy - i_f
        j0 = _index(int(jf), w, mode)
        j1 = _index(int(jf) + 1, w, mode)
        i0 = _index(int(i_f), h, mode)
        i1 = _index(int(i_f) + 1, h, mode)
        for c in range(nc):
            b = border[c]
            v00 = data[i0, j0, c] if i0 >= 0 and j0 >= 0 else b
            v01 = data[i0, j1, c] if i0 >= 0 and j1 >= 0 else b
            v10 = data[i1, j0, c] if i1 >= 0 and j0 >= 0 else b
            v11 = data[i1, j1, c] if i1 >= 0 and j1 >= 0 else b
            top = v00 + (v01 - v00) * tx
            bottom = v10 + (v11 - v10) * tx
            out[k, c] = top + (bottom - top) * ty


@numba.njit(cache=True, parallel=True, error_model="numpy")
def tape_image(code, consts, nregs, outs, height, width, nx, ny, seed, jitter,
               x0, y1, dx, dy, out):
    """The mean over each pixel's samples of a tape over (x, y), written to out (H, W, k):
    rows in parallel, CHUNK samples per interpreter pass."""
    spp = nx * ny
    nout = outs.shape[0]
    total = width * spp
    for row in numba.prange(height):
        regs = np.empty((nregs, CHUNK))
        buf = np.empty((2, CHUNK))
        acc = np.zeros((width, nout))
        for s0 in range(0, total, CHUNK):
            n = min(CHUNK, total - s0)
            for k in range(n):
                t = s0 + k
                x, y = _position(row, t // spp, t % spp, width, nx, ny, seed, jitter,
                                 x0, y1, dx, dy)
                buf[0, k] = x
                buf[1, k] = y
            run_points(code, consts, regs, buf, n)
            for k in range(n):
                col = (s0 + k) // spp
                for j in range(nout):
                    acc[col, j] += regs[outs[j], k]
        for col in range(width):
            for j in range(nout):
                out[row, col, j] = acc[col, j] / spp
