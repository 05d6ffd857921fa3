"""Deformations of fields, applied contravariantly: moving points by M turns F into F(M⁻¹x).

As the paper notes (sec. 2.2), a deformation x -> M(x) of a solid changes its
field into F(M⁻¹(x)), so each function here substitutes the *inverse* map into
F.  Where the inverse has a closed form it is written out (the paper's torsion
is reproduced literally); `deform` handles maps known only forwards by Newton
iterations unrolled into the traced DAG.  Bounds follow the forward map
(exactly for affine maps, by interval arithmetic otherwise).
"""

from __future__ import annotations

import itertools

import numpy as np

from fray import expr as fe
from fray.expr import derivative, is_expr, substitute, trace_vector
from fray.expr.node import nodes_in_order
from fray.expr.scalar import apply_numpy
from fray.scene.transform import rotation_matrix as _rotation_matrix

from .bounds import image_bounds
from .field import Field, as_field, box_affine
from .primitives import _AXES, _unit, _vec3

__all__ = ["translate", "rotate", "rotation_matrix", "scale", "twist", "torsion", "bend",
           "taper", "elongate", "repeat", "shell", "displace", "offset", "threshold", "deform"]


def _axis_index(axis) -> int:
    if isinstance(axis, str) and axis in _AXES:
        return _AXES[axis]
    raise ValueError(f"axis must be 'x', 'y' or 'z', got {axis!r}")


def _matvec(m, p):
    """m @ p for a constant 3x3 m, skipping zero coefficients (small DAGs)."""
    out = []
    for row in m:
        terms = [c * q if c != 1.0 else q for c, q in zip(row, p, strict=True) if c != 0.0]
        s = terms[0] if terms else 0.0
        for t in terms[1:]:
            s = s + t
        out.append(s)
    return out


def translate(f, v) -> Field:
    """Move the solid by v: F(p - v)."""
    f, v = as_field(f), _vec3(v, "translation")

    def g(x, y, z):
        return f(x - v[0], y - v[1], z - v[2])

    return Field(g, lambda: box_affine(f.bounds, np.eye(3), v), f"{f.name}.translate")


def rotation_matrix(axis, degrees) -> np.ndarray:
    """The objects' rotation (fray.scene.transform) with tiny entries zeroed, so a quarter
    turn about a coordinate axis traces as a permutation (small DAGs); axis may be 'x'."""
    m = _rotation_matrix(_unit(axis), float(degrees))
    m[np.abs(m) < 1e-15] = 0.0
    return m


def rotate(f, axis, degrees) -> Field:
    """Rotate the solid by `degrees` about `axis` through the origin (right-handed): F(Rᵀp)."""
    f = as_field(f)
    m = rotation_matrix(axis, degrees)
    inv = m.T

    def g(x, y, z):
        return f(*_matvec(inv, (x, y, z)))

    return Field(g, lambda: box_affine(f.bounds, m), f"{f.name}.rotate")


def scale(f, s) -> Field:
    """Scale the solid by s (a number, or per-axis factors; negative factors mirror).

    The value is multiplied by min|s|, so a distance stays a distance under
    uniform scaling and a distance bound stays one under non-uniform scaling.
    """
    f = as_field(f)
    sv = _vec3(s, "scale")
    if np.any(sv == 0.0):
        raise ValueError(f"scale factors must be non-zero, got {sv.tolist()}")
    k = float(np.abs(sv).min())
    inv = 1.0 / sv

    def g(x, y, z):
        return f(x * inv[0], y * inv[1], z * inv[2]) * k

    return Field(g, lambda: box_affine(f.bounds, np.diag(sv)), f"{f.name}.scale")


def _pair(i):
    """The two coordinates turned by a twist about axis i, in the paper's order for y."""
    return {0: (2, 1), 1: (0, 2), 2: (1, 0)}[i]


def twist(f, rate, axis="y") -> Field:
    """Twist about a coordinate axis: the cross-section at height t turns by rate*t radians.

    For axis y this is the paper's Torsion(p, f) literally:
    f(x cos(p y) + z sin(p y), y, -x sin(p y) + z cos(p y)); a positive rate
    turns clockwise seen from +axis (right-handed angle -rate*t), likewise
    for x and z.
    """
    f, p, i = as_field(f), float(rate), _axis_index(axis)
    a, b = _pair(i)

    def g(x, y, z):
        q = [x, y, z]
        t = q[i]
        c, s = fe.cos(p * t), fe.sin(p * t)
        u = [x, y, z]
        u[a] = q[a] * c + q[b] * s
        u[b] = -q[a] * s + q[b] * c
        return f(*u)

    def forward(x, y, z):
        q = [x, y, z]
        c, s = fe.cos(p * q[i]), fe.sin(p * q[i])
        u = [x, y, z]
        u[a] = q[a] * c - q[b] * s
        u[b] = q[a] * s + q[b] * c
        return u

    return Field(g, lambda: image_bounds(forward, f.bounds), f"{f.name}.twist({p:g})")


