"""numba kernels: exact ray intersection of one quadric row (`quadric_layout`).

Every intersector returns (t, part) for the nearest root in (tmin, tmax], or
(inf, -1): ``part`` says which surface of the primitive was hit (a cone's side or one
of its caps, a box's face), so that `prim_normal` can give the exact outward normal
without guessing at edges. Quadratics are solved in the cancellation-free form
q = -(b' + sign(b') sqrt(b'^2 - A C)), roots q / A and C / q, with the discriminant
written from cross products (sphere: A (r^2 - |l|^2), l the ray's closest approach)
so that far and grazing rays keep their digits.

Triangles (`_triangle`) are Moller-Trumbore in float64, part 0, normal e1 x e2.

``tmin`` is relative, T_EPS (primitive size + origin distance) / |d|: a ray starting
on a surface (its near root is rounding noise around 0) does not hit that surface
again, while a hit farther than 1e-9 of the scene's scale from the origin is kept.
"""

import numpy as np
from numba import njit

from .quadric_layout import (
    BOX,
    BOX_HI,
    BOX_LO,
    CAPPED,
    CONE,
    CONE_AXIS,
    CONE_LEN,
    CONE_P0,
    CONE_R0,
    CONE_R1,
    DISC,
    DISC_C,
    DISC_HOLE,
    DISC_N,
    DISC_R,
    FLAGS,
    KIND,
    PLANE,
    PLANE_D,
    PLANE_N,
    SPHERE,
    SPHERE_C,
    SPHERE_R,
    TRI_E1,
    TRI_E2,
    TRI_V0,
    TRIANGLE,
    XF,
)

__all__ = ["T_EPS", "intersect_prim", "prim_normal", "triangle_uv", "bounds_kernel",
           "brute_force_kernel"]

T_EPS = 1e-9
_OPTS = dict(cache=True, nogil=True, error_model="numpy")
_INLINE = dict(_OPTS, inline="always")


@njit(**_INLINE)
def _roots(a, b, c):  # pragma: no cover
    """Both roots of a t^2 + 2 b t + c = 0 (inf where absent), cancellation-free."""
    disc = b * b - a * c
    if not disc >= 0.0:
        return np.inf, np.inf
    q = -(b + np.copysign(np.sqrt(disc), b))
    t0 = q / a if a != 0.0 else np.inf
    t1 = c / q if q != 0.0 else np.inf
    return t0, t1


@njit(**_INLINE)
def _sphere(p, i, ox, oy, oz, dx, dy, dz, dlen, tmax):  # pragma: no cover
    cx = ox - p[i, SPHERE_C]
    cy = oy - p[i, SPHERE_C + 1]
    cz = oz - p[i, SPHERE_C + 2]
    r = p[i, SPHERE_R]
    a = dx * dx + dy * dy + dz * dz
    b = cx * dx + cy * dy + cz * dz
    f = b / a
    lx, ly, lz = cx - f * dx, cy - f * dy, cz - f * dz  # closest approach to the centre
    ll = np.sqrt(lx * lx + ly * ly + lz * lz)
    disc = a * (r - ll) * (r + ll)
    if not disc >= 0.0:
        return np.inf, -1
    c = cx * cx + cy * cy + cz * cz - r * r
    q = -(b + np.copysign(np.sqrt(disc), b))
    tmin = T_EPS * (r + np.sqrt(cx * cx + cy * cy + cz * cz)) / dlen
    t0 = q / a
    t1 = c / q if q != 0.0 else np.inf
    lo, hi = min(t0, t1), max(t0, t1)
    if tmin < lo <= tmax:
        return lo, 0
    if tmin < hi <= tmax:
        return hi, 0
    return np.inf, -1


