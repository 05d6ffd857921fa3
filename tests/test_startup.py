"""What the start-up shortcuts leave behind: the collector as it was, scipy.linalg not
imported by fray, yet numba's BLAS-backed np.dot still right (checked against NumPy)."""

import gc
import subprocess
import sys
import textwrap

from fray.cli import main

FRESH = textwrap.dedent("""
    import gc, sys
    import fray
    assert gc.isenabled(), "import fray left the collector off"
    assert "scipy.linalg" not in sys.modules, "import fray imported scipy.linalg"
    assert "scipy.linalg.cython_blas" not in sys.modules, "the import block was left behind"
    import numba.np.arraymath
    import numba, numpy as np
    import scipy.linalg.cython_blas  # still importable after the block is removed
    dot = numba.njit(lambda a, b: np.dot(a, b))  # numba's BLAS path (gemm)
    a = np.arange(6.0).reshape(2, 3)
    b = np.arange(12.0).reshape(3, 4) - 5
    assert np.array_equal(dot(a, b), a @ b)
    print("ok")
""")


def test_fresh_import_leaves_collector_and_scipy_alone():
    r = subprocess.run([sys.executable, "-c", FRESH], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr[-2000:]


def test_in_process_main_restores_the_collector(tmp_path):
    frozen = gc.get_freeze_count()
    assert main(["render", "screw", "-W", "4", "-H", "3", "--quiet",
                 "-o", str(tmp_path / "s.exr")]) == 0
    assert gc.isenabled() and gc.get_freeze_count() == frozen
    gc.disable()
    try:
        assert main(["scenes"]) == 0
        assert not gc.isenabled()  # a caller's choice is kept
    finally:
        gc.enable()