def torsion(p, f) -> Field:
    """The paper's Torsion(p, fnobj) macro: `twist(f, p, 'y')` in its argument order."""
    return twist(f, p, "y")


def bend(f, curvature) -> Field:
    """Bend the x axis into a circle of radius 1/curvature in the xy plane (towards +y if > 0).

    Lengths along the x axis are kept (the line y = z = 0 becomes an arc of the
    same length); valid for solids shorter than the circle's circumference.
    """
    f, k = as_field(f), float(curvature)
    if k == 0.0:
        return f
    sg, big = (1.0 if k > 0 else -1.0), 1.0 / abs(k)

    def g(x, y, z):
        w = big - sg * y
        return f(fe.atan2(x, w) * big, sg * (big - fe.sqrt(x * x + w * w)), z)

    def forward(x, y, z):
        r, th = big - sg * y, x * (1.0 / big)
        return r * fe.sin(th), sg * (big - r * fe.cos(th)), z

    return Field(g, lambda: image_bounds(forward, f.bounds), f"{f.name}.bend({k:g})")


def taper(f, rate, axis="y") -> Field:
    """Scale cross-sections by 1 + rate*t along `axis` (t the coordinate along it).

    Meant for solids where 1 + rate*t > 0; past that the formula mirrors them.
    """
    f, k, i = as_field(f), float(rate), _axis_index(axis)

    def g(x, y, z):
        q = [x, y, z]
        inv = 1.0 / (1.0 + k * q[i])
        return f(*(c if j == i else c * inv for j, c in enumerate(q)))

    def forward(x, y, z):
        q = [x, y, z]
        s = 1.0 + k * q[i]
        return [c if j == i else c * s for j, c in enumerate(q)]

    return Field(g, lambda: image_bounds(forward, f.bounds), f"{f.name}.taper({k:g})")


def elongate(f, h) -> Field:
    """Stretch the solid by inserting a slab of half-width h (per axis) at its centre plane.

    F(p - clamp(p, -h, h)): the map is 1-Lipschitz, so distances stay distances.
    """
    f, hv = as_field(f), _vec3(h, "elongation")
    if np.any(hv < 0.0):
        raise ValueError(f"elongation must be >= 0, got {hv.tolist()}")

    def g(x, y, z):
        return f(*(c - fe.clamp(c, -hi, hi) if hi > 0.0 else c
                   for c, hi in zip((x, y, z), hv, strict=True)))

    def bounds():
        fb = f.bounds
        return None if fb is None else (tuple(np.asarray(fb[0]) - hv),
                                        tuple(np.asarray(fb[1]) + hv))

    return Field(g, bounds, f"{f.name}.elongate")


def repeat(f, period, count=None) -> Field:
    """Copies of the solid every `period` along each axis (0: not repeated there).

    `count` (per axis or one number) limits the copies to indices -n..n; None
    repeats forever.  Each point takes the min over its own cell's copy and the
    nearest neighbour per axis, which is the exact distance to all copies when
    the solid fits in its cell [-period/2, period/2], and keeps the field
    continuous.
    """
    f, c = as_field(f), _vec3(period, "repeat period")
    if np.any(c < 0.0) or np.all(c == 0.0):
        raise ValueError(f"repeat periods must be >= 0, one at least > 0, got {c.tolist()}")
    n = None
    if count is not None:
        n = np.broadcast_to(np.asarray(count), (3,))
        if np.any(n < 0) or np.any(n != np.floor(n)):
            raise ValueError(f"repeat count must be whole numbers >= 0, got {count!r}")
        n = n.astype(np.int64)

    def cands(t, ci, ni):
        k = fe.floor(t * (1.0 / ci) + 0.5)
        if ni is not None:
            k = fe.clamp(k, -float(ni), float(ni))
        k2 = k + fe.select(fe.lt(t - k * ci, 0.0), -1.0, 1.0)
        if ni is not None:
            k2 = fe.clamp(k2, -float(ni), float(ni))
        return [t - k * ci, t - k2 * ci]

    def g(x, y, z):
        per_axis = [cands(t, ci, None if n is None else n[j]) if ci > 0.0 else [t]
                    for j, (t, ci) in enumerate(zip((x, y, z), c, strict=True))]
        return fe.min(*(f(*q) for q in itertools.product(*per_axis)))

    bounds = None
    if n is not None and f.bounds is not None:
        lo, hi = np.asarray(f.bounds[0]), np.asarray(f.bounds[1])
        ext = np.where(c > 0.0, n * c, 0.0)
        bounds = (tuple(lo - ext), tuple(hi + ext))
    return Field(g, bounds, f"{f.name}.repeat")


