"""fray's malloc settings (`fray._malloc`): a band's temporaries, freed and made again,
are not faulted in afresh each time; a user's own malloc tuning wins."""

import os
import subprocess
import sys
import textwrap

import pytest

from fray import _malloc

GLIBC = (os.confstr("CS_GNU_LIBC_VERSION") or "").startswith("glibc") \
    if hasattr(os, "confstr") else False

# Eight band-sized (1.5 MB) temporaries made, filled and freed, twenty times: the
# minor page faults of the last nineteen rounds.
CHURN = textwrap.dedent("""
    import resource, sys
    if sys.argv[1] == "fray":
        import fray
    import numpy as np
    def one_round():
        arrays = [np.ones(196_608) for _ in range(8)]
        del arrays
    one_round()
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(19):
        one_round()
    print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
""")


def _faults(mode, env):
    r = subprocess.run([sys.executable, "-c", CHURN, mode], capture_output=True, text=True,
                       env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    return int(r.stdout)


@pytest.mark.skipif(not GLIBC, reason="mallopt is glibc's")
def test_band_temporaries_are_not_faulted_in_again():
    env = {k: v for k, v in os.environ.items()
           if not k.startswith("MALLOC_") and k != "GLIBC_TUNABLES"}
    pages = 19 * 8 * 196_608 * 8 // 4096  # every round faulting all of its arrays in
    plain = _faults("numpy", env)
    assert plain > pages // 2, "glibc's defaults no longer churn: the test shows nothing"
    assert _faults("fray", env) < pages // 20
    # a user's own tuning is left alone (and glibc's churn with it)
    assert _faults("fray", {**env, "MALLOC_TOP_PAD_": "131072"}) > pages // 2


def test_a_users_malloc_tuning_wins():
    for env in ({"MALLOC_TRIM_THRESHOLD_": "1"}, {"MALLOC_MMAP_THRESHOLD_": "1"},
                {"GLIBC_TUNABLES": "glibc.malloc.trim_threshold=1"}):
        assert _malloc.keep_band_temporaries(env) is False
    assert all(v <= 32 << 20 for _, v in _malloc.settings())  # glibc's cap on 64-bit
