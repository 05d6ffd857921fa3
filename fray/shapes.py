"""Exact analytic shapes, as POV-Ray has them: sphere, cone, cylinder, disc, box, plane.

Use them like any shape, ``fray.obj(fray.shapes.cone(p0, r0, p1, r1), material)``. They
are intersected exactly (no tessellation, smooth silhouettes and exact normals at any
zoom) by the engine's quadric BVH, and cost a few floats each, so a scene of a million
spheres is cheap to write and to build. The mesh versions in `fray.geometry.primitives`
remain for users who want triangles.

Each shape is an immutable tuple of plain floats (a NamedTuple: no per-object NumPy).
Construction only converts numbers; whether they make a valid shape (radius >= 0, not
NaN, p0 != p1 ...) is checked in one vectorised pass at build time, where the error can
name the object's path in the group tree (``fern[2][0][1]: cone radius is NaN``).
"""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["Sphere", "Cone", "Disc", "Box", "Plane", "sphere", "cone", "cylinder", "disc",
           "box", "plane", "ANALYTIC"]


class Sphere(NamedTuple):
    center: tuple
    radius: float


class Cone(NamedTuple):
    """POV-Ray's ``cone {p0, r0, p1, r1}``; ``open`` leaves out the end caps."""

    p0: tuple
    r0: float
    p1: tuple
    r1: float
    open: bool = False


class Disc(NamedTuple):
    """POV-Ray's ``disc {center, normal, radius, hole}``."""

    center: tuple
    normal: tuple
    radius: float
    hole: float = 0.0


class Box(NamedTuple):
    lo: tuple
    hi: tuple


class Plane(NamedTuple):
    """The boundary of the half-space ``normal . p <= offset |normal|`` (POV-Ray's
    ``plane {normal, offset}``): exact and infinite, unlike the 400-unit mesh quad."""

    normal: tuple
    offset: float


ANALYTIC = (Sphere, Cone, Disc, Box, Plane)


def _v(p, what: str) -> tuple:
    try:
        x, y, z = p
        return (float(x), float(y), float(z))
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be three numbers, got {p!r}") from None


def sphere(center, radius) -> Sphere:
    return Sphere(_v(center, "sphere center"), float(radius))


def cone(p0, r0, p1, r1, open: bool = False) -> Cone:  # noqa: A002 (POV-Ray's keyword)
    """A cone from radius ``r0`` at ``p0`` to ``r1`` at ``p1`` (either radius may be 0)."""
    return Cone(_v(p0, "cone p0"), float(r0), _v(p1, "cone p1"), float(r1), bool(open))


def cylinder(p0, p1, radius, open: bool = False) -> Cone:  # noqa: A002
    """POV-Ray's ``cylinder {p0, p1, radius}``: a cone with equal radii."""
    r = float(radius)
    return Cone(_v(p0, "cylinder p0"), r, _v(p1, "cylinder p1"), r, bool(open))


def disc(center, normal, radius, hole=0.0) -> Disc:
    return Disc(_v(center, "disc center"), _v(normal, "disc normal"), float(radius),
                float(hole))


def box(lo, hi) -> Box:
    """An axis-aligned box between two corners (in any order, as POV-Ray)."""
    return Box(_v(lo, "box corner"), _v(hi, "box corner"))


def plane(normal, offset=0.0) -> Plane:
    return Plane(_v(normal, "plane normal"), float(offset))
