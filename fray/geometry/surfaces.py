"""Parametric surfaces as closures: the paper's constructors and combinators.

A `Surface` wraps a function (s, t) -> point (section 3.3) and knows what the
tessellator needs beyond the function: its parameter ranges, which directions
are periodic (seams to weld) and which boundary rows collapse to a point
(poles).  Surfaces are built from curves (`revol`, `extrude`, `intpol`, `coons`,
`tube`) and from other surfaces (`deform`, lifted `+ - *`), as the paper does.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from fray._compat import deprecated
from fray.expr import AX, AZ, Vec, cross, dot, is_expr, normalize
from fray.expr import rotate as _vrotate
from fray.expr.trace import describe

from .curves import (
    TWO_PI,
    Curve,
    Lifted,
    _axis,
    _vec3,
    as_points,
    circle,
    crotate,
    derivative,
    transl1,
    translate,
)

__all__ = [
    "Surface", "revol", "extrude", "torus", "sphere", "intpol", "coons", "deform",
    "tube", "tube_frame", "POLES",
]

POLES = ("s0", "s1", "t0", "t1")  # boundary rows: s = s_range[0], s = s_range[1], ...


class Surface(Lifted):
    """A surface (s, t) -> point on s_range x t_range.

    `closed = (in_s, in_t)` marks periodic directions (the tessellator welds their
    seams); `poles` names boundary rows that are a single point (collapsed);
    `creases` are the s values where the surface has a sharp edge (a corner of
    its generating curve), which get split normals.
    """

    __slots__ = ("fn", "s_range", "t_range", "closed", "poles", "name", "creases", "_cache")

    def __init__(self, fn, s_range=(0.0, 1.0), t_range=(0.0, 1.0), closed=(False, False),
                 poles=(), name=None, creases=()):
        if not callable(fn):
            raise TypeError(f"Surface needs a function of (s, t), got {type(fn).__name__}")
        self.name = name or describe(fn)
        self.fn = fn
        self.s_range = _range(s_range, self.name, "s_range")
        self.t_range = _range(t_range, self.name, "t_range")
        self.closed = (bool(closed[0]), bool(closed[1]))
        bad = set(poles) - set(POLES)
        if bad:
            raise ValueError(f"surface {self.name!r}: unknown poles {sorted(bad)}, use {POLES}")
        self.poles = frozenset(poles)
        self.creases = tuple(sorted({float(c) for c in creases}))
        self._cache = {}

    def __repr__(self):
        return (f"Surface({self.name!r}, s_range={self.s_range}, t_range={self.t_range}, "
                f"closed={self.closed}, poles={sorted(self.poles)})")

    def _like(self, fn, name, other=None):
        closed, poles, creases = self.closed, self.poles, self.creases
        if isinstance(other, Surface):
            closed = (closed[0] and other.closed[0], closed[1] and other.closed[1])
            poles, creases = poles & other.poles, creases + other.creases
        return Surface(fn, self.s_range, self.t_range, closed, poles, name, creases)

    def points(self, s, t) -> np.ndarray:
        """Points on broadcast arrays of s and t, as an (..., 3) float array."""
        s, t = np.broadcast_arrays(np.asarray(s, dtype=np.float64),
                                   np.asarray(t, dtype=np.float64))
        return as_points(self(s, t), s.shape, f"surface {self.name!r}")


def _range(r, name, what):
    try:
        a, b = (float(x) for x in r)
    except (TypeError, ValueError):
        raise ValueError(f"surface {name!r}: {what} must be a pair of numbers, got {r!r}") from None
    if not (math.isfinite(a) and math.isfinite(b)) or a == b:
        raise ValueError(f"surface {name!r}: {what} {tuple(r)} is empty or not finite")
    return (a, b)


def _on_axis(cv, t, ax: Vec) -> bool:
    try:
        p = cv.points(np.float64(t))
    except Exception:  # noqa: BLE001 - detection is only a hint; tessellate re-checks
        return False
    k = np.array(tuple(ax)) / math.sqrt(dot(ax, ax))
    off = p - np.dot(p, k) * k
    return bool(np.linalg.norm(off) <= 1e-12 * (1.0 + np.linalg.norm(p)))


def revol(cv: Curve, ax) -> Surface:
    """Surface of revolution: the generator cv(s) rotated about ax by phi in [0, 2 pi]."""
    ax = _axis(ax, f"revol({cv.name!r})")

    def f(s, phi):
        return _vrotate(cv(s), ax, radians=phi)

    poles = () if cv.closed else tuple(
        p for p, t in zip(("s0", "s1"), cv.domain, strict=True) if _on_axis(cv, t, ax))
    return Surface(f, cv.domain, (0.0, TWO_PI), (cv.closed, True), poles, f"revol({cv.name})",
                   cv.creases)


def extrude(cv: Curve, ax) -> Surface:
    """Generalised cylinder: cv(s) moved by t * ax for t in [0, 1]."""
    ax = _axis(ax, f"extrude({cv.name!r})")

    def f(s, t):
        return ax * t + cv(s)

    return Surface(f, cv.domain, (0.0, 1.0), (cv.closed, False), (), f"extrude({cv.name})",
                   cv.creases)


def torus(major=2.0, minor=1.0) -> Surface:
    """The paper's torus(rr, r) about z: a circle turned upright, moved out by the major
    radius, revolved (arguments as POV-Ray's torus{major, minor} and fray.fields.torus)."""
    if not (float(major) > 0 and float(minor) > 0):
        raise ValueError(f"torus: radii must be positive, got {major!r}, {minor!r}")
    gen = transl1(crotate(circle(minor), AX, 90), AX, float(major))
    sf = revol(gen, AZ)
    return Surface(sf.fn, sf.s_range, sf.t_range, sf.closed, sf.poles, "torus", sf.creases)


def sphere(center=(0.0, 0.0, 0.0), radius=1.0) -> Surface:
    """A half circle (pole to pole, in the xz plane) revolved about z, moved to `center`.

    (center, radius) as POV-Ray's sphere{center, r} and the other two spheres;
    the old sphere(r) still works, with a DeprecationWarning.
    """
    if isinstance(center, numbers.Real):
        deprecated("fray.geometry.surfaces.sphere(r): write sphere(radius=r)")
        center, radius = (0.0, 0.0, 0.0), center
    c = _vec3(center, "sphere: center")
    if not float(radius) > 0:
        raise ValueError(f"sphere: radius must be positive, got {radius!r}")
    half = crotate(circle(radius), AX, 90)
    arc = Curve(half.fn, (-math.pi / 2, math.pi / 2), False, "half circle")
    sf = revol(arc, AZ)
    if any(tuple(c)):
        sf = translate(sf, c)
    return Surface(sf.fn, sf.s_range, sf.t_range, sf.closed, sf.poles, "sphere")


def intpol(c1: Curve, c2: Curve) -> Surface:
    """Ruled surface between two curves: (1 - t) c1(s) + t c2(s), t in [0, 1]."""

    def sf(s, t):
        return c1(s) * (1 - t) + c2(s) * t

    closed = (c1.closed and c2.closed, False)
    return Surface(sf, c1.domain, (0.0, 1.0), closed, (), f"intpol({c1.name}, {c2.name})",
                   c1.creases + c2.creases)


def coons(c0: Curve, c1: Curve, d0: Curve, d1: Curve) -> Surface:
    """Bilinearly blended Coons patch on [0, 1]^2 bounded by four curves.

    c0, c1 are the sides t = 0 and t = 1 (running in s), d0, d1 the sides s = 0
    and s = 1 (running in t); each is reparametrised onto [0, 1].  The corners
    must meet.
    """
    c0, c1, d0, d1 = (c.unit() for c in (c0, c1, d0, d1))
    ends = {n: c.points(np.array([0.0, 1.0])) for n, c in (("c0", c0), ("c1", c1),
                                                           ("d0", d0), ("d1", d1))}
    size = 1.0 + max(float(np.abs(e).max()) for e in ends.values())
    for (a, i), (b, j) in (((("c0", 0), ("d0", 0))), (("c0", 1), ("d1", 0)),
                           (("c1", 0), ("d0", 1)), (("c1", 1), ("d1", 1))):
        if np.linalg.norm(ends[a][i] - ends[b][j]) > 1e-6 * size:
            raise ValueError(f"coons: corner {a}({i}) = {ends[a][i].tolist()} does not meet "
                             f"{b}({j}) = {ends[b][j].tolist()}")
    p00, p10, p01, p11 = (Vec(*ends[n][k]) for n, k in (("c0", 0), ("c0", 1),
                                                        ("c1", 0), ("c1", 1)))

    def f(s, t):
        ruled = c0(s) * (1 - t) + c1(s) * t + d0(t) * (1 - s) + d1(t) * s
        corners = (p00 * (1 - t) + p01 * t) * (1 - s) + (p10 * (1 - t) + p11 * t) * s
        return ruled - corners

    return Surface(f, (0.0, 1.0), (0.0, 1.0), (False, False), (), "coons")


def deform(sf: Surface, df) -> Surface:
    """The paper's deform: every point of sf moved by the point function df."""
    return sf.map(df, f"deform({sf.name})")


# -- tubes ----------------------------------------------------------------------------------


def _d1(curve: Curve) -> Curve:
    """Exact derivative when the curve traces, else central differences (still vectorised)."""
    try:
        return derivative(curve)
    except TypeError:
        h = 1e-5 * abs(curve.domain[1] - curve.domain[0])
        return Curve(lambda t: (curve(t + h) - curve(t - h)) / (2 * h), curve.domain,
                     curve.closed, f"d/dt {curve.name} (numeric)")


def _unit(a):
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def _perp(t):
    helper = np.array([1.0, 0.0, 0.0]) if abs(t[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    return _unit(np.cross(t, helper))


def _reflections(v):
    """Householder matrices I - 2 v v^T / (v.v), the identity where v = 0: (n, 3, 3)."""
    c = np.einsum("ij,ij->i", v, v)
    w = np.where(c[:, None] > 0, v / np.sqrt(np.where(c > 0, c, 1.0))[:, None], 0.0)
    return np.eye(3) - 2.0 * w[:, :, None] * w[:, None, :]


class _RMF:
    """Rotation-minimising frame by double reflection (Wang et al. 2008), sampled.

    Each step's map r_i -> r_i+1 is a product of two reflections that does not
    depend on r, so all steps are built at once and chained by a log-depth prefix
    product.  On a closed director the leftover angle is spread evenly so the tube
    closes without a seam.
    """

    def __init__(self, director: Curve, samples: int):
        m = int(samples)
        t0, t1 = director.domain
        ts = np.linspace(t0, t1, m + 1)
        self.d1 = _d1(director)
        x = director.points(ts)
        tg = _unit(self.d1.points(ts))
        v1 = x[1:] - x[:-1]
        h1 = _reflections(v1)
        t_l = np.einsum("nij,nj->ni", h1, tg[:-1])
        steps = np.einsum("nij,njk->nik", _reflections(tg[1:] - t_l), h1)
        d = 1
        while d < m:  # inclusive prefix product: steps[k] = M_k ... M_0
            steps[d:] = np.einsum("nij,njk->nik", steps[d:], steps[:-d])
            d *= 2
        u0 = self._start(director, ts[0], tg[0])
        u = np.concatenate([u0[None], np.einsum("nij,j->ni", steps, u0)])
        u = _unit(u - np.einsum("ij,ij->i", u, tg)[:, None] * tg)
        self.closure = 0.0
        if director.closed:
            c, s = np.dot(u[-1], u[0]), np.dot(np.cross(u[-1], u[0]), tg[0])
            self.closure = float(np.arctan2(s, c))
            ang = self.closure * np.linspace(0.0, 1.0, m + 1)[:, None]
            k = tg  # rotate u_i about its tangent (Rodrigues; u is perpendicular to k)
            u = u * np.cos(ang) + np.cross(k, u) * np.sin(ang)
        self.u, self.t0, self.h, self.m, self.closed = u, t0, (t1 - t0) / m, m, director.closed

    def _start(self, director, t, tg):
        """Start from the Frenet normal when it exists, so both frames agree at t0."""
        try:
            acc = _d1(self.d1).points(np.float64(t))
            n = acc - np.dot(acc, tg) * tg
            if np.linalg.norm(n) > 1e-9 * (1.0 + np.linalg.norm(acc)):
                return _unit(n)
        except Exception:  # noqa: BLE001 - any frame start will do
            pass
        return _perp(tg)

    def __call__(self, t):
        t = np.asarray(t, dtype=np.float64)
        x = (t - self.t0) / self.h
        i = np.clip(np.floor(x), 0, self.m - 1)
        w = (x - i)[..., None]
        i = i.astype(np.int64)
        idx = [i - 1, i, i + 1, i + 2]
        idx = [j % self.m if self.closed else np.clip(j, 0, self.m) for j in idx]
        p0, p1, p2, p3 = (self.u[j] for j in idx)  # Catmull-Rom through the samples: C1
        u = 0.5 * (2 * p1 + (p2 - p0) * w + (2 * p0 - 5 * p1 + 4 * p2 - p3) * w**2
                   + (3 * p1 - p0 - 3 * p2 + p3) * w**3)
        tg = _unit(self.d1.points(t))
        u = _unit(u - np.sum(u * tg, axis=-1, keepdims=True) * tg)
        return tg, u, np.cross(tg, u)


def _frenet(d1: Curve, d2: Curve):
    def frame(t):
        a, b = d1(t), d2(t)
        tg = normalize(a)
        n = normalize(b - tg * dot(b, tg))
        return tg, n, cross(tg, n)

    return frame


def tube_frame(director: Curve, frenet=False, samples=2048):
    """The frame t -> (T, U, V) that `tube` moves its generator with.

    T is the unit tangent; (U, V) span the normal plane.  frenet=True gives the
    Frenet frame (U = principal normal), which twists with the torsion; the
    default is rotation-minimising, with no twist beyond what closing a closed
    director requires (`.closure` radians, spread evenly).
    """
    if frenet:
        d1 = _d1(director)
        fr = _frenet(d1, _d1(d1))

        def frame(t):  # (..., 3) arrays like the RMF's; traced Vecs under tracing
            if is_expr(t):
                return fr(t)
            t = np.asarray(t, dtype=np.float64)
            return tuple(as_points(v, t.shape, f"Frenet frame of {director.name!r}")
                         for v in fr(t))

        frame.fr = fr
        return frame
    return _RMF(director, samples)


def tube(director: Curve, generator: Curve, frenet=False, samples=2048) -> Surface:
    """Generator swept along director: s runs along the generator, t along the director.

    The generator is drawn in the xy plane (its normal z turns into the director's
    tangent): point g goes to d(t) + g.x U + g.y V + g.z T.  The rotation-minimising
    frame is sampled (`samples` steps), so such a tube is evaluated numerically;
    the Frenet one stays traceable.
    """
    frame = tube_frame(director, frenet, samples)

    if frenet:
        frenet_vecs = frame.fr

        def f(s, t):
            g = generator(s)
            tg, u, v = frenet_vecs(t)
            return director(t) + u * g.x + v * g.y + tg * g.z
    else:
        def f(s, t):
            if is_expr(s) or is_expr(t):
                raise TypeError("a tube with a rotation-minimising frame is sampled "
                                "numerically and cannot be traced")
            s, t = np.broadcast_arrays(np.asarray(s, dtype=np.float64),
                                       np.asarray(t, dtype=np.float64))
            g = generator.points(s)
            tg, u, v = frame(t)
            p = director.points(t) + u * g[..., :1] + v * g[..., 1:2] + tg * g[..., 2:]
            return Vec(p[..., 0], p[..., 1], p[..., 2])

    name = f"tube({director.name}, {generator.name}{', frenet' if frenet else ''})"
    sf = Surface(f, generator.domain, director.domain, (generator.closed, director.closed),
                 (), name, generator.creases)
    sf._cache["frame"] = frame
    return sf
