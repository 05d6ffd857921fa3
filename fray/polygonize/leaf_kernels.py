"""numba kernels of the leaf stage of marching cubes and dual contouring.

`sign_change_cells`: the leaves, as the children of the last interval-pruned
level whose corners change sign, from the field on each parent's 3 x 3 x 3
lattice (27 points for 8 children; the points made inside the kernel).
`solve_qef`: dual contouring's vertex per cell, a least-squares fit to the
tangent planes at the cell's crossings (a 3x3 symmetric eigen-solve, i.e.
the SVD of the normal matrix, small singular values truncated towards the
mass point); `dual_faces`: its two triangles per crossing edge.
"""

import numba
import numpy as np

from fray.expr.kernels import CHUNK, run_points

_PER = CHUNK // 27  # parents per tape run
# lattice point of corner c of child o, on a parent's 3 x 3 x 3 lattice (x fastest)
_LATTICE = np.array([[sum(((o >> a & 1) + (c >> a & 1)) * 3**a for a in range(3))
                      for c in range(8)] for o in range(8)], dtype=np.int64)


@numba.njit(cache=True, parallel=True, error_model="numpy")
def _lattice_values(code, consts, nregs, out_reg, origin, h, pidx, lattice, val, nchild):
    """F on each parent's 3 x 3 x 3 lattice of child corners; the children's inside masks
    (bit c where F < 0; NaN counts as outside) and how many of them change sign."""
    p = pidx.shape[0]
    nchunks = (p + _PER - 1) // _PER
    for ci in numba.prange(nchunks):
        s = ci * _PER
        n = min(_PER, p - s)
        regs = np.empty((nregs, CHUNK))
        buf = np.empty((3, CHUNK))
        for j in range(n):
            for q in range(27):
                k = 27 * j + q
                buf[0, k] = origin[0] + (2 * pidx[s + j, 0] + q % 3) * h
                buf[1, k] = origin[1] + (2 * pidx[s + j, 1] + q // 3 % 3) * h
                buf[2, k] = origin[2] + (2 * pidx[s + j, 2] + q // 9) * h
        run_points(code, consts, regs, buf, 27 * n)
        for j in range(n):
            for q in range(27):
                val[s + j, q] = regs[out_reg, 27 * j + q]
            cnt = 0
            for o in range(8):
                bits = 0
                for c in range(8):
                    if val[s + j, lattice[o, c]] < 0:
                        bits |= 1 << c
                if bits != 0 and bits != 255:
                    cnt += 1
            nchild[s + j] = cnt


@numba.njit(cache=True, parallel=True)
def _sign_change_children(pidx, lattice, val, offsets, idx, cval, mask):
    for j in numba.prange(pidx.shape[0]):
        k = offsets[j]
        for o in range(8):
            bits = 0
            for c in range(8):
                if val[j, lattice[o, c]] < 0:
                    bits |= 1 << c
            if bits == 0 or bits == 255:
                continue
            for a in range(3):
                idx[k, a] = 2 * pidx[j, a] + (o >> a & 1)
            for c in range(8):
                cval[k, c] = val[j, lattice[o, c]]
            mask[k] = bits
            k += 1


def sign_change_cells(tape, origin, h, pidx):
    """The children (side h) of the cells `pidx` whose corners change sign: their lattice
    indices (m, 3), F at their 8 corners (bit 1 = x, 2 = y, 4 = z) (m, 8) and inside
    masks (m,), from one evaluation of each parent's 27 child corners."""
    pidx = np.ascontiguousarray(pidx, dtype=np.int64)
    val = np.empty((len(pidx), 27))
    nchild = np.empty(len(pidx), dtype=np.int64)
    _lattice_values(tape.code, tape.consts, tape.nregs, int(tape.outs[0]),
                    np.asarray(origin, dtype=np.float64), float(h), pidx, _LATTICE, val, nchild)
    offsets = np.zeros(len(pidx) + 1, dtype=np.int64)
    np.cumsum(nchild, out=offsets[1:])
    m = int(offsets[-1])
    idx, cval, mask = np.empty((m, 3), np.int64), np.empty((m, 8)), np.empty(m, np.int64)
    _sign_change_children(pidx, _LATTICE, val, offsets, idx, cval, mask)
    return idx, cval, mask


@numba.njit(cache=True, parallel=True)
def fill_crossings(idx, mask, offsets, used, edges, side, cell, local, key):
    """Per crossing edge of every cell (at the cell's offset, in its case's order): the cell,
    the local edge and the edge's global key, key(low corner) * 8 + axis bit."""
    for c in numba.prange(idx.shape[0]):
        for j in range(offsets[c + 1] - offsets[c]):
            k = offsets[c] + j
            e = used[mask[c], j]
            a, b = edges[e, 0], edges[e, 1]
            x = idx[c, 0] + (a & 1)
            y = idx[c, 1] + (a >> 1 & 1)
            z = idx[c, 2] + (a >> 2 & 1)
            cell[k] = c
            local[k] = e
            key[k] = ((x * side + y) * side + z) * 8 + (a ^ b)


@numba.njit(cache=True, parallel=True)
def edge_ends(first, cell, local, edges, idx, cval, origin, h, p0, p1, f0, f1, low_inside):
    """The unique edges' segments, inside end (F < 0) first, for the root refinement."""
    for u in numba.prange(first.shape[0]):
        k = first[u]
        c = cell[k]
        a, b = edges[local[k], 0], edges[local[k], 1]
        li = cval[c, a] < 0
        low_inside[u] = li
        if not li:
            a, b = b, a
        f0[u], f1[u] = cval[c, a], cval[c, b]
        for i in range(3):
            p0[u, i] = origin[i] + (idx[c, i] + (a >> i & 1)) * h
            p1[u, i] = origin[i] + (idx[c, i] + (b >> i & 1)) * h


@numba.njit(cache=True, parallel=True)
def fill_faces(mask, offsets, tstart, cases, slot, edge, faces):
    """Each cell's triangles from its case, as unique-edge (vertex) numbers."""
    for c in numba.prange(mask.shape[0]):
        t = tstart[c]
        cm = mask[c]
        for j in range(tstart[c + 1] - t):
            for q in range(3):
                faces[t + j, q] = edge[offsets[c] + slot[cm, cases[cm, j, q]]]


@numba.njit(cache=True, inline="always")
def _jacobi3(a, v):
    """Eigen-decompose the symmetric 3x3 `a` in place (cyclic Jacobi): a -> diag, v columns."""
    for i in range(3):
        for j in range(3):
            v[i, j] = 1.0 if i == j else 0.0
    for _sweep in range(12):
        off = a[0, 1] * a[0, 1] + a[0, 2] * a[0, 2] + a[1, 2] * a[1, 2]
        if off <= 1e-24 * (a[0, 0] * a[0, 0] + a[1, 1] * a[1, 1] + a[2, 2] * a[2, 2]) + 1e-300:
            return
        for p in range(2):
            for q in range(p + 1, 3):
                if a[p, q] == 0.0:
                    continue
                theta = (a[q, q] - a[p, p]) / (2.0 * a[p, q])
                t = (1.0 if theta >= 0 else -1.0) / (abs(theta) + np.sqrt(theta * theta + 1.0))
                c = 1.0 / np.sqrt(t * t + 1.0)
                s = t * c
                for k in range(3):  # a <- J^T a J, columns then rows
                    akp, akq = a[k, p], a[k, q]
                    a[k, p] = c * akp - s * akq
                    a[k, q] = s * akp + c * akq
                for k in range(3):
                    apk, aqk = a[p, k], a[q, k]
                    a[p, k] = c * apk - s * aqk
                    a[q, k] = s * apk + c * aqk
                for k in range(3):
                    vkp, vkq = v[k, p], v[k, q]
                    v[k, p] = c * vkp - s * vkq
                    v[k, q] = s * vkp + c * vkq


_QEF_CHUNK = 256  # cells per parallel task, sharing its scratch arrays


@numba.njit(cache=True, parallel=True, error_model="numpy")
def _newton(code, consts, nregs, out_reg, gcode, gconsts, gnregs, gouts, p, lo, h, steps):
    n = p.shape[0]
    for ci in numba.prange((n + CHUNK - 1) // CHUNK):
        s = ci * CHUNK
        m = min(CHUNK, n - s)
        regs = np.empty((nregs, CHUNK))
        gregs = np.empty((gnregs, CHUNK))
        buf = np.empty((3, CHUNK))
        for k in range(m):
            for a in range(3):
                buf[a, k] = p[s + k, a]
        for _ in range(steps):
            run_points(code, consts, regs, buf, m)
            run_points(gcode, gconsts, gregs, buf, m)
            for k in range(m):
                f = regs[out_reg, k]
                gx, gy, gz = gregs[gouts[0], k], gregs[gouts[1], k], gregs[gouts[2], k]
                g2 = gx * gx + gy * gy + gz * gz
                if not (np.isfinite(f) and g2 > 1e-300 and np.isfinite(g2)):
                    continue
                buf[0, k] -= f * gx / g2
                buf[1, k] -= f * gy / g2
                buf[2, k] -= f * gz / g2
                for a in range(3):
                    buf[a, k] = min(max(buf[a, k], lo[s + k, a]), lo[s + k, a] + h)
        for k in range(m):
            for a in range(3):
                p[s + k, a] = buf[a, k]


def newton_project(tape, gtape, p, lo, h, steps=2):
    """`steps` Newton steps p -= F grad F / |grad F|^2 in place, each point kept in its cell
    [lo, lo + h] (value and gradient tapes run together, chunk by chunk)."""
    _newton(tape.code, tape.consts, tape.nregs, int(tape.outs[0]), gtape.code, gtape.consts,
            gtape.nregs, gtape.outs, p, np.ascontiguousarray(lo), float(h), steps)
    return p


@numba.njit(cache=True, parallel=True, error_model="numpy")
def solve_qef(offsets, edge, roots, normals, lo, h, rel, out):
    """Per cell: argmin sum (n_i . (x - p_i))^2 over its crossings (roots p_i, unit normals
    n_i), from the mass point along the eigenvectors whose singular value is at least `rel`
    times the largest (1 of them on a smooth patch, 2 on an edge, 3 at a corner), clamped
    to the cell [lo, lo + h]."""
    m = offsets.shape[0] - 1
    for ci in numba.prange((m + _QEF_CHUNK - 1) // _QEF_CHUNK):
        a = np.empty((3, 3))
        v = np.empty((3, 3))
        atb = np.empty(3)
        mass = np.empty(3)
        for c in range(ci * _QEF_CHUNK, min(m, (ci + 1) * _QEF_CHUNK)):
            k0, k1 = offsets[c], offsets[c + 1]
            if k1 == k0:
                for i in range(3):
                    out[c, i] = lo[c, i] + 0.5 * h
                continue
            a[:] = 0.0
            atb[:] = 0.0
            mass[:] = 0.0
            for k in range(k0, k1):
                for i in range(3):
                    mass[i] += roots[edge[k], i]
            for i in range(3):
                mass[i] /= k1 - k0
            for k in range(k0, k1):
                u = edge[k]
                d = 0.0
                for i in range(3):
                    d += normals[u, i] * (roots[u, i] - mass[i])
                for i in range(3):
                    atb[i] += normals[u, i] * d
                    for j in range(3):
                        a[i, j] += normals[u, i] * normals[u, j]
            _jacobi3(a, v)
            top = max(a[0, 0], a[1, 1], a[2, 2])
            for i in range(3):
                out[c, i] = mass[i]
            for j in range(3):
                ev = a[j, j]
                if ev > 0 and ev >= rel * rel * top:  # singular value sqrt(ev) of the normals
                    w = 0.0
                    for i in range(3):
                        w += v[i, j] * atb[i]
                    w /= ev
                    for i in range(3):
                        out[c, i] += w * v[i, j]
            for i in range(3):
                out[c, i] = min(max(out[c, i], lo[c, i]), lo[c, i] + h)


@numba.njit(cache=True, parallel=True)
def _quad_cells(edge, cell, local, edges, quad):
    """The 4 cells around each crossing edge, counter-clockwise about its axis."""
    for k in numba.prange(edge.shape[0]):
        e = local[k]
        ax = e // 4  # CUBE_EDGES: 4 x edges, then y, then z
        low = edges[e, 0]
        u = low >> (ax + 1) % 3 & 1
        v = low >> (ax + 2) % 3 & 1
        quad[edge[k], (u ^ v) + 2 * v] = cell[k]  # (0,0) (1,0) (1,1) (0,1): 0 1 2 3


@numba.njit(cache=True, parallel=True)
def _quad_triangles(quad, low_inside, verts, tris):
    """Two triangles per complete quad, split along its shorter diagonal, wound so that the
    normal points from the inside end of the edge to the outside one; -1 where incomplete."""
    for q in numba.prange(quad.shape[0]):
        if low_inside[q]:
            c0, c1, c2, c3 = quad[q, 0], quad[q, 1], quad[q, 2], quad[q, 3]
        else:  # the normal points down the axis: the other way round
            c0, c1, c2, c3 = quad[q, 3], quad[q, 2], quad[q, 1], quad[q, 0]
        if c0 < 0 or c1 < 0 or c2 < 0 or c3 < 0:
            for i in range(3):
                tris[2 * q, i] = -1
                tris[2 * q + 1, i] = -1
            continue
        d02 = 0.0
        d13 = 0.0
        for i in range(3):
            d02 += (verts[c0, i] - verts[c2, i]) ** 2
            d13 += (verts[c1, i] - verts[c3, i]) ** 2
        if d13 < d02:  # split along 1-3 instead of 0-2
            c0, c1, c2, c3 = c1, c2, c3, c0
        tris[2 * q, 0], tris[2 * q, 1], tris[2 * q, 2] = c0, c1, c2
        tris[2 * q + 1, 0], tris[2 * q + 1, 1], tris[2 * q + 1, 2] = c0, c2, c3


def dual_faces(edge, cell, local, edges, low_inside, nedges, verts):
    """Dual contouring's triangles (2 per crossing edge, its 4 cells' vertices); rows of -1
    where an edge lacks a cell (only at the root cube's rim)."""
    quad = np.full((nedges, 4), -1, dtype=np.int64)
    _quad_cells(edge, cell, local, edges, quad)
    tris = np.empty((2 * nedges, 3), dtype=np.int64)
    _quad_triangles(quad, low_inside, verts, tris)
    return tris
