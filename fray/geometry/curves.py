"""Parametric curves as closures, with the paper's constructors and lifted arithmetic.

A `Curve` wraps a plain function t -> point (section 3.2 of the paper): the
constructors return closures, and `+ - *` on curves build new closures
(section 3.4), so `c1 + c2` is the curve t -> c1(t) + c2(t).  Every function
here is written with fray's polymorphic math, so one definition runs on a float,
on a NumPy array of parameters (vectorised sampling) and under tracing (exact
derivatives and numba evaluation).
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from fray.expr.diff import derivative as _dexpr
from fray.expr.functions import clamp, cos, floor, ge, mod, select, sin
from fray.expr.kernels import eval_points
from fray.expr.node import is_expr, substitute, var
from fray.expr.tape import compile_tape
from fray.expr.trace import describe, trace_vector
from fray.expr.vec import Vec, angle_radians, as_vec3
from fray.expr.vec import rotate as _vrotate

__all__ = [
    "Curve", "as_points", "segment", "quad", "cubic", "catrom", "piecewise", "polyline",
    "square", "circle", "spiral", "helix", "torus_knot", "on_surface", "translate", "rotate",
    "scale", "transl1", "crotate", "derivative",
]

TWO_PI = 2.0 * math.pi


def as_points(v, shape, who: str) -> np.ndarray:
    """A returned point (Vec, tuple or (3, ...) array) as a (*shape, 3) float array.

    Why: a curve or surface that returns the wrong thing should fail here, with its
    name, not deep inside a mesh or a numba kernel.
    """
    try:
        comps = tuple(v)
    except TypeError:
        raise ValueError(f"{who} returned {type(v).__name__}, expected a 3-vector") from None
    if len(comps) != 3:
        raise ValueError(f"{who} returned {len(comps)} components, expected a 3-vector")
    try:
        arrs = [np.asarray(c, dtype=np.float64) for c in comps]
        out = np.stack(np.broadcast_arrays(*arrs, np.empty(shape))[:3], axis=-1)
    except (TypeError, ValueError):
        out = None
    if out is None or out.shape != (*tuple(shape), 3):
        raise ValueError(f"{who} returned components of shapes {[np.shape(c) for c in comps]} "
                         f"for parameters of shape {tuple(shape)}; expected one number each")
    return out


def _vec3(p, who: str) -> Vec:
    """A finite numeric 3-vector (knots, axes, offsets) as a Vec of floats."""
    return Vec(*(float(c) for c in as_vec3(p, who)))


def _axis(ax, who: str) -> Vec:
    a = _vec3(ax, f"{who}: axis")
    if math.sqrt(a.x * a.x + a.y * a.y + a.z * a.z) == 0.0:
        raise ValueError(f"{who}: the axis has zero length")
    return a


class Lifted:
    """A point function of k parameters with arithmetic lifted onto functions.

    Shared by `Curve` (k = 1) and `Surface` (k = 2): `f + g` is x -> f(x) + g(x),
    and numbers or vectors act as constant functions.
    """

    __slots__ = ()
    __array_ufunc__ = None  # make NumPy defer to our reflected operators

    def __call__(self, *args):
        v = self.fn(*args)
        if isinstance(v, Vec):
            return v
        try:
            return Vec(v)
        except (TypeError, ValueError):
            n = len(v) if hasattr(v, "__len__") else type(v).__name__
            kind = type(self).__name__.lower()
            raise ValueError(f"{kind} {self.name!r} returned {n} components, expected a "
                             "3-vector") from None

    def _like(self, fn, name, other=None):  # pragma: no cover - overridden
        raise NotImplementedError

    def map(self, fn, name=None):
        """The object whose points are fn(point): a deformation (the paper's `deform`)."""
        return self._like(lambda *a: Vec.of(fn(self(*a))), name or self.name)

    def _operand(self, o, scalar_ok: bool):
        if isinstance(o, Lifted) or callable(o):
            return o
        if isinstance(o, numbers.Real) or is_expr(o):
            if not scalar_ok:
                raise TypeError(f"cannot add a number to {self.name!r}: add a vector")
            return lambda *a: o
        v = _vec3(o, f"operand of {self.name!r}")
        return lambda *a: v

    def _bin(self, o, op, sym, scalar_ok, swap=False):
        g = self._operand(o, scalar_ok)
        gname = o.name if isinstance(o, Lifted) else type(o).__name__
        name = f"({gname} {sym} {self.name})" if swap else f"({self.name} {sym} {gname})"
        if swap:
            return self._like(lambda *a: Vec.of(op(g(*a), self(*a))), name, o)
        return self._like(lambda *a: Vec.of(op(self(*a), g(*a))), name, o)

    def __add__(self, o):
        return self._bin(o, lambda a, b: Vec.of(a) + b, "+", False)

    __radd__ = __add__

    def __sub__(self, o):
        return self._bin(o, lambda a, b: Vec.of(a) - b, "-", False)

    def __rsub__(self, o):
        return self._bin(o, lambda a, b: Vec.of(a) - b, "-", False, swap=True)

    def __mul__(self, o):  # a point times a scalar, a vector (componentwise) or a function
        return self._bin(o, lambda a, b: a * b, "*", True)

    __rmul__ = __mul__

    def __truediv__(self, o):
        return self._bin(o, lambda a, b: a / b, "/", True)

    def __neg__(self):
        return self._like(lambda *a: -self(*a), f"-{self.name}")

    def __pos__(self):
        return self


class Curve(Lifted):
    """A curve t -> point on `domain` (t0, t1); `closed` when c(t0) == c(t1).

    Call it with a float, an array of t or a traced value; `points(t)` gives an
    (..., 3) array.  `creases` are the t where the tangent jumps (polygon corners),
    so that meshes get sharp edges there.
    """

    __slots__ = ("fn", "domain", "closed", "name", "creases", "_cache")

    def __init__(self, fn, domain=(0.0, 1.0), closed=False, name=None, creases=()):
        if not callable(fn):
            raise TypeError(f"Curve needs a function of t, got {type(fn).__name__}")
        t0, t1 = (float(x) for x in domain)
        if not (math.isfinite(t0) and math.isfinite(t1)) or t0 == t1:
            raise ValueError(f"curve {name or describe(fn)!r}: empty or non-finite domain "
                             f"{tuple(domain)}")
        self.fn, self.domain, self.closed = fn, (t0, t1), bool(closed)
        self.name = name or describe(fn)
        self.creases = tuple(sorted({float(c) for c in creases}))
        self._cache = {}

    def __repr__(self):
        return f"Curve({self.name!r}, domain={self.domain}, closed={self.closed})"

    def _like(self, fn, name, other=None):
        closed, creases = self.closed, self.creases
        if isinstance(other, Curve):
            closed, creases = closed and other.closed, creases + other.creases
        return Curve(fn, self.domain, closed, name, creases)

    def points(self, t) -> np.ndarray:
        """Points at an array of t, as an (*t.shape, 3) float array."""
        t = np.asarray(t, dtype=np.float64)
        return as_points(self(t), t.shape, f"curve {self.name!r}")

    def sample(self, n: int = 100) -> np.ndarray:
        """n points evenly spaced in t over the domain, (n, 3)."""
        return self.points(np.linspace(*self.domain, int(n)))

    def unit(self) -> Curve:
        """The same curve reparametrised onto [0, 1]."""
        t0, t1 = self.domain
        return Curve(lambda u: self(u * (t1 - t0) + t0), (0.0, 1.0), self.closed, self.name,
                     [(c - t0) / (t1 - t0) for c in self.creases])


# -- the paper's constructors -----------------------------------------------------------


def segment(p0, p1) -> Curve:
    """The straight line through p0 (t = 0) and p1 (t = 1): the paper's `sg`."""
    p0, p1 = _vec3(p0, "segment: p0"), _vec3(p1, "segment: p1")
    d = p1 - p0

    def sg(t):
        return p0 + d * t

    return Curve(sg, (0.0, 1.0), name="segment")


def quad(pm, p0, p1) -> Curve:
    """The parabola through pm, p0, p1 at t = -1, 0, 1 (the paper's quad)."""
    pm, p0, p1 = (_vec3(p, f"quad: {n}") for p, n in ((pm, "pm"), (p0, "p0"), (p1, "p1")))
    a, b = (p1 - pm) * 0.5, (p1 + pm) * 0.5 - p0

    def q(t):
        return p0 + (a + b * t) * t  # p_0 + t*(a + b*t), vector on the left for tracing

    return Curve(q, (-1.0, 1.0), name="quad")


def cubic(pm, p0, p1, p2) -> Curve:
    """The cubic from p0 (t = 0) to p1 (t = 1): the quads on (pm, p0, p1) and (p0, p1, p2)
    blended linearly, so its end tangents are Catmull-Rom's (p1 - pm)/2 and (p2 - p0)/2."""
    q0, q1 = quad(pm, p0, p1), quad(p0, p1, p2)

    def c(t):
        return q0(t) * (1 - t) + q1(t - 1) * t

    return Curve(c, (0.0, 1.0), name="cubic")


def piecewise(pieces, closed=False, name="piecewise", creases=()) -> Curve:
    """Curve on [0, n] running piece k (a function of u in [0, 1]) for t in [k, k + 1].

    The paper picks the piece with `int(t)`; that cannot run on arrays or traced t,
    so k = floor(t) here and the choice is a `select` chain when traced, a masked
    evaluation (each piece on its own t's only) on arrays.
    """
    pieces = list(pieces)
    n = len(pieces)
    if n == 0:
        raise ValueError(f"{name}: no pieces")

    def f(t):
        if closed:
            t = mod(t, float(n))
        k = clamp(floor(t), 0.0, float(n - 1))
        u = t - k
        if is_expr(t):
            out = Vec.of(pieces[0](u))
            for i in range(1, n):
                c, p = ge(k, float(i)), Vec.of(pieces[i](u))
                out = Vec(*(select(c, a, b) for a, b in zip(p, out, strict=True)))
            return out
        if np.ndim(t) == 0:
            return Vec.of(pieces[int(k)](u))
        k, u = np.asarray(k, dtype=np.int64), np.asarray(u)
        out = np.empty((*u.shape, 3))
        for i in range(n):
            m = k == i
            if m.any():
                out[m] = as_points(pieces[i](u[m]), u[m].shape, f"{name} piece {i}")
        return Vec(out[..., 0], out[..., 1], out[..., 2])

    return Curve(f, (0.0, float(n)), closed, name, creases)


def catrom(points, closed=False) -> Curve:
    """Catmull-Rom spline through `points` (t = k at points[k]): cubics over a point list.

    Open splines get the paper's end knots, extrapolated by a quad through the
    three end points; closed ones wrap around.
    """
    lp = [_vec3(p, f"catrom: point {i}") for i, p in enumerate(points)]
    if len(lp) < 3:
        raise ValueError(f"catrom needs at least 3 points, got {len(lp)}")
    if closed:
        lp = [lp[-1], *lp, lp[0], lp[1]]
    else:
        pm = quad(lp[2], lp[1], lp[0])(2.0)
        pp = quad(lp[-3], lp[-2], lp[-1])(2.0)
        lp = [pm, *lp, pp]
    fp = [cubic(lp[n], lp[n + 1], lp[n + 2], lp[n + 3]) for n in range(len(lp) - 3)]
    return piecewise(fp, closed, "catrom")


def polyline(points, closed=False) -> Curve:
    """Straight segments through `points`, segment k for t in [k, k + 1]."""
    lp = [_vec3(p, f"polyline: point {i}") for i, p in enumerate(points)]
    if len(lp) < 2:
        raise ValueError(f"polyline needs at least 2 points, got {len(lp)}")
    ends = [*lp, lp[0]] if closed else lp
    segs = [segment(a, b) for a, b in zip(ends[:-1], ends[1:], strict=True)]
    corners = range(0 if closed else 1, len(segs))
    return piecewise(segs, closed, "polyline", [float(k) for k in corners])


def square(side=1.0) -> Curve:
    """A square of the given side in the xy plane, centred, counter-clockwise; t in [0, 4]."""
    h = 0.5 * float(side)
    if not h > 0:
        raise ValueError(f"square: side must be positive, got {side!r}")
    c = polyline([(h, -h, 0.0), (h, h, 0.0), (-h, h, 0.0), (-h, -h, 0.0)], closed=True)
    return Curve(c.fn, c.domain, True, "square", c.creases)


def circle(r=1.0) -> Curve:
    """Circle of radius r in the xy plane, t in [0, 2 pi]."""
    r = float(r)

    def f(t):
        return Vec(r * cos(t), r * sin(t), 0.0)

    return Curve(f, (0.0, TWO_PI), True, "circle")


def spiral(r, dz) -> Curve:
    """The paper's spiral: radius r about z, rising dz per radian; t in [0, 2 pi]."""
    r, dz = float(r), float(dz)

    def f(t):
        return Vec(r * cos(t), r * sin(t), dz * t)

    return Curve(f, (0.0, TWO_PI), False, "spiral")


def helix(r, pitch, turns=1.0) -> Curve:
    """A spiral rising `pitch` per turn, for `turns` turns."""
    c = spiral(r, float(pitch) / TWO_PI)
    return Curve(c.fn, (0.0, TWO_PI * float(turns)), False, "helix")


def torus_knot(p, q, R=2.0, r=1.0) -> Curve:
    """(p, q) torus knot: p turns about the z axis, q around the tube; t in [0, 2 pi]."""
    p, q, R, r = float(p), float(q), float(R), float(r)

    def f(t):
        w = R + r * cos(q * t)
        return Vec(w * cos(p * t), w * sin(p * t), r * sin(q * t))

    return Curve(f, (0.0, TWO_PI), True, f"torus_knot({p:g},{q:g})")


def on_surface(surface, u_of_t, v_of_t, domain=(0.0, TWO_PI), closed=None, name=None) -> Curve:
    """The curve t -> surface(u(t), v(t)): a path through a surface's parameter domain.

    The paper's knot is on_surface(torus(R, r), lambda t: 2/3 * t, lambda t: t,
    (0, 6 pi)).  `closed=None` compares the end points.
    """

    def f(t):
        return surface(u_of_t(t), v_of_t(t))

    c = Curve(f, domain, False, name or f"on_surface({getattr(surface, 'name', 'surface')})")
    if closed is None:
        a = c.points(np.array(c.domain))
        closed = bool(np.linalg.norm(a[0] - a[1]) <= 1e-9 * (1.0 + np.abs(a).max()))
    return Curve(f, c.domain, closed, c.name)


# -- transform combinators (curves and surfaces alike) ---------------------------------


def translate(obj, v):
    """obj moved by the vector v (a Curve, a Surface or a point)."""
    v = _vec3(v, "translate: offset")
    if isinstance(obj, Lifted):
        return obj.map(lambda p: p + v)
    return Vec.of(obj) + v


def rotate(obj, axis, angle=None, *, radians=None):
    """obj rotated about `axis` (through the origin) by `angle` degrees (or `radians=`)."""
    axis = _axis(axis, f"rotate({getattr(obj, 'name', 'point')})")
    rad = angle_radians(angle, radians, "rotate")
    if isinstance(obj, Lifted):
        return obj.map(lambda p: _vrotate(p, axis, radians=rad))
    return _vrotate(obj, axis, radians=rad)



def scale(obj, k):
    """obj scaled about the origin by k (a number, or a 3-vector for per-axis factors)."""
    if not isinstance(k, numbers.Real):
        k = _vec3(k, "scale: factors")
    if isinstance(obj, Lifted):
        return obj.map(lambda p: p * k)
    return Vec.of(obj) * k


def transl1(cv, ax, a) -> Curve:
    """The paper's transl1: cv translated by a along the axis ax."""
    ax = _vec3(ax, "transl1: axis")

    def f(t):
        return ax * a + cv(t)

    return Curve(f, cv.domain, cv.closed, getattr(cv, "name", None), cv.creases)


def crotate(cv, ax, angle=None, *, radians=None) -> Curve:
    """The paper's crotate: cv rotated about the axis ax by `angle` degrees (or `radians=`)."""
    ax = _axis(ax, f"crotate({getattr(cv, 'name', 'curve')})")
    rad = angle_radians(angle, radians, "crotate")

    def f(t):
        return _vrotate(cv(t), ax, radians=rad)

    return Curve(f, cv.domain, cv.closed, getattr(cv, "name", None), cv.creases)


# -- exact derivatives -------------------------------------------------------------------


def derivative(curve: Curve) -> Curve:
    """The derivative curve t -> c'(t), exact: traced once, differentiated symbolically.

    The result evaluates through a numba tape on numbers and arrays and stays
    traceable (so derivative(derivative(c)) works).  A curve that cannot be traced
    (math/numpy functions, `int(t)`, `if` on t) raises a TypeError saying why.
    """
    tv = curve if isinstance(curve, Curve) else Curve(curve)
    cached = tv._cache.get("derivative")
    if cached is not None:
        return cached
    tvar = var("t")
    try:
        exprs = trace_vector(tv, (tvar,))
    except Exception as e:  # noqa: BLE001 - any failure means "not traceable"
        raise TypeError(
            f"derivative({tv.name!r}): the curve cannot be traced ({e}). Write it with "
            "fray's math functions (fray.expr.sin, floor, select, ...) instead of math, "
            "numpy, int() or `if` on t."
        ) from None
    dexprs = _dexpr(list(exprs), "t")
    tape = compile_tape(dexprs, variables=("t",))

    def d(t):
        if is_expr(t):
            return Vec(*substitute(dexprs, {"t": t}))
        ta = np.asarray(t, dtype=np.float64)
        out = eval_points(tape, ta.reshape(1, -1))
        if ta.ndim == 0:
            return Vec(*(float(x) for x in out[:, 0]))
        return Vec(*(out[i].reshape(ta.shape) for i in range(3)))

    res = Curve(d, tv.domain, tv.closed, f"d/dt {tv.name}")
    tv._cache["derivative"] = res
    return res
