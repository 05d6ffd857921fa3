"""numba steered for a short start-up: imported without scipy or yaml (importlib.metadata
deferred, its entry-point scan made only where an extension may exist), cached kernels
loaded without its compile registries or their linking bitcode, each cache folder
probed once, its runtime loaded from a cache on a thread; fray's kernels stamped by
every fray module they import (`fray._cache_stamps`). `steer()` runs once, from
`import fray`, after the environment is set. See docs/architecture.md, "Process
start-up"."""

import contextlib
import os
import sys

# The kind of a cached library that carries its defined symbol names (fray's kernels
# only): its linking bitcode is parsed only when a compile links it in.
_NAMED = "object+symbols (fray)"


@contextlib.contextmanager
def _unimportable(names):
    """Make the modules ``names`` that are not imported yet fail to import, for a block."""
    blocked = [name for name in names if name not in sys.modules]
    for name in blocked:
        sys.modules[name] = None  # import fails fast, like a missing module
    try:
        yield
    finally:
        for name in blocked:
            if name in sys.modules and sys.modules[name] is None:
                del sys.modules[name]


def _import_numba_lean():
    """Import numba without scipy or yaml; numba's array implementations come later.

    numba's import imports scipy only to check its version, and yaml only to read a
    `.numba_config.yaml` in the working folder (10 + 11 ms of CPU per process, measured):
    yaml is blocked only where there is no such file, so a config file still works.
    """
    blocks = ["scipy"] + ([] if os.path.isfile(".numba_config.yaml") else ["yaml"])
    _import_lazily("importlib.metadata")
    with _unimportable(blocks):
        import numba  # noqa: F401
    _skip_absent_extensions()


def _import_lazily(name):
    """Put module ``name`` in sys.modules unexecuted: it runs at its first attribute use.

    numba's entry-point module imports importlib.metadata (with email, socket, calendar
    ...) at numba's import, for a scan that `_skip_absent_extensions` makes only where a
    numba extension may be installed."""
    import importlib
    import importlib.util

    if name in sys.modules:
        return
    spec = importlib.util.find_spec(name)
    spec.loader = importlib.util.LazyLoader(spec.loader)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    parent, _, child = name.rpartition(".")
    setattr(sys.modules[parent], child, module)


def _may_have_numba_extensions():
    """False only where no distribution on sys.path declares numba_extensions.

    Reads each `*.dist-info` / `*.egg-info` folder's entry_points.txt for the group's
    name, where importlib.metadata would find the entry points; anything it reads that
    this does not (an egg or zip on sys.path, a finder of distributions of its own)
    answers True."""
    from importlib.machinery import PathFinder

    if any(hasattr(f, "find_distributions") and f is not PathFinder for f in sys.meta_path):
        return True
    for entry in sys.path:
        if entry.endswith(".egg") or os.path.isfile(entry):
            return True
        try:
            children = os.scandir(entry or ".")
        except OSError:
            continue
        with children:
            for child in children:
                if child.name.lower().endswith((".dist-info", ".egg-info")):
                    try:
                        with open(os.path.join(child.path, "entry_points.txt"), "rb") as f:
                            if b"numba_extensions" in f.read():
                                return True
                    except OSError:
                        pass
    return False


def _skip_absent_extensions():
    """numba's first call of any kernel loads its extensions' entry points (`init_all`),
    a scan of every installed distribution's metadata through importlib.metadata: skipped
    where `_may_have_numba_extensions` finds that none can be declared."""
    from numba.core import entrypoints

    full_init = entrypoints.init_all

    def init_all():
        if not entrypoints._already_initialized and not _may_have_numba_extensions():
            entrypoints._already_initialized = True
        full_init()

    init_all.__doc__ = full_init.__doc__
    entrypoints.init_all = init_all


def _load_cached_kernels_lean():
    """Load cached CPU kernels without numba's compile registries; install those lean.

    numba refreshes its target context before every cache load: the first refresh
    imports and installs its ~2,300 typing and lowering implementations (0.1 s of CPU
    per process, and 0.05 s more for numba.np.arraymath, measured on the fern), which
    only compiling needs. Rebuilding a cached kernel needs the runtime's symbols (NRT)
    alone; every compile refreshes the context itself (numba's CompilerBase), and so
    does a lowering miss. Other targets' caches (CUDA) keep numba's own path.

    That first refresh, when a compile comes, imports numba.np.arraymath with scipy
    blocked: arraymath imports scipy.linalg (0.1-0.2 s of CPU) only to decide whether
    np.convolve and np.correlate may call BLAS; fray's kernels call neither, and they
    take numba's own loop. np.dot and np.linalg check BLAS again when a kernel using
    them compiles, and find scipy then.
    """
    from numba.core import caching
    from numba.core.cpu import CPUContext
    from numba.core.runtime import rtsys

    full_load = caching.Cache.load_overload
    registries = CPUContext.load_additional_registries

    def load_overload(self, sig, target_context):
        if type(target_context) is not CPUContext:
            return full_load(self, sig, target_context)
        rtsys.initialize(target_context)
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)

    def load_additional_registries(self):
        if "numba.np.arraymath" not in sys.modules:
            with _unimportable(["scipy", "scipy.linalg.cython_blas"]):
                import numba.np.arraymath  # noqa: F401
        registries(self)

    load_overload.__doc__ = full_load.__doc__
    caching.Cache.load_overload = load_overload
    CPUContext.load_additional_registries = load_additional_registries


