"""Improved Perlin noise (Perlin 2002) as numba functions shared by every evaluator.

The tape interpreters, constant folding and the NumPy path all call these, so a
traced field and the same function run on arrays give the same numbers.  The
permutation is fixed (seeded), so noise is identical in every process.
"""

import numba
import numpy as np

__all__ = ["perlin", "perlin_grad", "noise_array", "noise_grad_array", "NOISE_BOUND",
           "NOISE_LIPSCHITZ"]

_rng = np.random.default_rng(20051125)
_PERM = np.concatenate([_rng.permutation(256)] * 2).astype(np.int64)

# |noise| <= NOISE_BOUND everywhere and |grad noise| <= NOISE_LIPSCHITZ; both
# bounds are conservative (sampled maxima are ~1.0 and ~2.9; see tests).
NOISE_BOUND = 1.1
NOISE_LIPSCHITZ = 4.0


@numba.njit(cache=True, inline="always")
def _fade(t):
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


@numba.njit(cache=True, inline="always")
def _dfade(t):
    return 30.0 * t * t * (t * (t - 2.0) + 1.0)


@numba.njit(cache=True, inline="always")
def _grad(h, x, y, z):
    # the 12 edge directions of the cube (plus 4 repeats), as in Perlin 2002
    h = h & 15
    u = x if h < 8 else y
    v = y if h < 4 else (x if (h == 12 or h == 14) else z)
    return (u if (h & 1) == 0 else -u) + (v if (h & 2) == 0 else -v)


@numba.njit(cache=True, inline="always")
def _gvec(h):
    """The gradient vector used by `_grad`, for the analytic derivative."""
    h = h & 15
    gx = 0.0
    gy = 0.0
    gz = 0.0
    su = 1.0 if (h & 1) == 0 else -1.0
    sv = 1.0 if (h & 2) == 0 else -1.0
    if h < 8:
        gx = su
    else:
        gy = su
    if h < 4:
        gy += sv
    elif h == 12 or h == 14:
        gx += sv
    else:
        gz += sv
    return gx, gy, gz


@numba.njit(cache=True)
def _corners(x, y, z):
    fx = np.floor(x)
    fy = np.floor(y)
    fz = np.floor(z)
    xi = int(fx) & 255
    yi = int(fy) & 255
    zi = int(fz) & 255
    p = _PERM
    a = p[xi] + yi
    aa = p[a] + zi
    ab = p[a + 1] + zi
    b = p[xi + 1] + yi
    ba = p[b] + zi
    bb = p[b + 1] + zi
    return (x - fx, y - fy, z - fz,
            p[aa], p[ba], p[ab], p[bb], p[aa + 1], p[ba + 1], p[ab + 1], p[bb + 1])


@numba.njit(cache=True)
def perlin(x, y, z):
    """Gradient noise in about [-1, 1], zero at integer lattice points."""
    if not (np.isfinite(x) and np.isfinite(y) and np.isfinite(z)):
        return np.nan
    x, y, z, h0, h1, h2, h3, h4, h5, h6, h7 = _corners(x, y, z)
    u = _fade(x)
    v = _fade(y)
    w = _fade(z)
    g0 = _grad(h0, x, y, z)
    g1 = _grad(h1, x - 1, y, z)
    g2 = _grad(h2, x, y - 1, z)
    g3 = _grad(h3, x - 1, y - 1, z)
    g4 = _grad(h4, x, y, z - 1)
    g5 = _grad(h5, x - 1, y, z - 1)
    g6 = _grad(h6, x, y - 1, z - 1)
    g7 = _grad(h7, x - 1, y - 1, z - 1)
    l0 = g0 + u * (g1 - g0)
    l1 = g2 + u * (g3 - g2)
    l2 = g4 + u * (g5 - g4)
    l3 = g6 + u * (g7 - g6)
    m0 = l0 + v * (l1 - l0)
    m1 = l2 + v * (l3 - l2)
    return m0 + w * (m1 - m0)


@numba.njit(cache=True)
def perlin_grad(x, y, z):
    """The exact gradient of `perlin` (trilinear blend of corner gradients)."""
    if not (np.isfinite(x) and np.isfinite(y) and np.isfinite(z)):
        return np.nan, np.nan, np.nan
    x, y, z, h0, h1, h2, h3, h4, h5, h6, h7 = _corners(x, y, z)
    hs = (h0, h1, h2, h3, h4, h5, h6, h7)
    u = _fade(x)
    v = _fade(y)
    w = _fade(z)
    du = _dfade(x)
    dv = _dfade(y)
    dw = _dfade(z)
    gx = 0.0
    gy = 0.0
    gz = 0.0
    for k in range(8):
        ox = float(k & 1)
        oy = float((k >> 1) & 1)
        oz = float((k >> 2) & 1)
        px = x - ox
        py = y - oy
        pz = z - oz
        val = _grad(hs[k], px, py, pz)
        cx, cy, cz = _gvec(hs[k])
        wx = u if ox == 1.0 else 1.0 - u
        wy = v if oy == 1.0 else 1.0 - v
        wz = w if oz == 1.0 else 1.0 - w
        sx = 1.0 if ox == 1.0 else -1.0
        sy = 1.0 if oy == 1.0 else -1.0
        sz = 1.0 if oz == 1.0 else -1.0
        weight = wx * wy * wz
        gx += weight * cx + sx * du * wy * wz * val
        gy += weight * cy + sy * dv * wx * wz * val
        gz += weight * cz + sz * dw * wx * wy * val
    return gx, gy, gz


@numba.njit(cache=True)
def _noise_flat(x, y, z, out):
    for i in range(x.size):
        out[i] = perlin(x[i], y[i], z[i])


@numba.njit(cache=True)
def _noise_grad_flat(x, y, z, axis, out):
    for i in range(x.size):
        g = perlin_grad(x[i], y[i], z[i])
        out[i] = g[axis]


def _prepared(x, y, z):
    x, y, z = np.broadcast_arrays(*(np.asarray(c, dtype=np.float64) for c in (x, y, z)))
    return [np.ascontiguousarray(c).ravel() for c in (x, y, z)], x.shape


def noise_array(x, y, z):
    """`perlin` over broadcast arrays (or scalars)."""
    (fx, fy, fz), shape = _prepared(x, y, z)
    out = np.empty(fx.size)
    _noise_flat(fx, fy, fz, out)
    return out.reshape(shape) if shape else float(out[0])


def noise_grad_array(x, y, z, axis):
    """One component of `perlin_grad` over broadcast arrays (or scalars)."""
    (fx, fy, fz), shape = _prepared(x, y, z)
    out = np.empty(fx.size)
    _noise_grad_flat(fx, fy, fz, axis, out)
    return out.reshape(shape) if shape else float(out[0])