@njit(**_INLINE)
def _cone(p, i, ox, oy, oz, dx, dy, dz, dlen, tmax):  # pragma: no cover
    """Frustum side (part 0) and, if capped, the discs at p0 (1) and p1 (2)."""
    px, py, pz = p[i, CONE_P0], p[i, CONE_P0 + 1], p[i, CONE_P0 + 2]
    ax, ay, az = p[i, CONE_AXIS], p[i, CONE_AXIS + 1], p[i, CONE_AXIS + 2]
    h, r0, r1 = p[i, CONE_LEN], p[i, CONE_R0], p[i, CONE_R1]
    cx, cy, cz = ox - px, oy - py, oz - pz
    k = (r1 - r0) / h
    so = cx * ax + cy * ay + cz * az
    sd = dx * ax + dy * ay + dz * az
    # radial parts as cross products with the axis: no |co|^2 - so^2 cancellation
    qx, qy, qz = cy * az - cz * ay, cz * ax - cx * az, cx * ay - cy * ax
    ex, ey, ez = dy * az - dz * ay, dz * ax - dx * az, dx * ay - dy * ax
    rho = r0 + k * so
    a = ex * ex + ey * ey + ez * ez - k * k * sd * sd
    b = qx * ex + qy * ey + qz * ez - k * sd * rho
    c = qx * qx + qy * qy + qz * qz - rho * rho
    tmin = T_EPS * (h + max(r0, r1) + np.sqrt(cx * cx + cy * cy + cz * cz)) / dlen
    best = np.inf
    part = -1
    t0, t1 = _roots(a, b, c)
    for t in (t0, t1):
        if tmin < t <= tmax and t < best:
            s = so + t * sd
            if 0.0 <= s <= h:
                best = t
                part = 0
    if (int(p[i, FLAGS]) & CAPPED) and sd != 0.0:
        for cap in range(2):
            s_cap = 0.0 if cap == 0 else h
            r = r0 if cap == 0 else r1
            t = (s_cap - so) / sd
            if r > 0.0 and tmin < t <= tmax and t < best:
                wx = cx + t * dx - s_cap * ax
                wy = cy + t * dy - s_cap * ay
                wz = cz + t * dz - s_cap * az
                if wx * wx + wy * wy + wz * wz <= r * r:
                    best = t
                    part = 1 + cap
    return best, part


@njit(**_INLINE)
def _disc(p, i, ox, oy, oz, dx, dy, dz, dlen, tmax):  # pragma: no cover
    nx, ny, nz = p[i, DISC_N], p[i, DISC_N + 1], p[i, DISC_N + 2]
    cx, cy, cz = p[i, DISC_C] - ox, p[i, DISC_C + 1] - oy, p[i, DISC_C + 2] - oz
    dn = dx * nx + dy * ny + dz * nz
    if dn == 0.0:
        return np.inf, -1
    t = (cx * nx + cy * ny + cz * nz) / dn
    r = p[i, DISC_R]
    tmin = T_EPS * (r + np.sqrt(cx * cx + cy * cy + cz * cz)) / dlen
    if not tmin < t <= tmax:
        return np.inf, -1
    wx, wy, wz = t * dx - cx, t * dy - cy, t * dz - cz
    w2 = wx * wx + wy * wy + wz * wz
    hole = p[i, DISC_HOLE]
    if hole * hole <= w2 <= r * r:
        return t, 0
    return np.inf, -1


@njit(**_INLINE)
def _box(p, i, ox, oy, oz, dx, dy, dz, dlen, tmax):  # pragma: no cover
    """Slabs; part = 2 * axis + (1 if the face is the hi side)."""
    t_near, t_far = -np.inf, np.inf
    near_part, far_part = -1, -1
    size = 0.0
    dist = 0.0
    for ax in range(3):
        o = ox if ax == 0 else (oy if ax == 1 else oz)
        d = dx if ax == 0 else (dy if ax == 1 else dz)
        lo, hi = p[i, BOX_LO + ax], p[i, BOX_HI + ax]
        size += (hi - lo) * (hi - lo)  # not ** 2: numba's int power brings modules to load
        m = o - 0.5 * (lo + hi)
        dist += m * m
        if d == 0.0:
            if o < lo or o > hi:
                return np.inf, -1
            continue
        ta, tb = (lo - o) / d, (hi - o) / d
        pa, pb = 2 * ax, 2 * ax + 1
        if ta > tb:
            ta, tb, pa, pb = tb, ta, pb, pa
        if ta > t_near:
            t_near, near_part = ta, pa
        if tb < t_far:
            t_far, far_part = tb, pb
    if t_near > t_far:
        return np.inf, -1
    tmin = T_EPS * (np.sqrt(size) + np.sqrt(dist)) / dlen
    if tmin < t_near <= tmax:
        return t_near, near_part
    if tmin < t_far <= tmax:
        return t_far, far_part
    return np.inf, -1


