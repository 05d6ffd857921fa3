"""glibc's malloc told to keep a render's band-sized temporaries in its heap.

A band's NumPy temporaries are ~0.5-1.7 MB each (65,536 samples of float64, or (n, 3)).
With glibc's defaults an array above the mmap threshold (128 KiB, raised dynamically to
the largest one freed) is its own mmap, and the heap's free top is handed back to the
kernel once it exceeds twice that threshold, so every band faulted its temporaries in
afresh: a 640x480 screw render took ~39,000 minor page faults (~150 MB) for a peak
~56 MB above an 8x6 one. Fixed thresholds stop the churn (`settings`). Only where
Python runs on glibc, and only where the user has not tuned malloc already (the
MALLOC_*_ variables or GLIBC_TUNABLES), whose settings win.
"""

from __future__ import annotations

import os

__all__ = ["keep_band_temporaries", "settings"]

_M_TRIM_THRESHOLD = -1  # mallopt parameters, <malloc.h>
_M_MMAP_THRESHOLD = -3

# Arrays up to 2 MiB come from the heap (a band's temporaries), larger ones (the image's
# planes, big scenes' tables) stay their own mmap and go back to the kernel when freed.
# The heap keeps up to 32 MiB of free top per arena instead of trimming at ~2x the
# largest freed block. glibc caps M_MMAP_THRESHOLD at 32 MiB on 64-bit; setting either
# value also turns off the dynamic threshold, so both are set.
_SETTINGS = ((_M_MMAP_THRESHOLD, 2 << 20), (_M_TRIM_THRESHOLD, 32 << 20))


def _user_tuned(env) -> bool:
    return any(k in env for k in ("MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_",
                                  "MALLOC_TOP_PAD_", "MALLOC_MMAP_MAX_")) \
        or "glibc.malloc" in env.get("GLIBC_TUNABLES", "")


def settings() -> tuple:
    """The (mallopt parameter, value) pairs `keep_band_temporaries` sets."""
    return _SETTINGS


def keep_band_temporaries(env=None) -> bool:
    """Set `settings()` through mallopt where it applies; True if it did."""
    env = os.environ if env is None else env
    if _user_tuned(env):
        return False
    try:
        if not (os.confstr("CS_GNU_LIBC_VERSION") or "").startswith("glibc"):
            return False
    except (ValueError, OSError, AttributeError):  # not glibc (musl, macOS, Windows)
        return False
    import ctypes

    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    return all(mallopt(p, v) == 1 for p, v in _SETTINGS)
