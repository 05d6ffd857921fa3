"""What the start-up shortcuts leave behind: the collector as it was (its objects in the
oldest generation), scipy.linalg not imported by fray, numba's compile registries
installed only when something compiles, yet numba's BLAS-backed np.dot still right
(checked against NumPy), and cached kernels that still link into new compiles."""

import gc
import marshal
import os
import subprocess
import sys
import textwrap

from fray.cli import main

FRESH = textwrap.dedent("""
    import gc, sys
    import fray
    assert gc.isenabled(), "import fray left the collector off"
    assert len(gc.get_objects(0)) < 20000, "the import's objects wait in the youngest"
    assert gc.get_freeze_count() == 0, "nothing left frozen"
    assert "scipy" not in sys.modules and "yaml" not in sys.modules  # numba's checks only
    assert "numba.np.arraymath" not in sys.modules, "loaded before anything compiles"
    import yaml  # the blocks are gone
    import numba, numpy as np
    one = numba.njit(lambda x: x + 1)  # the first compile installs numba's registries
    assert one(1) == 2 and "numba.np.arraymath" in sys.modules
    assert "email" not in sys.modules, "numba's entry-point scan ran (importlib.metadata)"
    import importlib.metadata  # executed on first use
    assert importlib.metadata.version("numba") == numba.__version__
    assert "scipy.linalg" not in sys.modules, "numba's arraymath imported scipy.linalg"
    assert "scipy.linalg.cython_blas" not in sys.modules, "the import block was left behind"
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


def test_openblas_is_single_threaded_unless_the_user_says_otherwise():
    """Its threads spin at NumPy's import (0.03-0.05 s of CPU); fray imported first."""
    code = "import os, fray, numpy; print(os.environ['OPENBLAS_NUM_THREADS'])"
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    for given, want in ((None, "1"), ("3", "3")):
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env=env if given is None else {**env, "OPENBLAS_NUM_THREADS": given})
        assert r.returncode == 0 and r.stdout.strip() == want, r.stderr[-2000:]


def test_numba_config_file_still_read(tmp_path):
    """yaml is only blocked where there is no .numba_config.yaml for numba to read."""
    (tmp_path / ".numba_config.yaml").write_text("debug_cache: 0\n")
    code = "import sys, fray, numba.core.config as c; assert c._HAVE_YAML; print('ok')"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=tmp_path)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr[-2000:]


def test_render_imports_only_its_integrator(tmp_path):
    """And a render from numba's cache (the second process) installs none of numba's
    compile registries (numba.np.arraymath and arrayobj are among them), nor types an
    argument by numba's MaskedArray check (which imports numpy.ma)."""
    code = textwrap.dedent(f"""
        import sys
        from fray.cli import main
        main(["render", "fern", "--set", "depth=1", "-W", "4", "-H", "3", "--quiet",
              "-o", {str(tmp_path / "f.exr")!r}])
        assert "fray.engine.integrators.whitted" in sys.modules
        assert "fray.engine.integrators.path" not in sys.modules
        for unused in ("PIL", "embreex"):  # the PNG is fray's own; no meshes, no Embree
            assert unused not in sys.modules, unused
        print(*(m for m in ("numba.np.arraymath", "numba.np.arrayobj", "numpy.ma")
                if m in sys.modules))
    """)
    for warm in (False, True):
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr[-2000:]
        assert not warm or r.stdout.strip() == "", r.stdout


def test_plain_arrays_typed_as_numbas_own_rule():
    """fray types exact ndarrays without numba's MaskedArray check (`_numba`): the same
    numba types as numba's rule, and its errors, for every layout and dtype kind."""
    import numba
    import numpy as np
    import pytest
    from numba.core import errors
    from numba.core.typing import typeof as numba_typeof

    def numbas(array):
        context = numba_typeof._TypeofContext(numba_typeof.Purpose.argument)
        return numba_typeof._typeof_ndarray(array, context)  # numba's, not the registered

    readonly = np.arange(6.0)
    readonly.flags.writeable = False
    arrays = [np.zeros(3), np.zeros((2, 3), order="F"), np.zeros((4, 4))[:, ::2],
              np.zeros(()), np.zeros((2, 1, 3), np.int8), readonly, np.zeros(2, np.complex64),
              np.zeros(2, [("a", "f8"), ("b", "i4")]), np.zeros(2, "datetime64[s]"),
              np.zeros(3, bool), np.broadcast_to(np.ones(3), (4, 3))]
    for array in arrays:
        assert numba.typeof(array) == numbas(array), array
    with pytest.raises(errors.NumbaValueError, match="Unsupported array dtype"):
        numba.typeof(np.zeros(2, np.float16).astype("V2"))
    with pytest.raises(errors.NumbaTypeError, match="MaskedArray"):
        numba.typeof(np.ma.zeros(3))