def _link_bitcode_on_demand():
    """Cache fray's kernels with their symbol names; parse their bitcode only to link.

    numba caches a kernel as its object code plus the bitcode another compile links in
    to inline it, and every load parses that bitcode (LLVM) only to list the symbols it
    defines: half the CPU of a warm render's kernel loads (38 of 77 ms on the 8x6
    screw, measured). For kernels of fray's own modules the cache entry carries those
    names, listed at save by numba's own `_load_defined_symbols`; a load registers
    them and keeps the bitcode as bytes, parsed when a compile first links the kernel
    in (numba's `_get_module_for_linking`). Other functions, and entries cached before,
    keep numba's format and path: a process without fray reads every other entry.
    """
    import types

    import llvmlite.binding as ll
    from numba.core import caching, codegen

    full_reduce = caching.CompileResultCacheImpl.reduce
    full_unserialize = codegen.CPUCodeLibrary._unserialize.__func__
    full_linking = codegen.CPUCodeLibrary._get_module_for_linking

    def reduce(self, cres):
        payload = full_reduce(self, cres)
        name, kind, data = payload[0]
        if kind != "object" or not cres.fndesc.modname.startswith("fray."):
            return payload
        listed = types.SimpleNamespace(_defined_symbols=set())
        codegen.JitEngine._load_defined_symbols(listed, cres.library._get_module_for_linking())
        return ((name, _NAMED, (*data, sorted(listed._defined_symbols))), *payload[1:])

    def unserialize(cls, codegen_, state):
        name, kind, data = state
        if kind != _NAMED:
            return full_unserialize(cls, codegen_, state)
        object_code, bitcode, symbols = data
        self = codegen_.create_library(name)
        self.enable_object_caching()
        self._set_compiled_object(object_code)
        self._fray_bitcode = bitcode
        self._finalize_final_module()
        codegen_._engine._defined_symbols.update(symbols)
        return self

    def get_module_for_linking(self):
        bitcode = self.__dict__.pop("_fray_bitcode", None)
        if bitcode is not None:
            self._shared_module = ll.parse_bitcode(bitcode)
        return full_linking(self)

    get_module_for_linking.__doc__ = full_linking.__doc__
    caching.CompileResultCacheImpl.reduce = reduce
    codegen.CPUCodeLibrary._unserialize = classmethod(unserialize)
    codegen.CPUCodeLibrary._get_module_for_linking = get_module_for_linking


def _probe_cache_folders_once():
    """numba checks that a kernel's cache folder is writable for each cached kernel it
    sets up, by making and deleting a temporary file there: 117 times in an implicit
    render's imports, for 4 folders (10-12 ms of CPU on a loaded machine, measured).
    Each folder is probed once per process now; the folder is still made if missing."""
    from numba.core import caching

    probe = caching._CacheLocator.ensure_cache_path
    writable = set()

    def ensure_cache_path(self):
        path = self.get_cache_path()
        if path in writable:
            os.makedirs(path, exist_ok=True)
            return
        probe(self)
        writable.add(path)

    ensure_cache_path.__doc__ = probe.__doc__
    caching._CacheLocator.ensure_cache_path = ensure_cache_path


