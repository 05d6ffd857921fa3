"""NumPy semantics of every DAG op: the reference the numba kernels must match.

Used to fold constants while tracing, to run fray's functions on plain numbers
and arrays, and as the independent oracle of the kernel tests.
"""

import numpy as np

from .noise import noise_array, noise_grad_array

__all__ = ["NUMPY_OPS", "apply_scalar", "apply_numpy"]


def _powi(a, n):
    a = np.asarray(a, dtype=np.float64)
    return a**n if n >= 0 else 1.0 / a ** (-n)


NUMPY_OPS = {
    "add": np.add,
    "sub": np.subtract,
    "mul": np.multiply,
    "div": np.divide,
    "neg": np.negative,
    "abs": np.abs,
    "sign": np.sign,
    "sqrt": np.sqrt,
    "exp": np.exp,
    "log": np.log,
    "sin": np.sin,
    "cos": np.cos,
    "tan": np.tan,
    "atan2": np.arctan2,
    "pow": np.power,
    "min": np.fmin,  # NaN-ignoring: an undefined operand never hides a defined one
    "max": np.fmax,
    "floor": np.floor,
    "lt": lambda a, b: np.less(a, b).astype(np.float64),
    "le": lambda a, b: np.less_equal(a, b).astype(np.float64),
    "select": lambda c, a, b: np.where(np.asarray(c) != 0.0, a, b),
    "noise": noise_array,
    "noise_dx": lambda x, y, z: noise_grad_array(x, y, z, 0),
    "noise_dy": lambda x, y, z: noise_grad_array(x, y, z, 1),
    "noise_dz": lambda x, y, z: noise_grad_array(x, y, z, 2),
}


def apply_numpy(op, args, value=None):
    """Apply `op` to numbers or arrays (float64), quietly producing inf/NaN."""
    with np.errstate(all="ignore"):
        args = [np.asarray(a, dtype=np.float64) for a in args]
        if op == "powi":
            return _powi(args[0], value)
        if op == "pow":
            a, b = args
            # integer exponents are defined for negative bases, like the kernels
            return np.power(a, b)
        return NUMPY_OPS[op](*args)


def apply_scalar(op, vals, value=None) -> float:
    return float(apply_numpy(op, vals, value))
