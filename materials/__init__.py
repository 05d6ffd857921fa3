"""fray's material library, like POV-Ray's include files: one module per family.

    from fray.materials.woods import T_Wood7
    fray.obj(shape, T_Wood7)

Families: woods, stones, metals, glass, plastics, nature (bark and leaves). Each
material is a `fray.Material` (constant or textured fields, see `fray.textures`) with a
name and a docstring; this folder sits at the top of the repository and is installed as
the package `fray.materials` (pyproject's package-dir). `fray.scene.materials` holds the
Material type and the generic presets (matte, plastic, mirror, metal, glass) these are
built from. An unknown name suggests the nearest ones.
"""

from __future__ import annotations

import difflib
import importlib

from fray.scene.materials import Material

__all__ = ["FAMILIES", "material", "library", "lookup", "missing"]

FAMILIES = ("woods", "stones", "metals", "glass", "plastics", "nature")


def material(fn) -> Material:
    """Decorator: the Material a function returns, named after the function and carrying
    its docstring (so every library material documents itself)."""
    from dataclasses import replace

    m = replace(fn(), name=fn.__name__)
    object.__setattr__(m, "__doc__", fn.__doc__)
    return m


def _materials_of(module) -> dict:
    return {k: v for k, v in vars(module).items()
            if isinstance(v, Material) and not k.startswith("_")}


def library() -> dict:
    """{family: {name: Material}} for every family, in FAMILIES order."""
    return {f: _materials_of(importlib.import_module(f"{__name__}.{f}")) for f in FAMILIES}


def missing(module_name: str, namespace: dict):
    """A module `__getattr__` that answers an unknown material name with the nearest."""

    def __getattr__(name):
        if name.startswith("__"):
            raise AttributeError(name)
        names = [k for k, v in namespace.items() if isinstance(v, Material)]
        near = difflib.get_close_matches(name, names, n=3, cutoff=0.5)
        hint = f"; did you mean {', '.join(near)}?" if near else \
            f"; it has {', '.join(sorted(names))}"
        raise AttributeError(f"{module_name} has no material {name!r}{hint}")

    return __getattr__


def lookup(name: str) -> Material:
    """A material by 'family.Name' or by a bare name searched in every family."""
    fams = library()
    if "." in name:
        fam, _, key = name.partition(".")
        if fam not in fams:
            near = difflib.get_close_matches(fam, FAMILIES, n=3)
            raise KeyError(f"no material family {fam!r}" +
                           (f"; did you mean {', '.join(near)}?" if near else ""))
        mod = importlib.import_module(f"{__name__}.{fam}")
        return getattr(mod, key)
    for mats in fams.values():
        if name in mats:
            return mats[name]
    every = [k for mats in fams.values() for k in mats]
    near = difflib.get_close_matches(name, every, n=3, cutoff=0.5)
    raise KeyError(f"no material {name!r}" + (f"; did you mean {', '.join(near)}?" if near
                                               else ""))