def shell(f, thickness) -> Field:
    """A hollow layer of half-thickness t around the surface: |F| - t."""
    f, t = as_field(f), float(thickness)
    if not t > 0.0:
        raise ValueError(f"shell thickness must be > 0, got {t}")

    def g(x, y, z):
        return fe.abs(f(x, y, z)) - t

    return Field(g, None, f"{f.name}.shell({t:g})")


def displace(f, g, amount=1.0) -> Field:
    """F + amount * G: the surface moves by about -amount*G/|grad F| (G e.g. fray.noise)."""
    f, a = as_field(f), float(amount)
    gf = as_field(g, "the displacement")

    def h(x, y, z):
        return f(x, y, z) + a * gf(x, y, z)

    return Field(h, None, f"{f.name}.displace({gf.name})")


def offset(f, d) -> Field:
    """Iso-offset F - d: for a distance field the surface moves outwards by d."""
    f, d = as_field(f), float(d)

    def g(x, y, z):
        return f(x, y, z) - d

    return Field(g, (lambda: f.bounds) if d <= 0.0 else None, f"{f.name}.offset({d:g})")


def threshold(f, level, inverse=False) -> Field:
    """A POV-Ray isosurface: the surface F = level, inside where F < level (F > level if inverse).

    Ports `isosurface { function { F } threshold level }` directly; the result
    is the negative-inside field F - level (level - F when inverse).
    """
    f, lv = as_field(f), float(level)

    if inverse:
        def g(x, y, z):
            return lv - f(x, y, z)
        b = None
    else:
        def g(x, y, z):
            return f(x, y, z) - lv
        b = (lambda: f.bounds) if lv <= 0.0 else None
    return Field(g, b, f"{f.name}.threshold({lv:g})")


def _numeric(exprs, env):
    """Evaluate expressions on numbers/arrays with fray's NumPy semantics.

    Not the numba tape (`eval_points`): its exp and pow round differently (measured up
    to 2 ulp), and the numeric field must agree with calling the plain closure.
    """
    memo = {}
    for node in nodes_in_order(exprs):
        if node.op == "var":
            memo[id(node)] = env[node.value]
        elif node.op == "const":
            memo[id(node)] = node.value
        else:
            memo[id(node)] = apply_numpy(node.op, [memo[id(a)] for a in node.args], node.value)
    return [memo[id(e)] for e in exprs]


def _at(exprs, u):
    env = {"x": u[0], "y": u[1], "z": u[2]}
    if any(is_expr(c) for c in u):
        return substitute(exprs, env)
    return _numeric(exprs, env)


def _solve3(m, r):
    """m⁻¹ r for a 3x3 m (row-major list of 9), by the adjugate: traceable, no branches."""
    a, b, c, d, e, f, g, h, i = m
    ca, cb, cc = e * i - f * h, f * g - d * i, d * h - e * g
    inv_det = 1.0 / (a * ca + b * cb + c * cc)
    rows = ((ca, c * h - b * i, b * f - c * e),
            (cb, a * i - c * g, c * d - a * f),
            (cc, b * g - a * h, a * e - b * d))
    return [(p * r[0] + q * r[1] + s * r[2]) * inv_det for p, q, s in rows]


def deform(f, forward_map, iterations=8) -> Field:
    """Deform by a map known only forwards: F(m⁻¹(x)) with m⁻¹ found by Newton's method.

    `forward_map` is (x, y, z) -> 3-vector (numbers, arrays or traced values).
    Its exact Jacobian is traced once; `iterations` Newton steps from u = x,
    u <- u - J(u)⁻¹ (m(u) - x), are unrolled into the field, so it compiles into
    one tape.  Converges for maps close to the identity with a well-conditioned
    Jacobian along the way (mild warps); bounds are the interval image of F's box.
    """
    f = as_field(f)
    iterations = int(iterations)
    if iterations < 1:
        raise ValueError(f"deform needs at least one Newton iteration, got {iterations}")
    m = list(trace_vector(forward_map))
    outs = m + [derivative(mi, v) for mi in m for v in "xyz"]

    def inverse(x, y, z):
        u = [x, y, z]
        for _ in range(iterations):
            vals = _at(outs, u)
            step = _solve3(vals[3:], [vals[0] - x, vals[1] - y, vals[2] - z])
            u = [ui - si for ui, si in zip(u, step, strict=True)]
        return u

    def g(x, y, z):
        return f(*inverse(x, y, z))

    return Field(g, lambda: image_bounds(forward_map, f.bounds), f"{f.name}.deform")
