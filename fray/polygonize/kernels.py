"""numba kernels of the polygonizer: triangles of the leaf cubes' tetrahedra, cell by cell.

Two passes over the cells (count, then fill at prefix-sum offsets) so the
cells run in parallel and the output is allocated once.
"""

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def _tet_mask(inv, uin, tets, c, t):
    m = 0
    for v in range(4):
        if uin[inv[c, tets[t, v]]]:
            m |= 1 << v
    return m


@numba.njit(cache=True, parallel=True)
def count_triangles(inv, uin, tets, ntri):
    """Triangles per cell: `ntri[mask]` summed over the cell's six tetrahedra."""
    m = inv.shape[0]
    out = np.zeros(m, dtype=np.int64)
    for c in numba.prange(m):
        s = 0
        for t in range(6):
            s += ntri[_tet_mask(inv, uin, tets, c, t)]
        out[c] = s
    return out


@numba.njit(cache=True, parallel=True)
def fill_triangles(inv, uin, ukeys, upos, tets, edges, cases, offsets, ekey, ends):
    """Per triangle corner: the global edge key and the edge's (inside, outside) corner ids.

    Faces are oriented by the edge midpoints (a triangle that is never
    degenerate): their normal points from the inside corners to the outside ones.
    """
    m = inv.shape[0]
    for c in numba.prange(m):
        k = offsets[c]
        for t in range(6):
            mask = _tet_mask(inv, uin, tets, c, t)
            if mask == 0 or mask == 15:
                continue
            cin = np.zeros(3)
            cout = np.zeros(3)
            nin = 0
            for v in range(4):
                g = inv[c, tets[t, v]]
                if uin[g]:
                    nin += 1
                    for a in range(3):
                        cin[a] += upos[g, a]
                else:
                    for a in range(3):
                        cout[a] += upos[g, a]
            for a in range(3):
                cin[a] /= nin
                cout[a] /= 4 - nin
            for j in range(2):
                if cases[mask, j, 0] < 0:
                    break
                mid = np.empty((3, 3))
                for q in range(3):
                    e = cases[mask, j, q]
                    la, lb = tets[t, edges[e, 0]], tets[t, edges[e, 1]]
                    ga, gb = inv[c, la], inv[c, lb]
                    ekey[k, q] = ukeys[ga] * 8 + (la ^ lb)
                    if uin[ga]:
                        ends[k, q, 0], ends[k, q, 1] = ga, gb
                    else:
                        ends[k, q, 0], ends[k, q, 1] = gb, ga
                    for a in range(3):
                        mid[q, a] = 0.5 * (upos[ga, a] + upos[gb, a])
                ux, uy, uz = mid[1, 0] - mid[0, 0], mid[1, 1] - mid[0, 1], mid[1, 2] - mid[0, 2]
                vx, vy, vz = mid[2, 0] - mid[0, 0], mid[2, 1] - mid[0, 1], mid[2, 2] - mid[0, 2]
                nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
                d = (nx * (cout[0] - cin[0]) + ny * (cout[1] - cin[1])
                     + nz * (cout[2] - cin[2]))
                if d < 0:  # swap corners 1 and 2
                    ekey[k, 1], ekey[k, 2] = ekey[k, 2], ekey[k, 1]
                    ends[k, 1, 0], ends[k, 2, 0] = ends[k, 2, 0], ends[k, 1, 0]
                    ends[k, 1, 1], ends[k, 2, 1] = ends[k, 2, 1], ends[k, 1, 1]
                k += 1
