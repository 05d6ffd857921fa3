"""fray: a ray tracer for scenes written as Python functions."""

import gc as _gc
import os as _os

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

from . import _malloc  # noqa: E402

# a band's temporaries stay in malloc's heap, not fresh mmaps faulted in per band
_malloc.keep_band_temporaries()

from . import _numba  # noqa: E402  (after the environment above, before any kernel)

_numba.steer()

from . import _dataclass_code  # noqa: E402  (before fray's first dataclass)

_dataclass_code.install()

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


def _age_collector():
    """Move every object the collector tracks to its oldest generation, unscanned.

    Objects made while the collector is off wait in the youngest generation, and the
    first collection after it is back scans them all (~88,000 after this import: 20-70
    ms, measured); in the oldest (freeze + unfreeze) only a full collection scans them,
    as it would by then anyway. Skipped where the process froze objects of its own."""
    if not _gc.get_freeze_count():
        _gc.freeze()
        _gc.unfreeze()


_age_collector()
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
