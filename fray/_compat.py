"""Old spellings kept working for one release (0.2), each with a DeprecationWarning."""

import warnings


def deprecated(message: str, stacklevel: int = 3) -> None:
    """Warn at the caller's caller: the user's line that used the old spelling."""
    warnings.warn(f"{message} (deprecated in fray 0.2; see README 'Changes in 0.2')",
                  DeprecationWarning, stacklevel=stacklevel)
