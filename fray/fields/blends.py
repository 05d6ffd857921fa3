"""Blends: unions and intersections with a smooth fillet where the surfaces meet.

Three families, as in the paper (sec. 2.3) and current practice:

- Ricci: f = (f1^-k + f2^-k)^(-1/k) on fields whose surface value is 1 (inside
  < 1), which is how the paper's POV-Ray `Blend` macro uses it (g = F + 1).
  `paper_blend` is that macro verbatim; note that its final `+ 1` puts the
  surface at F = 2 (inside below 2), i.e. POV-Ray `threshold 2`; `blend` is the
  same construction returned as a negative-inside field (surface at 0).
- Rvachev union plus a bump a0 / (1 + (F1/a1)² + (F2/a2)²) (or a Gaussian)
  that matters only near both surfaces.  With negative-inside fields the bump
  is *subtracted*, so a0 > 0 adds material in the crease (a fillet) and a0 < 0
  cuts a groove.
- smooth minimum (polynomial or exponential) of radius k: keeps a distance
  bound a distance bound.
"""

from __future__ import annotations

import math

from fray import expr as fe

from .csg import r_intersection, r_union
from .field import Field, as_field, box_intersection

__all__ = ["paper_blend", "ricci", "blend", "bump_union", "bump_intersection",
           "bump_difference", "gauss_union", "gauss_intersection", "gauss_difference",
           "smooth_union", "smooth_intersection", "smooth_difference", "exp_union",
           "exp_intersection", "exp_difference"]

def _k(k, what="blend") -> float:
    k = float(k)
    if not (k > 0.0 and math.isfinite(k)):
        raise ValueError(f"{what} parameter k must be > 0, got {k}")
    return k


def paper_blend(f1, f2, k) -> Field:
    """The paper's POV-Ray macro, literally: pow(pow(f1+1, -k) + pow(f2+1, -k), -1/k) + 1.

    Its surface is where the value is 2 and inside is below 2 (POV-Ray needs
    `threshold 2`); `threshold(paper_blend(...), 2)` or `blend` give fray's
    negative-inside form.  Like the macro, it expects f >= -1 (as the paper's
    cylinders y²+z²-1 are).
    """
    a, b, k = as_field(f1), as_field(f2), _k(k)

    def f(x, y, z):
        g1 = a(x, y, z) + 1.0
        g2 = b(x, y, z) + 1.0
        return fe.pow(fe.pow(g1, -k) + fe.pow(g2, -k), -1.0 / k) + 1.0

    return Field(f, None, f"paper_blend({a.name}, {b.name}, {k:g})")


def ricci(g1, g2, k) -> Field:
    """Ricci's blended union (g1^-k + g2^-k)^(-1/k) of fields whose surface value is 1.

    Inputs and result are > 0 with inside < 1; larger k blends less.  Values
    below 0 are clamped to 0 (deep inside: the power of a negative is undefined).
    """
    a, b, k = as_field(g1), as_field(g2), _k(k)

    def f(x, y, z):
        p1 = fe.pow(fe.max(a(x, y, z), 0.0), -k)
        p2 = fe.pow(fe.max(b(x, y, z), 0.0), -k)
        return fe.pow(p1 + p2, -1.0 / k)

    return Field(f, None, f"ricci({a.name}, {b.name}, {k:g})")


def blend(f1, f2, k) -> Field:
    """The paper's Blend(f1, f2, k) as a negative-inside field: ricci(f1 + 1, f2 + 1, k) - 1.

    Same surface as `paper_blend` (where Ricci's value is 1), same interior.
    """
    a, b, k = as_field(f1), as_field(f2), _k(k)
    r = ricci(lambda x, y, z: a(x, y, z) + 1.0, lambda x, y, z: b(x, y, z) + 1.0, k)

    def f(x, y, z):
        return r(x, y, z) - 1.0

    return Field(f, None, f"blend({a.name}, {b.name}, {k:g})")


def _scales(a1, a2):
    a1, a2 = float(a1), float(a2)
    if a1 == 0.0 or a2 == 0.0:
        raise ValueError("bump widths a1, a2 must be non-zero")
    return a1, a2


def _bumped(kind, base, a, b, a0, a1, a2, sign, gaussian):
    a0 = float(a0)
    a1, a2 = _scales(a1, a2)

    def f(x, y, z):
        u, v = a(x, y, z) * (1.0 / a1), b(x, y, z) * (1.0 / a2)
        if gaussian:
            bump = fe.exp(-(u * u) - v * v)
        else:
            bump = 1.0 / (1.0 + u * u + v * v)
        return base(x, y, z) + (sign * a0) * bump

    bounds = (lambda: box_intersection([a.bounds, b.bounds])) if sign > 0 and a0 >= 0 else None
    return Field(f, bounds, f"{kind}({a.name}, {b.name}, {a0:g})")


