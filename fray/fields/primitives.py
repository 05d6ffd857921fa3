"""Primitive solids as fields: exact signed distances where they exist.

Exact distances let offsets, shells and smooth blends keep their meaning (a
fillet radius is a length), so every primitive that has a closed-form distance
uses it; the ellipsoid (which has none) gets a proven 1-Lipschitz bound, and
the paper's algebraic shapes are kept literally for porting its scenes.
Parameters follow POV-Ray where it has the shape (sphere{center, r},
box{corner, corner}, cylinder{p0, p1, r}, cone{p0, r0, p1, r1}, torus{major, minor},
plane{normal, offset}), as the mesh and surface constructors of the same name do.
"""

from __future__ import annotations

import itertools
import math
import numbers

import numpy as np

from fray import expr as fe
from fray._compat import deprecated
from fray.expr.vec import as_vec3

from .field import Field

__all__ = ["sphere", "box", "cylinder", "infinite_cylinder", "capped_cylinder", "cone", "torus",
           "plane", "capsule", "ellipsoid", "slab", "extruded_square", "quadric_cylinder"]

_AXES = {"x": 0, "y": 1, "z": 2}


def _vec3(v, what) -> np.ndarray:
    """A 3-vector, or a number standing for (n, n, n)."""
    return as_vec3(v, what, scalar=True)


