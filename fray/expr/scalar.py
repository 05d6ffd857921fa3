"""Apply an op with its NumPy semantics (the `numpy` column of `ops.TABLE`).

Used to fold constants while tracing, to run fray's functions on plain numbers
and arrays, and as the independent oracle of the kernel tests.
"""

import numpy as np

from .ops import OPS

__all__ = ["NUMPY_OPS", "apply_scalar", "apply_numpy"]

NUMPY_OPS = {op.name: op.numpy for op in OPS.values() if op.numpy is not None and not op.param}


def apply_numpy(op, args, value=None):
    """Apply `op` to numbers or arrays (float64), quietly producing inf/NaN."""
    row = OPS[op]
    with np.errstate(all="ignore"):
        args = [np.asarray(a, dtype=np.float64) for a in args]
        if row.param:
            return row.numpy(*args, value)
        return row.numpy(*args)


def apply_scalar(op, vals, value=None) -> float:
    return float(apply_numpy(op, vals, value))
