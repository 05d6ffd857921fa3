"""numba's disk cache follows a kernel's imports across files: a cached kernel that
calls, inlines or freezes something of another fray module is compiled again when only
that module changes (as after a `git pull` in an editable install), and an unchanged
tree still loads every kernel from the cache. Checked on a copy of fray holding three
probe modules, in fresh processes with a cache folder of their own."""

import os
import shutil
import subprocess
import sys
import textwrap

import fray

PROBE_A = """
    from numba import njit
    from ._probe_b import SCALE, called, inlined

    @njit(cache=True)
    def kernel(x):
        return 100.0 * called(x) + 10.0 * inlined(x) + SCALE
"""
PROBE_B = """
    from numba import njit
    from ._probe_c import base

    SCALE = {scale}

    @njit(cache=True)
    def called(x):
        return base(x)

    @njit(inline="always")
    def inlined(x):
        return x * {factor}
"""
PROBE_C = """
    from numba import njit

    @njit(cache=True)
    def base(x):
        return x + {offset}
"""
CHILD = textwrap.dedent("""
    import sys
    import fray
    assert fray.__file__.startswith(sys.argv[1]), fray.__file__
    from fray._probe_a import kernel
    value = kernel(1.0)
    stats = kernel.stats
    print(value, sum(stats.cache_hits.values()), sum(stats.cache_misses.values()))
""")


def test_cached_kernel_follows_the_modules_it_imports(tmp_path):
    src = tmp_path / "src"
    package = src / "fray"
    shutil.copytree(os.path.dirname(fray.__file__), package,
                    ignore=shutil.ignore_patterns("__pycache__"))
    clock = [os.stat(package / "__init__.py").st_mtime_ns]

    def write(name, text, **values):
        path = package / name
        path.write_text(textwrap.dedent(text).format(**values))
        clock[0] += 10**10  # 10 s later than any write before: a new mtime, always
        os.utime(path, ns=(clock[0], clock[0]))

    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_CACHE_DIR=str(tmp_path / "cache"),
               XDG_CACHE_HOME=str(tmp_path / "xdg"))

    def run():
        r = subprocess.run([sys.executable, "-c", CHILD, str(src)], capture_output=True,
                           text=True, env=env, cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        value, hits, misses = r.stdout.split()
        return float(value), int(hits), int(misses)

    write("_probe_a.py", PROBE_A)
    write("_probe_b.py", PROBE_B, scale=1.0, factor=3.0)
    write("_probe_c.py", PROBE_C, offset=2.0)
    assert run() == (331.0, 0, 1)  # compiled: 100 * 3 + 10 * 3 + 1
    assert run() == (331.0, 1, 0)  # an unchanged tree: loaded from the cache
    write("_probe_b.py", PROBE_B, scale=1.0, factor=3.0)
    assert run() == (331.0, 1, 0)  # rewritten alike (a new mtime): still the cache
    write("_probe_b.py", PROBE_B, scale=7.0, factor=3.0)
    assert run() == (337.0, 0, 1)  # a constant frozen from the module it imports
    write("_probe_c.py", PROBE_C, offset=4.0)
    assert run() == (537.0, 0, 1)  # a kernel called through another module's kernel
    write("_probe_b.py", PROBE_B, scale=7.0, factor=5.0)
    assert run() == (557.0, 0, 1)  # an inlined function
    assert run() == (557.0, 1, 0)