def test_numba_extensions_still_load(tmp_path):
    """numba's entry-point scan is skipped only where no installed distribution declares
    a numba_extensions entry point: a declared one is still initialised."""
    info = tmp_path / "fake_ext-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fake-ext\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[numba_extensions]\ninit = fake_ext:init\n")
    (tmp_path / "fake_ext.py").write_text("import os\ndef init():\n    os.environ['FAKE'] = '1'\n")
    code = ("import os, fray, numba; from fray._numba import _may_have_numba_extensions as m; "
            "assert m(); assert numba.njit(lambda x: x)(3) == 3; print(os.environ['FAKE'])")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), *sys.path])}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert r.returncode == 0 and r.stdout.strip() == "1", r.stderr[-2000:]
    (info / "entry_points.txt").write_text("[console_scripts]\nfake = fake_ext:init\n")
    code = "import fray; from fray._numba import _may_have_numba_extensions as m; print(m())"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert r.returncode == 0 and r.stdout.strip() == "False", r.stderr[-2000:]


NRT = textwrap.dedent("""
    import sys, threading
    import fray, numba, numpy as np
    from numba.core.runtime import nrtdynmod
    [t.join() for t in threading.enumerate() if t.name == "fray-nrt"]
    if sys.argv[1] == "cached":  # the runtime came from the cache, not compiled here
        nrtdynmod.create_nrt_module = None
    from numba.core.runtime import rtsys
    assert rtsys._init
    alloc = numba.njit(lambda n: np.arange(n).sum())  # the runtime allocates and frees
    assert alloc(5) == 10
    print("ok")
""")


def test_runtime_loads_from_its_cache(tmp_path):
    """numba's runtime (NRT) is compiled once per cache folder and loaded after; an
    entry that cannot be read is compiled again and rewritten."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}

    def run(mode):
        r = subprocess.run([sys.executable, "-c", NRT, mode], capture_output=True,
                           text=True, env=env)
        assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr[-2000:]

    run("first")
    (entry,) = (tmp_path / "numba" / "fray-nrt").iterdir()
    run("cached")
    entry.write_bytes(b"not a pickle")
    run("first")
    assert entry.stat().st_size > 1000
    run("cached")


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


LINKED = textwrap.dedent("""
    import sys
    import numba
    from fray.expr.noise import perlin
    warm = sys.argv[1] == "warm"
    want = perlin(0.3, 1.7, -2.2)  # from the cache in the warm process
    library = perlin.overloads[perlin.signatures[0]].library
    assert hasattr(library, "_fray_bitcode") == warm, "warm loads keep bitcode unparsed"
    twice = numba.njit(lambda x, y, z: 2.0 * perlin(x, y, z))  # links perlin's library
    assert twice(0.3, 1.7, -2.2) == 2.0 * want != 0.0
    assert not hasattr(library, "_fray_bitcode") and library._shared_module is not None
    print("ok")
""")


def test_cached_kernel_links_into_a_new_compile(tmp_path):
    """A fray kernel loaded from the cache has its linking bitcode parsed only when a
    compile links it in, and the new compile still calls it right."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    for warm in ("cold", "warm"):
        r = subprocess.run([sys.executable, "-c", LINKED, warm], capture_output=True,
                           text=True, env=env)
        assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr[-2000:]


EXITING_SCENE = textwrap.dedent("""
    import atexit, sys, threading, time
    from pathlib import Path
    import fray

    HERE = Path(__file__).parent

    def at_exit():  # an interpreter exit has stopped the main thread by now; _leave not
        alive = threading.main_thread().is_alive()
        (HERE / "atexit-ran").write_text("fast" if alive else "usual")

    atexit.register(at_exit)
    sys.stdout.write("unflushed line without its newline")

    def late():
        time.sleep(float((HERE / "thread-delay").read_text()))
        (HERE / "thread-done").write_text("yes")

    if (HERE / "thread-delay").exists():
        threading.Thread(target=late).start()  # not a daemon: the process must wait

    def scene():
        ball = fray.implicit(lambda x, y, z: x * x + y * y + z * z - 1.0)
        return fray.Scene(camera=fray.look_at((0, 0, 5), (0, 0, 0)), objects=[fray.obj(ball)])
""")