def _positive(v, what, allow_zero=False) -> float:
    v = float(v)
    if not math.isfinite(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        raise ValueError(f"{what} must be {'>= 0' if allow_zero else '> 0'}, got {v}")
    return v


def _unit(axis, what="axis") -> np.ndarray:
    if isinstance(axis, str):
        if axis not in _AXES:
            raise ValueError(f"{what} must be 'x', 'y', 'z' or a 3-vector, got {axis!r}")
        u = np.zeros(3)
        u[_AXES[axis]] = 1.0
        return u
    u = _vec3(axis, what)
    n = float(np.linalg.norm(u))
    if n == 0.0:
        raise ValueError(f"{what} has zero length")
    return u / n


def _aligned(u) -> int | None:
    """The index of the coordinate axis `u` points along (either way), else None."""
    for i in range(3):
        if abs(abs(u[i]) - 1.0) < 1e-15:
            return i
    return None


def _dot(c, p):
    """c . p for constant c, skipping zero terms so axis-aligned shapes trace small."""
    terms = [ci * pi for ci, pi in zip(c, p, strict=True) if ci != 0.0]
    if not terms:
        return 0.0
    s = terms[0]
    for t in terms[1:]:
        s = s + t
    return s


def _axial(x, y, z, origin, u):
    """(t, rho²): coordinate along the axis through `origin` with direction u, squared radius."""
    d = (x - origin[0], y - origin[1], z - origin[2])
    i = _aligned(u)
    if i is not None:
        a, b = (d[j] for j in range(3) if j != i)
        return d[i] * float(u[i]), a * a + b * b
    t = _dot(u, d)
    return t, fe.max(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - t * t, 0.0)


def _pos_length(*q):
    """|max(q, 0)|, written so its derivative is 0 (not 0/0) where every q <= 0."""
    s = 0.0
    for c in q:
        m = fe.max(c, 0.0)
        s = s + m * m
    return fe.sqrt(s)  # its derivative is 0 where s = 0 (see fray.expr.diff)


def _box_of(center, half):
    c, h = np.asarray(center, float), np.asarray(half, float)
    return tuple((c - h).tolist()), tuple((c + h).tolist())


def _disc_extent(u, r):
    """Half extent, per axis, of a disc of radius r perpendicular to u."""
    return r * np.sqrt(np.maximum(1.0 - u * u, 0.0))


def sphere(center=(0.0, 0.0, 0.0), radius=1.0) -> Field:
    """|p - c| - r; (center, radius) as POV-Ray's sphere{center, r} and the mesh sphere.

    The old order sphere(radius, center) is recognised by its number first and still
    works, with a DeprecationWarning.
    """
    if isinstance(center, numbers.Real):
        deprecated("fray.fields.sphere(radius, center): write sphere(center, radius)")
        old_center = (0.0, 0.0, 0.0) if isinstance(radius, numbers.Real) else radius
        center, radius = old_center, center
    r = _positive(radius, "sphere radius")
    c = _vec3(center, "sphere center")

    def f(x, y, z):
        dx, dy, dz = x - c[0], y - c[1], z - c[2]
        return fe.sqrt(dx * dx + dy * dy + dz * dz) - r

    return Field(f, _box_of(c, [r] * 3), f"sphere(r={r:g})")


def box(lo=(-1.0, -1.0, -1.0), hi=(1.0, 1.0, 1.0), radius=0.0) -> Field:
    """Axis-aligned box between corners `lo` and `hi`, edges rounded by `radius` (exact)."""
    lo, hi = _vec3(lo, "box corner"), _vec3(hi, "box corner")
    c, h = 0.5 * (lo + hi), 0.5 * np.abs(hi - lo)
    r = _positive(radius, "box rounding radius", allow_zero=True)
    if np.any(h <= 0.0) or r > h.min():
        raise ValueError(f"box needs distinct corners and radius <= half the smallest side, "
                         f"got {lo.tolist()}, {hi.tolist()}, radius={r}")
    b = h - r

    def f(x, y, z):
        q = [fe.abs(p - ci) - bi for p, ci, bi in zip((x, y, z), c, b, strict=True)]
        return _pos_length(*q) + fe.min(fe.max(*q), 0.0) - r

    return Field(f, _box_of(c, h), "box" if r == 0 else f"box(round={r:g})")


def infinite_cylinder(radius=1.0, axis="y", center=(0.0, 0.0, 0.0)) -> Field:
    """Infinite cylinder around the line through `center` along `axis`."""
    r = _positive(radius, "cylinder radius")
    u, c = _unit(axis), _vec3(center, "cylinder center")

    def f(x, y, z):
        _, rho2 = _axial(x, y, z, c, u)
        return fe.sqrt(rho2) - r

    return Field(f, None, f"infinite_cylinder(r={r:g})")


def cylinder(p0=(0.0, -1.0, 0.0), p1=(0.0, 1.0, 0.0), radius=1.0, *, axis=None,
             center=None) -> Field:
    """Cylinder from `p0` to `p1` with flat caps, POV-Ray's cylinder{p0, p1, r}; exact.

    Same arguments as the mesh `cylinder`.  The 0.1 infinite cylinder(radius, axis,
    center) is now `infinite_cylinder`; called that old way (a number first, or
    axis=/center=) it still gives the infinite one, with a DeprecationWarning.
    """
    if isinstance(p0, numbers.Real) or axis is not None or center is not None:
        deprecated("fray.fields.cylinder(radius, axis, center) is now infinite_cylinder(...)")
        return _old_cylinder(p0, p1, radius, axis, center)
    a, b = _vec3(p0, "cylinder end"), _vec3(p1, "cylinder end")
    r = _positive(radius, "cylinder radius")
    length = float(np.linalg.norm(b - a))
    if length == 0.0:
        raise ValueError("cylinder needs two distinct end points")
    u, half = (b - a) / length, 0.5 * length

    def f(x, y, z):
        t, rho2 = _axial(x, y, z, a, u)
        qx = fe.sqrt(rho2) - r
        qy = fe.abs(t - half) - half
        return _pos_length(qx, qy) + fe.min(fe.max(qx, qy), 0.0)

    e = _disc_extent(u, r)
    bounds = (tuple(np.minimum(a, b) - e), tuple(np.maximum(a, b) + e))
    return Field(f, bounds, f"cylinder(r={r:g})")


def _old_cylinder(p0, p1, radius, axis, center) -> Field:
    """0.1's cylinder(radius, axis, center), its positional arguments read from cylinder's."""
    if isinstance(p0, numbers.Real):  # cylinder(r), cylinder(r, axis), cylinder(r, axis, c)
        if axis is None and (isinstance(p1, str) or tuple(p1) != (0.0, 1.0, 0.0)):
            axis = p1
        if center is None and not isinstance(radius, numbers.Real):
            center = radius
        radius = p0
    return infinite_cylinder(radius, axis or "y", (0.0, 0.0, 0.0) if center is None else center)


def capped_cylinder(p0=(0.0, -1.0, 0.0), p1=(0.0, 1.0, 0.0), radius=1.0) -> Field:
    """Deprecated name of `cylinder` (which is now the capped one)."""
    deprecated("fray.fields.capped_cylinder is now cylinder(p0, p1, radius)")
    return cylinder(p0, p1, radius)


def cone(p0=(0.0, 0.0, 0.0), r0=1.0, p1=(0.0, 1.0, 0.0), r1=0.0) -> Field:
    """Capped cone (frustum) from radius r0 at p0 to r1 at p1, POV-Ray's cone{p0,r0,p1,r1}.

    Exact distance (Quilez's capped cone): the nearer of the caps and the side.
    """
    a, b = _vec3(p0, "cone end"), _vec3(p1, "cone end")
    ra = _positive(r0, "cone radius", allow_zero=True)
    rb = _positive(r1, "cone radius", allow_zero=True)
    if ra == 0.0 and rb == 0.0:
        raise ValueError("a cone needs a positive radius at one end at least")
    length = float(np.linalg.norm(b - a))
    if length == 0.0:
        raise ValueError("cone needs two distinct end points")
    u = (b - a) / length
    rba, baba = rb - ra, length * length
    k = rba * rba + baba

    def f(x, y, z):
        t, rho2 = _axial(x, y, z, a, u)
        rho = fe.sqrt(rho2)
        h = t * (1.0 / length)  # 0 at p0, 1 at p1
        cax = fe.max(rho - fe.select(fe.lt(h, 0.5), ra, rb), 0.0)
        cay = fe.abs(h - 0.5) - 0.5
        s = fe.clamp((rba * (rho - ra) + h * baba) * (1.0 / k), 0.0, 1.0)
        cbx = rho - ra - s * rba
        cby = h - s
        inside = fe.logical_and(fe.lt(cbx, 0.0), fe.lt(cay, 0.0))
        d2 = fe.min(cax * cax + cay * cay * baba, cbx * cbx + cby * cby * baba)
        return fe.select(inside, -1.0, 1.0) * fe.sqrt(d2)

    lo = np.minimum(a - _disc_extent(u, ra), b - _disc_extent(u, rb))
    hi = np.maximum(a + _disc_extent(u, ra), b + _disc_extent(u, rb))
    return Field(f, (tuple(lo), tuple(hi)), f"cone(r0={ra:g}, r1={rb:g})")


def torus(major=1.0, minor=0.25, axis="y", center=(0.0, 0.0, 0.0)) -> Field:
    """Torus around `axis` (ring radius `major`, tube radius `minor`); exact."""
    big = _positive(major, "torus major radius")
    small = _positive(minor, "torus minor radius")
    u, c = _unit(axis), _vec3(center, "torus center")

    def f(x, y, z):
        t, rho2 = _axial(x, y, z, c, u)
        q = fe.sqrt(rho2) - big
        return fe.sqrt(q * q + t * t) - small

    half = _disc_extent(u, big) + small
    return Field(f, _box_of(c, half), f"torus(R={big:g}, r={small:g})")


def plane(normal=(0.0, 1.0, 0.0), offset=0.0) -> Field:
    """Half-space n.p <= offset (n normalised), POV-Ray's plane{n, offset}; inside is below."""
    n, d = _unit(normal, "plane normal"), float(offset)

    def f(x, y, z):
        return _dot(n, (x, y, z)) - d

    return Field(f, None, "plane")


def capsule(p0=(0.0, -1.0, 0.0), p1=(0.0, 1.0, 0.0), radius=0.5) -> Field:
    """Points within `radius` of the segment p0-p1 (a cylinder with round caps); exact."""
    a, b = _vec3(p0, "capsule end"), _vec3(p1, "capsule end")
    r = _positive(radius, "capsule radius")
    ba = b - a
    baba = float(ba @ ba)

    def f(x, y, z):
        d = (x - a[0], y - a[1], z - a[2])
        if baba == 0.0:
            h = 0.0
        else:
            h = fe.clamp(_dot(ba / baba, d), 0.0, 1.0)
        e = [di - bi * h for di, bi in zip(d, ba, strict=True)]
        return fe.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) - r

    bounds = (tuple(np.minimum(a, b) - r), tuple(np.maximum(a, b) + r))
    return Field(f, bounds, f"capsule(r={r:g})")


