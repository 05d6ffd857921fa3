"""Constructive solid geometry on fields: min/max, and Rvachev's R-functions.

fray's fields are negative inside, so union is min and intersection is max.
Rvachev's R-functions are usually written for fields that are *positive*
inside (Pasko et al.), where the R-conjunction is F1 + F2 - sqrt(F1² + F2²).
Flipping the sign of both fields and of the result turns that conjunction into
a union for negative-inside fields, which is the formula the paper gives:

    r_union(F1, F2)        = F1 + F2 - sqrt(F1² + F2²)       (<= 0 iff min <= 0)
    r_intersection(F1, F2) = F1 + F2 + sqrt(F1² + F2²)       (<= 0 iff max <= 0)

and the R_alpha family, alpha in (-1, 1] (alpha = 0 above, alpha = 1 gives min/max):

    r_union_alpha = (F1 + F2 - sqrt(F1² + F2² - 2 alpha F1 F2)) / (1 + alpha)

Unlike min/max these are smooth away from F1 = F2 = 0, which blends build on.
"""

from __future__ import annotations

from fray import expr as fe

from .field import Field, as_field, box_intersection, box_union

__all__ = ["union", "intersection", "difference", "complement", "r_union", "r_intersection",
           "r_difference"]


def _fields(fs, what):
    if not fs:
        raise ValueError(f"{what} needs at least one field")
    return [as_field(f, f"each argument of {what}") for f in fs]


def _names(fs):
    head = ", ".join(f.name for f in fs[:6])
    return head if len(fs) <= 6 else f"{head}, ... {len(fs) - 6} more"


def _flat(op, fs):
    """Splice the parts of nested unions (intersections) into one variadic one.

    `reduce(operator.or_, parts)` and recursive scenes build deep chains; flat,
    they trace and bound without deep Python recursion.
    """
    out = []
    for f in fs:
        parts = f._parts
        out.extend(parts[1] if parts is not None and parts[0] == op else (f,))
    return out


def _variadic(op, given):
    fs = _flat(op, given)
    reduce_, boxes = (fe.min, box_union) if op == "union" else (fe.max, box_intersection)

    def f(x, y, z):
        return reduce_(*(g(x, y, z) for g in fs))

    res = Field(f, lambda: boxes(g.bounds for g in fs), f"{op}({_names(fs)})")
    object.__setattr__(res, "_parts", (op, tuple(fs)))
    return res


def union(*fields) -> Field:
    """Points inside any field: min(F1, F2, ...)."""
    fs = _fields(fields, "union")
    return fs[0] if len(fs) == 1 else _variadic("union", fs)


def intersection(*fields) -> Field:
    """Points inside every field: max(F1, F2, ...)."""
    fs = _fields(fields, "intersection")
    return fs[0] if len(fs) == 1 else _variadic("intersection", fs)


def difference(a, *others) -> Field:
    """Points inside `a` and outside every other field: max(A, -B, -C, ...)."""
    fs = _fields((a, *others), "difference")
    if len(fs) == 1:
        return fs[0]
    a, rest = fs[0], fs[1:]

    def f(x, y, z):
        return fe.max(a(x, y, z), *(-g(x, y, z) for g in rest))

    return Field(f, lambda: a.bounds, f"difference({_names(fs)})")


def complement(a) -> Field:
    """Everything outside `a`: -A (unbounded)."""
    a = as_field(a)

    def f(x, y, z):
        return -a(x, y, z)

    return Field(f, None, f"complement({a.name})")


def _check_alpha(alpha):
    alpha = float(alpha)
    if not -1.0 < alpha <= 1.0:
        raise ValueError(f"the R-function parameter alpha must be in (-1, 1], got {alpha}")
    return alpha


def _r_root(a, b, alpha):
    if alpha == 0.0:
        return fe.sqrt(a * a + b * b)
    # clamped: rounding may push the (mathematically non-negative) radicand below 0
    return fe.sqrt(fe.max(a * a + b * b - (2.0 * alpha) * a * b, 0.0))


def _r_scale(v, alpha):
    return v if alpha == 0.0 else v * (1.0 / (1.0 + alpha))


def r_union(f1, f2, alpha=0.0) -> Field:
    """Rvachev union (F1 + F2 - sqrt(F1² + F2² - 2 alpha F1 F2)) / (1 + alpha), negative inside.

    Its sign is exactly that of min(F1, F2), so the solid is the union; the
    value is smooth except where both fields vanish.
    """
    alpha = _check_alpha(alpha)
    a, b = as_field(f1), as_field(f2)

    def f(x, y, z):
        u, v = a(x, y, z), b(x, y, z)
        return _r_scale(u + v - _r_root(u, v, alpha), alpha)

    return Field(f, lambda: box_union([a.bounds, b.bounds]), f"r_union({a.name}, {b.name})")


def r_intersection(f1, f2, alpha=0.0) -> Field:
    """Rvachev intersection (F1 + F2 + sqrt(F1² + F2² - 2 alpha F1 F2)) / (1 + alpha)."""
    alpha = _check_alpha(alpha)
    a, b = as_field(f1), as_field(f2)

    def f(x, y, z):
        u, v = a(x, y, z), b(x, y, z)
        return _r_scale(u + v + _r_root(u, v, alpha), alpha)

    return Field(f, lambda: box_intersection([a.bounds, b.bounds]),
                 f"r_intersection({a.name}, {b.name})")


def r_difference(f1, f2, alpha=0.0) -> Field:
    """Rvachev difference: the R-intersection of F1 with the complement of F2."""
    a, b = as_field(f1), as_field(f2)
    res = r_intersection(a, complement(b), alpha)
    return Field(res.fn, lambda: a.bounds, f"r_difference({a.name}, {b.name})")
