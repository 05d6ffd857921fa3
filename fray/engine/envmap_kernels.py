"""numba kernels of the environment map: direction <-> lat-long pixel, radiance lookup,
and importance sampling from its piecewise-constant 2D distribution (`envmap.tables`).

`env` is the tuple envmap.EnvTables: (rgb (H, W, 3) radiance with the strength in,
pdf (H, W) density in (u, v) per pixel, marginal cdf (H + 1) of the rows, conditional
cdf (H, W + 1) of the columns in each row, (cos, sin) of the rotation). The lookup is
nearest-pixel, so the sampled density is proportional to the radiance it is used for.
"""

import math

import numba

__all__ = ["env_radiance", "env_pdf", "env_sample", "add_env"]


@numba.njit(cache=True, inline="always")
def _uv(env, d):
    """(u, v, sin theta) of unit direction d in the map's frame."""
    c, s = env[4][0], env[4][1]
    x = c * d[0] - s * d[2]
    z = s * d[0] + c * d[2]
    y = min(1.0, max(-1.0, d[1]))
    u = 0.5 + math.atan2(x, -z) / (2.0 * math.pi)
    theta = math.acos(y)
    return u, theta / math.pi, math.sin(theta)


@numba.njit(cache=True, inline="always")
def _pixel(env, u, v):
    h, w = env[1].shape
    col = min(max(int(u * w), 0), w - 1)
    row = min(max(int(v * h), 0), h - 1)
    return row, col


@numba.njit(cache=True)
def env_radiance(env, d):
    """Radiance (r, g, b) the map sends along -d (seen looking in direction d)."""
    u, v, _ = _uv(env, d)
    row, col = _pixel(env, u, v)
    rgb = env[0]
    return rgb[row, col, 0], rgb[row, col, 1], rgb[row, col, 2]


@numba.njit(cache=True)
def env_pdf(env, d):
    """Solid-angle density with which `env_sample` draws direction d."""
    u, v, sin_t = _uv(env, d)
    if sin_t <= 0.0:
        return 0.0
    row, col = _pixel(env, u, v)
    return env[1][row, col] / (2.0 * math.pi * math.pi * sin_t)


@numba.njit(cache=True, inline="always")
def _find(cdf, lo, hi, x):
    """The k in lo..hi-1 with cdf[k] <= x < cdf[k + 1] (binary search; cdf[lo] = 0)."""
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if cdf[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@numba.njit(cache=True)
def env_sample(env, u1, u2):
    """A direction drawn from the map's distribution: (direction, solid-angle pdf); pdf 0
    where the draw lands on a pole."""
    marg, cond = env[2], env[3]
    h, w = env[1].shape
    row = _find(marg, 0, h, u1)
    fv = (u1 - marg[row]) / max(marg[row + 1] - marg[row], 1e-300)
    crow = cond[row]
    col = _find(crow, 0, w, u2)
    fu = (u2 - crow[col]) / max(crow[col + 1] - crow[col], 1e-300)
    u = (col + min(max(fu, 0.0), 1.0)) / w
    v = (row + min(max(fv, 0.0), 1.0)) / h
    theta = v * math.pi
    phi = (u - 0.5) * 2.0 * math.pi
    sin_t = math.sin(theta)
    x = sin_t * math.sin(phi)
    z = -sin_t * math.cos(phi)
    c, s = env[4][0], env[4][1]
    d = (c * x + s * z, math.cos(theta), -s * x + c * z)
    if sin_t <= 0.0:
        return d, 0.0
    return d, env[1][row, col] / (2.0 * math.pi * math.pi * sin_t)


@numba.njit(cache=True, nogil=True)
def add_env(a, b, radiance, sample_id, weight, dirs, obj, env):
    """radiance[sample_id] += weight * map radiance for the rays in a..b that missed
    (obj < 0): the Whitted integrator's background, as `kernels.add_sky` (same order
    rule: in order where rays share a sample)."""
    for i in range(a, b):
        if obj[i] < 0:
            le = env_radiance(env, (dirs[i, 0], dirs[i, 1], dirs[i, 2]))
            s = sample_id[i]
            for c in range(3):
                radiance[s, c] += weight[i, c] * le[c]