def _runtime_from_cache():
    """numba's runtime (NRT) from a cache of its object code, as a cached kernel loads.

    numba compiles NRT's LLVM module in every process, at the first kernel load: ~20 ms
    of CPU, where loading its object code takes ~3 (measured). Cached under
    NUMBA_CACHE_DIR, keyed by numba's and llvmlite's versions, the target (triple, CPU,
    features), the optimisation level and Python's version; an entry that fails to load
    is compiled again and rewritten. No cache folder (NUMBA_CACHE_DIR empty): numba's way."""
    import hashlib
    import pickle

    import llvmlite
    import numba
    from numba.core import config
    from numba.core.runtime import nrtdynmod

    from .io.atomic import atomic_write

    full_compile = nrtdynmod.compile_nrt_functions

    def compile_nrt_functions(ctx):  # called by rtsys.initialize, under the compiler lock
        if not config.CACHE_DIR:
            return full_compile(ctx)
        codegen = ctx.codegen()
        key = repr((numba.__version__, llvmlite.__version__, codegen.magic_tuple(),
                    str(config.OPT), sys.version))
        folder = os.path.join(config.CACHE_DIR, "fray-nrt")
        path = os.path.join(folder, hashlib.sha256(key.encode()).hexdigest()[:24] + ".pkl")
        try:
            with open(path, "rb") as f:
                return codegen.unserialize_library(pickle.load(f))
        except Exception:  # missing or unreadable: compile (and rewrite) it
            pass
        ir_module, library = nrtdynmod.create_nrt_module(ctx)
        library.enable_object_caching()
        library.add_ir_module(ir_module)
        library.finalize()
        try:  # written whole, then renamed: a reader never sees part of it
            os.makedirs(folder, exist_ok=True)
            with atomic_write(path) as temp, open(temp, "wb") as f:
                pickle.dump(library.serialize_using_object_code(), f)
        except Exception:  # an unwritable cache: numba's own caches fail alike
            pass
        return library

    compile_nrt_functions.__doc__ = full_compile.__doc__
    nrtdynmod.compile_nrt_functions = compile_nrt_functions


def _runtime_in_background():
    """Compile numba's runtime (NRT) on a second thread while fray's modules import.

    The first cached kernel load needs it; its ~20 ms of CPU are LLVM work, which
    releases the GIL, so on an idle core it overlaps the imports. The target context is
    made here, on the importing thread, as the first njit would. Not a daemon thread:
    the interpreter waits for it before exit, never leaving it inside LLVM then."""
    import threading

    from numba.core.registry import cpu_target
    from numba.core.runtime import rtsys

    ctx = cpu_target.target_context

    def run():
        try:
            rtsys.initialize(ctx)
        except Exception:  # the first kernel load tries again, and reports
            pass

    threading.Thread(target=run, name="fray-nrt").start()


class _CacheOnFirstUse:
    """A fray kernel's numba cache (`FunctionCache`), made when numba first asks it for
    anything: at the kernel's first call, not at its module's import."""

    __slots__ = ("_function", "_made")

    def __init__(self, function):
        self._function = function
        self._made = None

    def __getattr__(self, name):
        if self._made is None:
            from numba.core import dispatcher

            self._made = dispatcher.FunctionCache(self._function)
        return getattr(self._made, name)


def _cache_kernels_on_first_use():
    """numba sets up each `cache=True` kernel's cache as its module imports (finds its
    locator, stamps its source: `_cache_stamps`): 16-18 ms of CPU for the 133 kernels a
    render's imports define, of which it calls about ten (measured). fray's own kernels
    set it up at their first use; other functions keep numba's way, which reports an
    uncacheable one at its definition."""
    from numba.core import dispatcher

    full = dispatcher.Dispatcher.enable_caching

    def enable_caching(self):
        if getattr(self.py_func, "__module__", "").startswith("fray."):
            self._cache = _CacheOnFirstUse(self.py_func)
        else:
            full(self)

    enable_caching.__doc__ = full.__doc__
    dispatcher.Dispatcher.enable_caching = enable_caching


def _type_plain_arrays_directly():
    """numba types each new kind of array argument in Python once per process, and its
    rule first asks whether the array is a numpy.ma.MaskedArray: the first such check
    imports numpy.ma (7 ms of CPU, measured), which no render uses. An array whose type
    is exactly ndarray is no MaskedArray (a subclass); it is typed here as numba's rule
    types it (`tests/test_startup.py` compares the two), anything else by numba's rule."""
    import numpy as np
    from numba.core import errors, types
    from numba.core.typing import typeof
    from numba.np import numpy_support

    full = typeof._typeof_ndarray

    def typeof_ndarray(val, c):
        if type(val) is not np.ndarray:
            return full(val, c)
        try:
            dtype = numpy_support.from_dtype(val.dtype)
        except errors.NumbaNotImplementedError:
            raise errors.NumbaValueError(f"Unsupported array dtype: {val.dtype}") from None
        layout = numpy_support.map_layout(val)
        return types.Array(dtype, val.ndim, layout, readonly=not val.flags.writeable)

    typeof_ndarray.__doc__ = full.__doc__
    typeof.typeof_impl.register(np.ndarray)(typeof_ndarray)


def steer():
    """All of the above, once, before any fray kernel module is imported; and fray's
    cache stamps, which follow a kernel's imports across files (fray._cache_stamps)."""
    _import_numba_lean()
    from . import _cache_stamps

    _cache_stamps.register()
    _load_cached_kernels_lean()
    _link_bitcode_on_demand()
    _probe_cache_folders_once()
    _runtime_from_cache()
    _runtime_in_background()
    _type_plain_arrays_directly()
    _cache_kernels_on_first_use()
