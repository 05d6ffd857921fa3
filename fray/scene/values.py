"""Checks of the numbers a scene is made of, shared by materials, lights, camera and sky:
a value that cannot mean anything (NaN, inf, a negative brightness) is refused where it is
given, with a message naming what it was for, instead of rendering NaN or black pixels."""

from __future__ import annotations

import numbers

import numpy as np

__all__ = ["MAX_BRIGHTNESS", "MAX_COORDINATE", "check_choice", "check_colour", "check_count",
           "check_number", "check_vector"]

# The largest colour component or light intensity accepted. Products of a few such values
# (colour x intensity / distance**2 x albedo) must stay far below float32's 3.4e38, where
# the saved image would turn to inf.
MAX_BRIGHTNESS = 1e6

# The farthest a camera or light may be from the origin: rays start there in float64 but
# Embree intersects in float32, and beyond this the image is made of rounding error.
MAX_COORDINATE = 1e7


def check_number(value, what: str, low: float | None = None, high: float | None = None,
                 low_open: bool = False) -> float:
    """``value`` as a finite float within [low, high] (``low`` excluded if ``low_open``)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{what} must be a number, got {value!r}")
    v = float(value)
    if not np.isfinite(v):
        raise ValueError(f"{what} must be finite, got {value}")
    if low is not None and (v <= low if low_open else v < low):
        bound = "greater than" if low_open else "at least"
        raise ValueError(f"{what} must be {bound} {low:g}, got {value}")
    if high is not None and v > high:
        raise ValueError(f"{what} must be at most {high:g}, got {value}")
    return v


def check_choice(table, name, what: str):
    """``table[name]``, or a ValueError naming the choices (a misspelt integrator or
    sampler names every valid one)."""
    try:
        return table[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown {what} {name!r}; choose from "
                         f"{', '.join(sorted(table))}") from None


def check_count(value, what: str, high: int) -> int:
    """``value`` as an int in [1, high]: sample counts the engine allocates memory for."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{what} must be a whole number, got {value!r}")
    if not 1 <= value <= high:
        raise ValueError(f"{what} must be in 1..{high}, got {value}")
    return int(value)


def check_vector(value, what: str, limit: float | None = None) -> np.ndarray:
    """``value`` as 3 finite float64 numbers, each at most ``limit`` in magnitude if given."""
    try:
        v = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{what} must be 3 numbers, got {value!r}") from None
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{what} must be 3 finite numbers, got {value!r}")
    if limit is not None and np.any(np.abs(v) > limit):
        raise ValueError(f"{what} must be within {limit:g} of the origin, got {value!r}")
    return v


def check_colour(value, what: str) -> np.ndarray:
    """``value`` as 3 finite, non-negative float64 numbers (linear RGB)."""
    try:
        v = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{what} must be 3 numbers, got {value!r}") from None
    if v.shape != (3,) or not np.all(np.isfinite(v)) or np.any(v < 0):
        raise ValueError(f"{what} must be 3 finite, non-negative numbers, got {value!r}")
    if np.any(v > MAX_BRIGHTNESS):
        raise ValueError(f"{what} must be at most {MAX_BRIGHTNESS:g} per component, got {value!r}")
    return v
