"""numba kernel of the particle sampler: Gaussian repulsion between neighbours on a cell grid.

Particles are bucketed in cubic cells of side >= 3 sigma_max (a counting
sort), so each one looks at the 27 cells around it, not at all the others.
"""

import math

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def _around(pos, i, origin, cell, dims):
    """The ranges of grid cells (x0, x1, y0, y1, z0, z1) next to particle i's own."""
    cx = min(max(int((pos[i, 0] - origin[0]) / cell), 0), dims[0] - 1)
    cy = min(max(int((pos[i, 1] - origin[1]) / cell), 0), dims[1] - 1)
    cz = min(max(int((pos[i, 2] - origin[2]) / cell), 0), dims[2] - 1)
    return (max(cx - 1, 0), min(cx + 2, dims[0]), max(cy - 1, 0), min(cy + 2, dims[1]),
            max(cz - 1, 0), min(cz + 2, dims[2]))


@numba.njit(cache=True)
def bucket(pos, origin, cell, dims):
    """(order, start): particles sorted by cell, and each cell's first index (size cells+1)."""
    n = pos.shape[0]
    ncell = dims[0] * dims[1] * dims[2]
    key = np.empty(n, dtype=np.int64)
    c = np.empty(3, dtype=np.int64)
    for i in range(n):
        for a in range(3):
            c[a] = min(max(int((pos[i, a] - origin[a]) / cell), 0), dims[a] - 1)
        key[i] = (c[0] * dims[1] + c[1]) * dims[2] + c[2]
    start = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        start[key[i] + 1] += 1
    for k in range(ncell):
        start[k + 1] += start[k]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        order[fill[key[i]]] = i
        fill[key[i]] += 1
    return order, start


@numba.njit(cache=True, parallel=True)
def repulse(pos, sigma, origin, cell, dims, order, start, vel, energy, dsigma):
    """Per particle: repulsion velocity, energy E_i = sum exp(-r^2 / 2 sigma_i^2), dE_i/dsigma_i.

    The velocity follows Witkin and Heckbert: each neighbour pushes with both
    particles' kernels, so a large particle and a small one repel symmetrically.
    """
    n = pos.shape[0]
    for i in numba.prange(n):
        si2 = sigma[i] * sigma[i]
        e = 0.0
        de = 0.0
        vx = vy = vz = 0.0
        x0, x1, y0, y1, z0, z1 = _around(pos, i, origin, cell, dims)
        for gx in range(x0, x1):
            for gy in range(y0, y1):
                for gz in range(z0, z1):
                    k = (gx * dims[1] + gy) * dims[2] + gz
                    for s in range(start[k], start[k + 1]):
                        j = order[s]
                        if j == i:
                            continue
                        dx = pos[i, 0] - pos[j, 0]
                        dy = pos[i, 1] - pos[j, 1]
                        dz = pos[i, 2] - pos[j, 2]
                        r2 = dx * dx + dy * dy + dz * dz
                        sj2 = sigma[j] * sigma[j]
                        ei = math.exp(-0.5 * r2 / si2) if r2 < 9.0 * si2 else 0.0
                        ej = math.exp(-0.5 * r2 / sj2) if r2 < 9.0 * sj2 else 0.0
                        e += ei
                        de += r2 / (si2 * sigma[i]) * ei
                        w = ei + ej * si2 / sj2
                        vx += dx * w
                        vy += dy * w
                        vz += dz * w
        vel[i, 0] = vx
        vel[i, 1] = vy
        vel[i, 2] = vz
        energy[i] = e
        dsigma[i] = de


@numba.njit(cache=True, parallel=True)
def nearest(pos, origin, cell, dims, order, start):
    """Distance to the nearest other particle among the 27 cells around each one (inf: none)."""
    n = pos.shape[0]
    out = np.empty(n)
    for i in numba.prange(n):
        best = np.inf
        x0, x1, y0, y1, z0, z1 = _around(pos, i, origin, cell, dims)
        for gx in range(x0, x1):
            for gy in range(y0, y1):
                for gz in range(z0, z1):
                    k = (gx * dims[1] + gy) * dims[2] + gz
                    for s in range(start[k], start[k + 1]):
                        j = order[s]
                        if j != i:
                            d = 0.0
                            for a in range(3):
                                d += (pos[i, a] - pos[j, a]) ** 2
                            best = min(best, d)
        out[i] = math.sqrt(best)
    return out