@njit(**_INLINE)
def _plane(p, i, ox, oy, oz, dx, dy, dz, dlen, tmax):  # pragma: no cover
    nx, ny, nz = p[i, PLANE_N], p[i, PLANE_N + 1], p[i, PLANE_N + 2]
    dn = dx * nx + dy * ny + dz * nz
    if dn == 0.0:
        return np.inf, -1
    on = ox * nx + oy * ny + oz * nz
    t = (p[i, PLANE_D] - on) / dn
    tmin = T_EPS * (abs(on) + abs(p[i, PLANE_D])) / abs(dn)
    if tmin < t <= tmax:
        return t, 0
    return np.inf, -1


@njit(**_INLINE)
def _moller_trumbore(p, i, ox, oy, oz, dx, dy, dz):  # pragma: no cover
    """(t, u, v) of the ray's plane crossing with triangle row i and its barycentrics
    (Moller-Trumbore, float64); t = inf where the ray is parallel to the plane."""
    ax, ay, az = p[i, TRI_E1], p[i, TRI_E1 + 1], p[i, TRI_E1 + 2]
    bx, by, bz = p[i, TRI_E2], p[i, TRI_E2 + 1], p[i, TRI_E2 + 2]
    px, py, pz = dy * bz - dz * by, dz * bx - dx * bz, dx * by - dy * bx
    det = ax * px + ay * py + az * pz
    if det == 0.0:
        return np.inf, -1.0, -1.0
    inv = 1.0 / det
    tx, ty, tz = ox - p[i, TRI_V0], oy - p[i, TRI_V0 + 1], oz - p[i, TRI_V0 + 2]
    u = (tx * px + ty * py + tz * pz) * inv
    qx, qy, qz = ty * az - tz * ay, tz * ax - tx * az, tx * ay - ty * ax
    v = (dx * qx + dy * qy + dz * qz) * inv
    return (bx * qx + by * qy + bz * qz) * inv, u, v


@njit(**_INLINE)
def _triangle(p, i, ox, oy, oz, dx, dy, dz, dlen, tmax):  # pragma: no cover
    """Moller-Trumbore, edges included (a ray through a shared edge hits one side);
    tmin as the quadrics' from the triangle's size and the origin's distance (L1)."""
    t, u, v = _moller_trumbore(p, i, ox, oy, oz, dx, dy, dz)
    if not (u >= 0.0 and v >= 0.0 and u + v <= 1.0):
        return np.inf, -1
    size = 0.0
    for j in range(3):
        size += abs(p[i, TRI_E1 + j]) + abs(p[i, TRI_E2 + j])
    dist = abs(ox - p[i, TRI_V0]) + abs(oy - p[i, TRI_V0 + 1]) + abs(oz - p[i, TRI_V0 + 2])
    if T_EPS * (size + dist) / dlen < t <= tmax:
        return t, 0
    return np.inf, -1


@njit(**_INLINE)
def triangle_uv(p, i, ox, oy, oz, dx, dy, dz):  # pragma: no cover
    """Barycentrics (u, v) of v1 and v2 at the hit `intersect_prim` found on triangle i."""
    _, u, v = _moller_trumbore(p, i, ox, oy, oz, dx, dy, dz)
    return u, v


@njit(**_INLINE)
def _local(inv, xf, ox, oy, oz, dx, dy, dz):  # pragma: no cover
    """The ray in a primitive's local frame (``inv``: world -> local, row-major 3x4)."""
    m = inv[xf]
    lox = m[0] * ox + m[1] * oy + m[2] * oz + m[3]
    loy = m[4] * ox + m[5] * oy + m[6] * oz + m[7]
    loz = m[8] * ox + m[9] * oy + m[10] * oz + m[11]
    ldx = m[0] * dx + m[1] * dy + m[2] * dz
    ldy = m[4] * dx + m[5] * dy + m[6] * dz
    ldz = m[8] * dx + m[9] * dy + m[10] * dz
    return lox, loy, loz, ldx, ldy, ldz


