"""The kernels compiled before any worker starts."""

import pytest
from dask_helpers import reference


@pytest.fixture(scope="session")
def warm():
    """Compile (or load from NUMBA_CACHE_DIR) the kernels the scene needs, here, before
    any worker starts: workers inherit the cache folder and only load them."""
    reference()
    reference(aa=0.1)