def bump_union(f1, f2, a0, a1=1.0, a2=1.0) -> Field:
    """R-union minus a0 / (1 + (F1/a1)² + (F2/a2)²): a0 > 0 fills the crease."""
    a, b = as_field(f1), as_field(f2)
    return _bumped("bump_union", r_union(a, b), a, b, a0, a1, a2, -1.0, False)


def bump_intersection(f1, f2, a0, a1=1.0, a2=1.0) -> Field:
    """R-intersection plus a0 / (1 + (F1/a1)² + (F2/a2)²): a0 > 0 rounds the edge off."""
    a, b = as_field(f1), as_field(f2)
    return _bumped("bump_intersection", r_intersection(a, b), a, b, a0, a1, a2, 1.0, False)


def _rimmed_difference(kind, intersect, f1, f2, a0, a1, a2) -> Field:
    """F1 minus F2 as intersect(F1, -F2): inside F1's box while the bump only removes."""
    a, b = as_field(f1), as_field(f2)
    res = intersect(a, -b, a0, a1, a2)
    return Field(res.fn, (lambda: a.bounds) if float(a0) >= 0 else None,
                 f"{kind}({a.name}, {b.name}, {float(a0):g})")


def bump_difference(f1, f2, a0, a1=1.0, a2=1.0) -> Field:
    """F1 minus F2 with a rounded rim: bump_intersection(F1, -F2)."""
    return _rimmed_difference("bump_difference", bump_intersection, f1, f2, a0, a1, a2)


def gauss_union(f1, f2, a0, a1=1.0, a2=1.0) -> Field:
    """R-union minus a Gaussian bump a0 exp(-(F1/a1)² - (F2/a2)²)."""
    a, b = as_field(f1), as_field(f2)
    return _bumped("gauss_union", r_union(a, b), a, b, a0, a1, a2, -1.0, True)


def gauss_intersection(f1, f2, a0, a1=1.0, a2=1.0) -> Field:
    """R-intersection plus a Gaussian bump a0 exp(-(F1/a1)² - (F2/a2)²)."""
    a, b = as_field(f1), as_field(f2)
    return _bumped("gauss_intersection", r_intersection(a, b), a, b, a0, a1, a2, 1.0, True)


def gauss_difference(f1, f2, a0, a1=1.0, a2=1.0) -> Field:
    """F1 minus F2 with a Gaussian-rounded rim: gauss_intersection(F1, -F2)."""
    return _rimmed_difference("gauss_difference", gauss_intersection, f1, f2, a0, a1, a2)


def _smin_poly(u, v, k):
    h = fe.clamp(0.5 + (0.5 / k) * (v - u), 0.0, 1.0)
    return v + (u - v) * h - k * h * (1.0 - h)


def _smin_exp(u, v, k):
    m = fe.min(u, v)  # shifted so neither exponential overflows
    return m - k * fe.log(fe.exp((m - u) * (1.0 / k)) + fe.exp((m - v) * (1.0 / k)))


def _smooth(kind, smin, f1, f2, k, mode):
    a, b, k = as_field(f1), as_field(f2), _k(k, kind)
    sb = -1.0 if mode == "difference" else 1.0

    if mode == "union":
        def f(x, y, z):
            return smin(a(x, y, z), b(x, y, z), k)
        bounds = None  # the fillet grows the solid by up to k/4 (k log 2), in F's units
    else:
        def f(x, y, z):
            return -smin(-a(x, y, z), -(sb * b(x, y, z)), k)
        bounds = (lambda: a.bounds) if mode == "difference" else (
            lambda: box_intersection([a.bounds, b.bounds]))
    return Field(f, bounds, f"{kind}({a.name}, {b.name}, {k:g})")


def smooth_union(f1, f2, k) -> Field:
    """Polynomial smooth minimum of blend radius k (Quilez); min where |F1 - F2| >= k."""
    return _smooth("smooth_union", _smin_poly, f1, f2, k, "union")


def smooth_intersection(f1, f2, k) -> Field:
    """Polynomial smooth maximum: -smooth_union(-F1, -F2, k)."""
    return _smooth("smooth_intersection", _smin_poly, f1, f2, k, "intersection")


def smooth_difference(f1, f2, k) -> Field:
    """F1 minus F2 with a fillet of radius k: smooth maximum of F1 and -F2."""
    return _smooth("smooth_difference", _smin_poly, f1, f2, k, "difference")


def exp_union(f1, f2, k) -> Field:
    """Exponential smooth minimum -k log(exp(-F1/k) + exp(-F2/k)) (never exactly min)."""
    return _smooth("exp_union", _smin_exp, f1, f2, k, "union")


def exp_intersection(f1, f2, k) -> Field:
    """Exponential smooth maximum."""
    return _smooth("exp_intersection", _smin_exp, f1, f2, k, "intersection")


def exp_difference(f1, f2, k) -> Field:
    """F1 minus F2, exponentially smoothed."""
    return _smooth("exp_difference", _smin_exp, f1, f2, k, "difference")
