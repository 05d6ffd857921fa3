"""Scene objects: a shape with a material and a transform, and nested groups of them.

A shape is a `Mesh`, a parametric `Surface` (tessellated at build time), an exact
analytic shape of `fray.shapes`, or an implicit field (any function of x, y, z,
negative inside; `implicit()` attaches a box).  Groups let recursive Python functions
return nested unions, like the paper's fern and tree macros.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .materials import Material
from .transform import check_box, rotation, scaling, translation

__all__ = ["Object", "Group", "Implicit", "implicit", "obj", "group"]

_DEFAULT = Material()  # one shared default, so a million plain objects share one row


@dataclass(frozen=True, eq=False)
class Implicit:
    """An implicit field with an optional box known to contain the solid {F <= 0}."""

    field: object
    bounds: tuple | None = None
    name: str | None = None


def implicit(field, bounds=None, name=None) -> Implicit:
    """Wrap a field for a scene; without `bounds`, fray derives a box by interval arithmetic
    (or uses the field's own `bounds` attribute)."""
    if not callable(field):
        raise TypeError(f"implicit() needs a function of (x, y, z), got {type(field).__name__}")
    if bounds is not None:
        bounds = check_box(bounds, "implicit bounds")
    return Implicit(field, bounds, name)


class _Transformable:
    """translate / rotate / scale, each applied after the transforms already there.

    ``transform`` is None for the identity (most objects of a large scene), so making an
    object costs no NumPy call; the flattener skips identity transforms too."""

    __slots__ = ()
    transform: np.ndarray | None

    def transformed(self, m):
        m = np.asarray(m, dtype=np.float64)
        return replace(self, transform=m if self.transform is None else m @ self.transform)

    def translate(self, v):
        return self.transformed(translation(v))

    def rotate(self, axis, degrees):
        return self.transformed(rotation(axis, degrees))

    def scale(self, s):
        return self.transformed(scaling(s))


@dataclass(frozen=True, eq=False, slots=True)
class Object(_Transformable):
    shape: object
    material: Material = field(default_factory=Material)
    transform: np.ndarray | None = None
    name: str | None = None
    resolution: tuple | None = None  # tessellation of a parametric surface


@dataclass(frozen=True, eq=False, slots=True)
class Group(_Transformable):
    children: tuple
    transform: np.ndarray | None = None
    material: Material | None = None  # given to children that have none of their own
    name: str | None = None


def obj(shape, material=None, name=None, resolution=None) -> Object:
    """An object from a Mesh, a parametric Surface, an implicit field, `implicit(...)` or an
    analytic shape of `fray.shapes` (exact sphere, cone, cylinder, disc, box, plane)."""
    if material is not None and not isinstance(material, Material):
        raise TypeError(f"material must be a fray Material, got {type(material).__name__}")
    return Object(shape, material if material is not None else _DEFAULT, None, name,
                  resolution)


def group(*children, material=None, name=None) -> Group:
    """A group of objects and groups; lists and generators are flattened one level."""
    flat = []
    for c in children:
        if isinstance(c, list | tuple) or hasattr(c, "__next__"):
            flat.extend(c)
        else:
            flat.append(c)
    for c in flat:
        if not isinstance(c, Object | Group):
            raise TypeError(f"a group holds objects and groups, got {type(c).__name__}")
    return Group(tuple(flat), None, material, name)