def ellipsoid(radii=(1.0, 0.5, 0.25), center=(0.0, 0.0, 0.0)) -> Field:
    """Axis-aligned ellipsoid; a proven distance *bound* , not exact.

    The ellipsoid has no closed-form distance.  For every non-empty subset S of
    the axes, (|(p_i/r_i)_S| - 1) * min_S r_i is 1-Lipschitz and <= 0 on the
    ellipsoid (S = all axes: exactly inside it), so their maximum is a
    1-Lipschitz field whose solid is the ellipsoid; it is exact along the axes.
    """
    rad = _vec3(radii, "ellipsoid radii")
    if np.any(rad <= 0.0):
        raise ValueError(f"ellipsoid radii must be > 0, got {rad.tolist()}")
    c = _vec3(center, "ellipsoid center")
    if np.all(rad == rad[0]):
        return sphere(c, float(rad[0])).renamed(f"ellipsoid({rad[0]:g})")
    subsets = [s for k in (1, 2, 3) for s in itertools.combinations(range(3), k)]

    def f(x, y, z):
        q = [(p - ci) * (1.0 / ri) for p, ci, ri in zip((x, y, z), c, rad, strict=True)]
        terms = []
        for s in subsets:
            rmin = float(min(rad[i] for i in s))
            if len(s) == 1:
                terms.append(fe.abs(q[s[0]]) * rmin - rmin)
            else:
                n2 = q[s[0]] * q[s[0]]
                for i in s[1:]:
                    n2 = n2 + q[i] * q[i]
                terms.append((fe.sqrt(n2) - 1.0) * rmin)
        return fe.max(*terms)

    return Field(f, _box_of(c, rad), f"ellipsoid({', '.join(f'{r:g}' for r in rad)})")