@njit(**_INLINE)
def intersect_prim(p, inv, i, ox, oy, oz, dx, dy, dz, tmax):  # pragma: no cover
    """(t, part) of ray o + t d with primitive row i of ``p``; (inf, -1) on a miss."""
    xf = int(p[i, XF])
    if xf >= 0:
        ox, oy, oz, dx, dy, dz = _local(inv, xf, ox, oy, oz, dx, dy, dz)
    dlen = np.sqrt(dx * dx + dy * dy + dz * dz)
    kind = int(p[i, KIND])
    if kind == SPHERE:
        return _sphere(p, i, ox, oy, oz, dx, dy, dz, dlen, tmax)
    if kind == CONE:
        return _cone(p, i, ox, oy, oz, dx, dy, dz, dlen, tmax)
    if kind == DISC:
        return _disc(p, i, ox, oy, oz, dx, dy, dz, dlen, tmax)
    if kind == BOX:
        return _box(p, i, ox, oy, oz, dx, dy, dz, dlen, tmax)
    if kind == PLANE:
        return _plane(p, i, ox, oy, oz, dx, dy, dz, dlen, tmax)
    if kind == TRIANGLE:
        return _triangle(p, i, ox, oy, oz, dx, dy, dz, dlen, tmax)
    return np.inf, -1


@njit(**_INLINE)
def _local_normal(p, i, part, x, y, z):  # pragma: no cover
    kind = int(p[i, KIND])
    if kind == SPHERE:
        return x - p[i, SPHERE_C], y - p[i, SPHERE_C + 1], z - p[i, SPHERE_C + 2]
    if kind == CONE:
        ax, ay, az = p[i, CONE_AXIS], p[i, CONE_AXIS + 1], p[i, CONE_AXIS + 2]
        if part == 1:
            return -ax, -ay, -az
        if part == 2:
            return ax, ay, az
        wx, wy, wz = x - p[i, CONE_P0], y - p[i, CONE_P0 + 1], z - p[i, CONE_P0 + 2]
        s = wx * ax + wy * ay + wz * az
        rx, ry, rz = wx - s * ax, wy - s * ay, wz - s * az
        rl = np.sqrt(rx * rx + ry * ry + rz * rz)
        if rl == 0.0:  # the apex: no radial direction, the axis is the best guess
            return ax, ay, az
        # the slope normal of fray.geometry.primitives.cone: h radial + (r0 - r1) axis
        h, dr = p[i, CONE_LEN], p[i, CONE_R0] - p[i, CONE_R1]
        return h * rx / rl + dr * ax, h * ry / rl + dr * ay, h * rz / rl + dr * az
    if kind == DISC:
        return p[i, DISC_N], p[i, DISC_N + 1], p[i, DISC_N + 2]
    if kind == BOX:
        s = 1.0 if part & 1 else -1.0
        ax = part >> 1
        return (s if ax == 0 else 0.0), (s if ax == 1 else 0.0), (s if ax == 2 else 0.0)
    if kind == TRIANGLE:  # e1 x e2
        ax, ay, az = p[i, TRI_E1], p[i, TRI_E1 + 1], p[i, TRI_E1 + 2]
        bx, by, bz = p[i, TRI_E2], p[i, TRI_E2 + 1], p[i, TRI_E2 + 2]
        return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    return p[i, PLANE_N], p[i, PLANE_N + 1], p[i, PLANE_N + 2]


@njit(**_INLINE)
def prim_normal(p, inv, i, part, ox, oy, oz, dx, dy, dz, t):  # pragma: no cover
    """Unit outward normal (world space) at the hit o + t d found by `intersect_prim`.

    Discs and planes give their own normal (they have no inside). With a transform,
    the local normal goes through the inverse transpose of the linear part."""
    xf = int(p[i, XF])
    if xf >= 0:
        ox, oy, oz, dx, dy, dz = _local(inv, xf, ox, oy, oz, dx, dy, dz)
    nx, ny, nz = _local_normal(p, i, part, ox + t * dx, oy + t * dy, oz + t * dz)
    if xf >= 0:
        m = inv[xf]
        nx, ny, nz = (m[0] * nx + m[4] * ny + m[8] * nz, m[1] * nx + m[5] * ny + m[9] * nz,
                      m[2] * nx + m[6] * ny + m[10] * nz)
    s = 1.0 / np.sqrt(nx * nx + ny * ny + nz * nz)
    return nx * s, ny * s, nz * s


