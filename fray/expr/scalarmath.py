"""Scalar helpers shared by the point and interval interpreters (NumPy semantics)."""

import numba


@numba.njit(cache=True, inline="always", error_model="numpy")
def fmin(a, b):
    if a != a:
        return b
    if b != b:
        return a
    return a if a < b else b


@numba.njit(cache=True, inline="always", error_model="numpy")
def fmax(a, b):
    if a != a:
        return b
    if b != b:
        return a
    return a if a > b else b


@numba.njit(cache=True, inline="always", error_model="numpy")
def powi(x, n):
    # exact repeated squaring, as NumPy does for integer exponents
    m = n if n >= 0 else -n
    r = 1.0
    p = x
    while m > 0:
        if m & 1:
            r *= p
        p *= p
        m >>= 1
    return r if n >= 0 else 1.0 / r


@numba.njit(cache=True, inline="always", error_model="numpy")
def sign(x):
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return x  # 0 or NaN