def test_process_exit_skips_teardown_but_not_handlers_or_output(tmp_path):
    """The `fray` process ends by os._exit after its atexit handlers and a flush; with a
    Python thread still running it waits for it, as an interpreter exit would."""
    (tmp_path / "ends.py").write_text(EXITING_SCENE)
    cmd = [sys.executable, "-m", "fray.cli", "render", str(tmp_path / "ends.py"), "-W", "4",
           "-H", "3", "--quiet", "-o", str(tmp_path / "e.exr")]
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "unflushed line without its newline" in r.stdout
    assert (tmp_path / "e.exr").stat().st_size > 0
    assert (tmp_path / "atexit-ran").read_text() == "fast"
    (tmp_path / "thread-delay").write_text("0.5")
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    assert (tmp_path / "thread-done").exists()
    assert (tmp_path / "atexit-ran").read_text() == "usual"
    bad = subprocess.run([*cmd[:4], str(tmp_path / "missing.py")], capture_output=True,
                         text=True)
    assert bad.returncode == 2 and "missing.py" in bad.stderr


FIRST_USE = textwrap.dedent("""
    import sys
    import numba
    from numba.core.caching import FunctionCache
    from fray._numba import _CacheOnFirstUse
    from fray.expr.noise import perlin
    sys.path.insert(0, sys.argv[2])
    from user_kernel import twice  # a user's cache=True function: numba's own cache
    assert type(twice._cache) is FunctionCache
    assert type(perlin._cache) is _CacheOnFirstUse and perlin._cache._made is None
    value = perlin(0.3, 1.7, -2.2)
    assert type(perlin._cache._made) is FunctionCache
    hits, misses = (sum(c.values()) for c in (perlin.stats.cache_hits,
                                                 perlin.stats.cache_misses))
    assert (hits, misses) == ((1, 0) if sys.argv[1] == "warm" else (0, 1)), (hits, misses)
    print(repr(value))
""")


def test_fray_kernels_set_up_their_cache_at_first_use(tmp_path):
    """A fray kernel's numba cache is made at its first call, and it still saves the
    compiled kernel there and loads it in the next process; other functions keep
    numba's cache as numba makes it."""
    (tmp_path / "user_kernel.py").write_text(
        "import numba\n\n\n@numba.njit(cache=True)\ndef twice(x):\n    return 2 * x\n")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    values = []
    for warm in ("cold", "warm"):
        r = subprocess.run([sys.executable, "-c", FIRST_USE, warm, str(tmp_path)],
                           capture_output=True, text=True, env=env)
        assert r.returncode == 0, r.stderr[-2000:]
        values.append(r.stdout.strip())
    assert values[0] == values[1]


DATACLASS_CODE = textwrap.dedent("""
    import dataclasses, sys
    import fray
    from fray.scene.lights import PointLight
    methods = dataclasses.exec.__self__
    light = PointLight((1.0, 2.0, 3.0))
    assert light == PointLight((1.0, 2.0, 3.0)) and "PointLight(" in repr(light)
    try:
        light.position = (0.0, 0.0, 0.0)
    except dataclasses.FrozenInstanceError:
        pass
    else:
        raise AssertionError("no longer frozen")

    @dataclasses.dataclass(frozen=True)
    class Users:  # a module that is not fray's: compiled by dataclasses as always
        a: int = 1
    assert Users() == Users(1) and hash(Users()) == hash(Users(1))
    assert all("Users" not in text for text in methods._known())
    print(methods.compiled)
""")


def test_dataclass_methods_compiled_once_per_cache_folder(tmp_path):
    """fray's dataclass methods are compiled in the first process only; a damaged file
    is compiled afresh and rewritten; other dataclasses are left to `dataclasses`."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}

    def compiled():
        r = subprocess.run([sys.executable, "-c", DATACLASS_CODE], capture_output=True,
                           text=True, env=env)
        assert r.returncode == 0, r.stderr[-2000:]
        return int(r.stdout.split()[-1])

    assert compiled() > 20  # fray's classes, made by `import fray`
    assert compiled() == 0
    (entry,) = (tmp_path / "numba" / "fray-dataclasses").iterdir()
    for damaged in (b"not marshal data", marshal.dumps((1, {"text": 2}))):
        entry.write_bytes(damaged)
        assert compiled() > 20
        assert compiled() == 0
