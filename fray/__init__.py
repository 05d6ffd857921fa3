"""fray: a ray tracer for scenes written as Python functions."""

import contextlib as _contextlib
import gc as _gc
import os as _os
import sys as _sys

# Importing fray (numba above all) makes some 300,000 long-lived objects; with the cyclic
# collector on, each full collection meanwhile scans all made so far: 0.13 s of CPU per
# process, measured. Reference counting frees everything an import discards.
_gc_was_enabled = _gc.isenabled()
_gc.disable()

# numba caches compiled kernels under the user's cache folder, not in the source tree.
_os.environ.setdefault(
    "NUMBA_CACHE_DIR",
    _os.path.join(
        _os.environ.get("XDG_CACHE_HOME", _os.path.expanduser("~/.cache")), "fray", "numba"
    ),
)

# numba's OpenMP threads spin-wait by default: each small parallel call then costs
# milliseconds on a loaded machine (measured 7 ms vs 0.01 ms passive).
_os.environ.setdefault("OMP_WAIT_POLICY", "passive")

# NumPy's OpenBLAS starts a thread per core at import, and those spin before they sleep:
# 0.03-0.05 s of CPU per process on 2 cores (measured), more with more cores. fray's BLAS
# calls are 4x4 transforms and (n, 3) products, which gain nothing from threads; a user's
# own setting wins. Only effective when fray is imported before NumPy (the `fray` command).
_os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

# numba would pick its TBB layer (embreex ships libtbb), whose finalize spins at process
# exit: measured 1.5 minutes after the last test on a loaded 2-core machine, and the
# `fray` process lingers the same way. OpenMP first, then numba's own workqueue.
_os.environ.setdefault("NUMBA_THREADING_LAYER_PRIORITY", "omp workqueue tbb")


@_contextlib.contextmanager
def _unimportable(names):
    """Make the modules ``names`` that are not imported yet fail to import, for a block."""
    blocked = [name for name in names if name not in _sys.modules]
    for name in blocked:
        _sys.modules[name] = None  # import fails fast, like a missing module
    try:
        yield
    finally:
        for name in blocked:
            if name in _sys.modules and _sys.modules[name] is None:
                del _sys.modules[name]


def _import_numba_lean():
    """Import numba without scipy or yaml; numba's array implementations come later.

    numba's import imports scipy only to check its version, and yaml only to read a
    `.numba_config.yaml` in the working folder (10 + 11 ms of CPU per process, measured):
    yaml is blocked only where there is no such file, so a config file still works.
    """
    blocks = ["scipy"] + ([] if _os.path.isfile(".numba_config.yaml") else ["yaml"])
    with _unimportable(blocks):
        import numba  # noqa: F401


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
        if "numba.np.arraymath" not in _sys.modules:
            with _unimportable(["scipy", "scipy.linalg.cython_blas"]):
                import numba.np.arraymath  # noqa: F401
        registries(self)

    load_overload.__doc__ = full_load.__doc__
    caching.Cache.load_overload = load_overload
    CPUContext.load_additional_registries = load_additional_registries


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


_import_numba_lean()
_load_cached_kernels_lean()
_runtime_in_background()

from ._version import __version__  # noqa: E402
from .engine.image import Image  # noqa: E402
from .engine.renderer import RenderInterrupted, render  # noqa: E402
from .expr import (  # noqa: E402  (the cache folder must be set before numba loads)
    AX,
    AY,
    AZ,
    Vec,
    abs,
    atan2,
    clamp,
    cos,
    cross,
    dot,
    exp,
    floor,
    fract,
    length,
    log,
    max,
    min,
    mix,
    mod,
    noise,
    normalize,
    pow,
    rotate,
    select,
    sin,
    smoothstep,
    sqrt,
    tan,
)
from .geometry.mesh import Mesh  # noqa: E402
from .scene.camera import Camera, look_at  # noqa: E402
from .scene.environment import environment  # noqa: E402
from .scene.lights import (  # noqa: E402
    directional_light,
    point_light,
    rect_light,
    sphere_light,
    spot_light,
)
from .scene.materials import Material, glass, matte, metal, mirror, plastic  # noqa: E402
from .scene.objects import Group, Object, group, implicit, obj  # noqa: E402
from .scene.scene import Scene, Sky  # noqa: E402

if _gc_was_enabled:
    _gc.enable()


def __getattr__(name):
    """`fray.fields`, `fray.geometry`, `fray.image` and `fray.shapes` after a bare
    `import fray`, loaded on first use so that a render that needs none of them does not
    pay for the import."""
    if name in ("fields", "geometry", "image", "shapes"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    if name == "show":  # the notebook's progressive render; see fray.notebook
        from .notebook import show

        return show
    raise AttributeError(f"module 'fray' has no attribute {name!r}")

__all__ = [
    "__version__", "fields", "geometry", "image", "shapes", "render", "RenderInterrupted",
    "Image", "Scene",
    "Sky", "environment", "Camera",
    "look_at", "Mesh", "Object", "Group", "obj", "group", "implicit",
    "point_light", "directional_light", "sphere_light", "rect_light", "spot_light",
    "Material", "matte", "plastic", "mirror", "metal", "glass",
    "Vec", "AX", "AY", "AZ", "dot", "cross", "length", "normalize", "rotate",
    "abs", "atan2", "clamp", "cos", "exp", "floor", "fract", "log", "max", "min", "mix",
    "mod", "noise", "pow", "select", "sin", "smoothstep", "sqrt", "tan",
]