def slab(axis="y", lo=-1.0, hi=1.0) -> Field:
    """The layer lo <= p.axis <= hi (infinite in the other directions); exact."""
    u = _unit(axis)
    lo, hi = float(lo), float(hi)
    if not hi > lo:
        raise ValueError(f"slab needs lo < hi, got {lo}, {hi}")
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)

    def f(x, y, z):
        return fe.abs(_dot(u, (x, y, z)) - mid) - half

    return Field(f, None, f"slab({lo:g}, {hi:g})")


def extruded_square(half=1.0) -> Field:
    """The paper's `bbox`: max(abs(x) - 1, abs(z) - 1), a square prism infinite along y.

    Not an exact distance outside its edges (it is the Chebyshev one), but
    1-Lipschitz.
    """
    h = _positive(half, "extruded square half side")

    def f(x, y, z):
        return fe.max(fe.abs(x) - h, fe.abs(z) - h)

    return Field(f, None, "extruded_square")


def quadric_cylinder(axis="x", radius=1.0) -> Field:
    """The paper's algebraic cylinder a² + b² - r² (its `axcyl`; `cylx` is axis 'x').

    Not a distance (its gradient grows with the distance from the axis), so no
    Lipschitz bound; kept for the paper's Ricci blend, which expects it.
    """
    i = _AXES.get(axis) if isinstance(axis, str) else None
    if i is None:
        raise ValueError(f"quadric_cylinder axis must be 'x', 'y' or 'z', got {axis!r}")
    r2 = _positive(radius, "cylinder radius") ** 2

    def f(x, y, z):
        a, b = (p for j, p in enumerate((x, y, z)) if j != i)
        return a * a + b * b - r2

    return Field(f, None, f"quadric_cylinder({axis})")
