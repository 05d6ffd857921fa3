"""3-vector helpers for the numba kernels: plain tuples of three floats in and out.

Inlined into their callers (`inline="always"`), so a tuple costs nothing over three
local variables. Each helper does its floating-point operations in one fixed order,
written out below, and callers rely on that to the last bit: `normalize` divides by the
length while `scale(v, 1.0 / length(v))` multiplies by its reciprocal, and the two
differ in the last place, so both stay.

numba's disk cache does not see changes here from the kernels that inline these:
clear the cache (NUMBA_CACHE_DIR) after editing this file.
"""

import math

import numba

__all__ = ["load3", "store3", "add", "sub", "neg", "scale", "div", "dot", "cross", "length",
           "normalize", "normalize_or", "face_forward", "reflect", "refract", "fresnel"]


@numba.njit(inline="always", cache=True)
def load3(table, row, col):
    """Columns col..col+2 of table[row], e.g. a vertex's position or a light's colour."""
    return table[row, col], table[row, col + 1], table[row, col + 2]


@numba.njit(inline="always", cache=True)
def store3(table, row, col, a):
    """table[row, col..col+2] = a."""
    table[row, col] = a[0]
    table[row, col + 1] = a[1]
    table[row, col + 2] = a[2]


@numba.njit(inline="always", cache=True)
def add(a, b):
    return a[0] + b[0], a[1] + b[1], a[2] + b[2]


@numba.njit(inline="always", cache=True)
def sub(a, b):
    return a[0] - b[0], a[1] - b[1], a[2] - b[2]


@numba.njit(inline="always", cache=True)
def neg(a):
    return -a[0], -a[1], -a[2]


@numba.njit(inline="always", cache=True)
def scale(a, s):
    """a * s, component by component."""
    return a[0] * s, a[1] * s, a[2] * s


@numba.njit(inline="always", cache=True)
def div(a, s):
    """a / s, component by component (not a * (1 / s), which rounds differently)."""
    return a[0] / s, a[1] / s, a[2] / s


@numba.njit(inline="always", cache=True)
def dot(a, b):
    """(a0 b0 + a1 b1) + a2 b2."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@numba.njit(inline="always", cache=True)
def cross(a, b):
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


@numba.njit(inline="always", cache=True)
def length(a):
    return math.sqrt(dot(a, a))


@numba.njit(inline="always", cache=True)
def normalize(a):
    """a / |a|, dividing each component (no guard: a zero vector gives NaNs)."""
    return div(a, length(a))


@numba.njit(inline="always", cache=True)
def normalize_or(a, fallback, tiny):
    """a / |a| where |a| > tiny, else `fallback` (also where |a| is NaN)."""
    n = length(a)
    if n > tiny:
        return div(a, n)
    return fallback


@numba.njit(inline="always", cache=True)
def face_forward(n, d):
    """n turned against direction d: -n where n . d > 0."""
    if dot(n, d) > 0.0:
        return neg(n)
    return n


@numba.njit(inline="always", cache=True)
def reflect(d, n, cos_i):
    """Mirror direction of d about n, given cos_i = -(n . d) (callers clamp it and use it
    for Fresnel too): d + 2 cos_i n, unnormalised."""
    k = 2.0 * cos_i
    return d[0] + k * n[0], d[1] + k * n[1], d[2] + k * n[2]


@numba.njit(inline="always", cache=True)
def refract(d, n, eta, cos_i, cos_t):
    """Refracted direction of d through the surface with normal n (against d), given
    eta = n_incident / n_transmitted, cos_i = -(n . d) and the transmitted cosine cos_t
    (both from the Fresnel term): eta d + (eta cos_i - cos_t) n, unnormalised."""
    k = eta * cos_i - cos_t
    return eta * d[0] + k * n[0], eta * d[1] + k * n[1], eta * d[2] + k * n[2]


@numba.njit(cache=True, inline="always")
def fresnel(cos_i, eta):
    """Unpolarised Fresnel reflectance; eta = n_incident / n_transmitted; 1 on TIR."""
    sin2_t = eta * eta * (1.0 - cos_i * cos_i)
    if sin2_t >= 1.0:
        return 1.0, 0.0
    cos_t = math.sqrt(1.0 - sin2_t)
    rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t)
    return 0.5 * (rs * rs + rp * rp), cos_t
