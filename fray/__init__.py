"""fray: a ray tracer for scenes written as Python functions."""

import os as _os

# numba caches compiled kernels under the user's cache folder, not in the source tree.
_os.environ.setdefault(
    "NUMBA_CACHE_DIR",
    _os.path.join(
        _os.environ.get("XDG_CACHE_HOME", _os.path.expanduser("~/.cache")), "fray", "numba"
    ),
)

__version__ = "0.1.0"
