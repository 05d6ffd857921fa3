"""Meshes, parametric curves and surfaces, and their tessellation.

The submodules keep their own namespaces because names repeat across them with
different kinds of result (`primitives.sphere` is a Mesh, `surfaces.sphere` a
parametric Surface): `fray.geometry.primitives`, `.curves`, `.surfaces`,
`.tessellate`, `.mesh`, `.combine`.  They load on first use, so `import fray`
does not pay for the curve and surface machinery; the unambiguous classes
(`Mesh`, `Curve`, `Surface`) are reachable here too.  (`tessellate` stays the
submodule: a package attribute cannot be both.)
"""

import importlib

_SUBMODULES = ("combine", "curves", "mesh", "primitives", "surfaces", "tessellate")
_NAMES = {"Mesh": "mesh", "Curve": "curves", "Surface": "surfaces"}

__all__ = [*_SUBMODULES, *_NAMES]


def __getattr__(name):
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    if name in _NAMES:
        return getattr(importlib.import_module(f".{_NAMES[name]}", __name__), name)
    raise AttributeError(f"module 'fray.geometry' has no attribute {name!r}")