@njit(**_INLINE)
def _disc_extent(cx, cy, cz, ax, ay, az, r, lo, hi, k):  # pragma: no cover
    """Grow row k of (lo, hi) by the circle of radius r about c normal to unit a."""
    c = (cx, cy, cz)
    a = (ax, ay, az)
    for j in range(3):
        e = r * np.sqrt(max(0.0, 1.0 - a[j] * a[j]))
        lo[k, j] = min(lo[k, j], c[j] - e)
        hi[k, j] = max(hi[k, j], c[j] + e)


@njit(**_OPTS)
def bounds_kernel(p, fwd, lo, hi):  # pragma: no cover
    """World AABB (lo, hi) of each primitive row; +-inf for planes (unbounded).

    ``fwd`` is the local -> world affine table: a transformed primitive's local box
    is mapped corner by corner (exact for the box, conservative for the shape)."""
    n = p.shape[0]
    for k in range(n):
        kind = int(p[k, KIND])
        for j in range(3):
            lo[k, j] = np.inf
            hi[k, j] = -np.inf
        if kind == SPHERE:
            r = p[k, SPHERE_R]
            for j in range(3):
                lo[k, j] = p[k, SPHERE_C + j] - r
                hi[k, j] = p[k, SPHERE_C + j] + r
        elif kind == CONE:
            ax, ay, az = p[k, CONE_AXIS], p[k, CONE_AXIS + 1], p[k, CONE_AXIS + 2]
            h = p[k, CONE_LEN]
            x0, y0, z0 = p[k, CONE_P0], p[k, CONE_P0 + 1], p[k, CONE_P0 + 2]
            _disc_extent(x0, y0, z0, ax, ay, az, p[k, CONE_R0], lo, hi, k)
            _disc_extent(x0 + h * ax, y0 + h * ay, z0 + h * az, ax, ay, az, p[k, CONE_R1],
                         lo, hi, k)
        elif kind == DISC:
            _disc_extent(p[k, DISC_C], p[k, DISC_C + 1], p[k, DISC_C + 2], p[k, DISC_N],
                         p[k, DISC_N + 1], p[k, DISC_N + 2], p[k, DISC_R], lo, hi, k)
        elif kind == BOX:
            for j in range(3):
                lo[k, j] = p[k, BOX_LO + j]
                hi[k, j] = p[k, BOX_HI + j]
        elif kind == TRIANGLE:
            for j in range(3):
                v0 = p[k, TRI_V0 + j]
                a, b = v0 + p[k, TRI_E1 + j], v0 + p[k, TRI_E2 + j]
                lo[k, j] = min(v0, min(a, b))
                hi[k, j] = max(v0, max(a, b))
        else:
            for j in range(3):
                lo[k, j] = -np.inf
                hi[k, j] = np.inf
            continue
        xf = int(p[k, XF])
        if xf >= 0:
            m = fwd[xf]
            l0, l1, l2 = lo[k, 0], lo[k, 1], lo[k, 2]
            h0, h1, h2 = hi[k, 0], hi[k, 1], hi[k, 2]
            for j in range(3):  # interval arithmetic on each world coordinate
                a = m[4 * j + 3]
                b = m[4 * j + 3]
                for c, (u, v) in enumerate(((l0, h0), (l1, h1), (l2, h2))):
                    w = m[4 * j + c]
                    a += min(w * u, w * v)
                    b += max(w * u, w * v)
                lo[k, j] = a
                hi[k, j] = b


@njit(**_OPTS)
def brute_force_kernel(p, inv, origins, dirs, tmax, t_out, prim_out):  # pragma: no cover
    """Closest hit of every ray against every primitive: the reference for the BVH."""
    for r in range(origins.shape[0]):
        best, arg = tmax[r], -1
        ox, oy, oz = origins[r, 0], origins[r, 1], origins[r, 2]
        dx, dy, dz = dirs[r, 0], dirs[r, 1], dirs[r, 2]
        for i in range(p.shape[0]):
            t, part = intersect_prim(p, inv, i, ox, oy, oz, dx, dy, dz, best)
            if part >= 0:
                best, arg = t, i
        t_out[r] = best if arg >= 0 else np.inf
        prim_out[r] = arg
