"""numba kernels behind `bvh.py`: a binned-SAH BVH over boxes, and its traversal.

The tree is one flat float64 array ``nodes`` (m, NODE), one 64-byte cache line per
node: lo xyz, hi xyz (BOX), CHILD the first child of an interior node (its sibling is
child + 1, so siblings are adjacent in memory) or the first primitive of a leaf, and
COUNT the number of primitives of a leaf, 0 for an interior node (both exact integers
stored as floats). Interleaving matters: on a million primitives each node visit is a
cache miss, and separate box/child/count arrays made it three. Leaves hold contiguous
ranges of the primitives sorted by ``order`` (the caller stores its rows in that order).

Building and traversal are iterative with explicit stacks (no recursion limit; the
traversal stack is sized by the tree's depth, which the build returns). Traversal is
front to back: both children's entry distances are computed and the nearer is visited
first, the farther pushed with its entry distance and skipped if a closer hit has been
found by the time it is popped.
"""

import numpy as np
from numba import njit

from .quadric_kernels import intersect_prim, prim_normal

__all__ = ["build_kernel", "closest_kernel", "occluded_kernel", "trace", "trace_ray", "BINS",
           "MAX_LEAF", "MIN_SPLIT", "NODE", "BOX", "CHILD", "COUNT"]

NODE, BOX, CHILD, COUNT = 8, 0, 6, 7  # node row width; columns: box (6), child, count

BINS = 16        # SAH candidate planes per node, on the longest centroid axis
MAX_LEAF = 8     # more primitives than this are always split (if they can be)
MIN_SPLIT = 2    # this many or fewer are a leaf without a SAH test (halves the nodes)
_C_TRAVERSE = 1.0  # cost of a node visit relative to ...
_C_PRIM = 2.0      # ... one quadric test (a few box tests' worth)
_OPTS = dict(cache=True, nogil=True, error_model="numpy")
# The traversal kernels run without numba's reference counting: with it, every ray paid
# an atomic incref/decref of each array at each inlined call (numba's pruning gives up on
# the traversal's loops), 3/4 of their time, and more when two threads share the counts.
# They allocate nothing (the caller passes the stacks), so they need none.
_NO_NRT = dict(_OPTS, _nrt=False)


@njit(**dict(_OPTS, inline="always"))
def _half_area(x0, y0, z0, x1, y1, z1):  # pragma: no cover
    ex, ey, ez = x1 - x0, y1 - y0, z1 - z0
    return ex * ey + ey * ez + ez * ex


@njit(**dict(_OPTS, inline="always"))
def _grow(acc, a, rec, k):  # pragma: no cover
    """Grow acc[a, :6] (box) and acc[a, 6:] (centroid box) by record k."""
    for j in range(3):
        lo, hi = rec[k, j], rec[k, 3 + j]
        c = lo + hi
        acc[a, j] = min(acc[a, j], lo)
        acc[a, 3 + j] = max(acc[a, 3 + j], hi)
        acc[a, 6 + j] = min(acc[a, 6 + j], c)
        acc[a, 9 + j] = max(acc[a, 9 + j], c)


@njit(**dict(_OPTS, inline="always"))
def _empty(acc, a):  # pragma: no cover
    for j in range(3):
        acc[a, j] = acc[a, 6 + j] = np.inf
        acc[a, 3 + j] = acc[a, 9 + j] = -np.inf


@njit(**dict(_OPTS, inline="always"))
def _merge(dst, a, src, b):  # pragma: no cover
    for j in range(3):
        dst[a, j] = min(dst[a, j], src[b, j])
        dst[a, 3 + j] = max(dst[a, 3 + j], src[b, 3 + j])
        dst[a, 6 + j] = min(dst[a, 6 + j], src[b, 6 + j])
        dst[a, 9 + j] = max(dst[a, 9 + j], src[b, 9 + j])


@njit(**_OPTS)
def build_kernel(rec, order, nodes, work, wbox, bins, right, acc, kids, bin_count,
                 right_count, state, all_axes):  # pragma: no cover
    """Build the tree over records ``rec`` (n, 6) = lo xyz, hi xyz of each box, each
    node split on its longest centroid axis or, with ``all_axes``, on the best of all
    three (an axis with no centroid extent skipped; on equal costs the longest wins),
    and then also a node of MIN_SPLIT or fewer primitives only where the SAH says a
    leaf is cheaper (two spheres in one leaf cost two sphere tests per ray entering
    their common box, more than two box tests).

    ``rec`` and ``order`` (n,) are permuted together in place, so the binning and
    partition passes stream through memory instead of gathering; each node's box and
    centroid box come from its parent's bins, so a node costs two passes (bin,
    partition; four with ``all_axes``). ``nodes`` needs room for 2n - 1 rows.

    The caller owns every array (a kernel that allocates makes numba import its array
    implementations when the cached kernel loads: 25 ms of CPU per process, measured):
    ``work`` (k, 4) int64 and ``wbox`` (k, 12) are the stack of pending nodes (node,
    start, end, depth; their box + centroid box), about one node per level; ``bins``
    and ``right`` (BINS, 12), ``acc`` (1, 12), ``kids`` (2, 12), ``bin_count`` and
    ``right_count`` (BINS,) int64 are scratch. ``state`` (3,) int64 = pending nodes,
    nodes made, depth, all 0 to start. Returns False when the stack is full: the caller
    grows ``work`` and ``wbox`` (keeping their first state[0] rows) and calls again, which
    goes on where it stopped; True when done (state[1] nodes, depth state[2])."""
    n = rec.shape[0]
    if n == 0:
        return True
    top, n_nodes, max_depth = state[0], state[1], state[2]
    if n_nodes == 0:
        _empty(wbox, 0)
        for k in range(n):
            _grow(wbox, 0, rec, k)
        work[0, 0], work[0, 1], work[0, 2], work[0, 3] = 0, 0, n, 1
        top = 1
        n_nodes = 1
        max_depth = 1
    while top > 0:
        if top + 1 > work.shape[0]:  # no room for this node's two children
            state[0], state[1], state[2] = top, n_nodes, max_depth
            return False
        top -= 1
        node, s, e, depth = work[top, 0], work[top, 1], work[top, 2], work[top, 3]
        max_depth = max(max_depth, depth)
        for j in range(6):
            nodes[node, BOX + j] = wbox[top, j]
        m = e - s
        min_split = 1 if all_axes else MIN_SPLIT
        split = -1  # bins left of the chosen plane, or -1 for "no split"
        mid = s
        axis, c0, scale, nbins = 0, 0.0, 0.0, 1
        best = np.inf
        if m > min_split:
            longest = 0
            for j in range(1, 3):
                if wbox[top, 9 + j] - wbox[top, 6 + j] > \
                        wbox[top, 9 + longest] - wbox[top, 6 + longest]:
                    longest = j
            for j in range(3 if all_axes else 1):
                ax = (longest + j) % 3
                lo_c = wbox[top, 6 + ax]
                extent = wbox[top, 9 + ax] - lo_c
                if not extent > 0.0:
                    continue
                nb = min(BINS, m + 2)  # small nodes: fewer bins, less per-node overhead
                sc = nb * (1.0 - 1e-12) / extent
                for q in range(nb):
                    bin_count[q] = 0
                    _empty(bins, q)
                for k in range(s, e):
                    q = min(nb - 1, int((rec[k, ax] + rec[k, 3 + ax] - lo_c) * sc))
                    bin_count[q] += 1
                    _grow(bins, q, rec, k)
                _empty(acc, 0)
                total = 0
                for q in range(nb - 1, 0, -1):
                    _merge(acc, 0, bins, q)
                    total += bin_count[q]
                    right_count[q] = total
                    _empty(right, q)
                    _merge(right, q, acc, 0)
                _empty(acc, 0)
                total = 0
                for q in range(nb - 1):
                    _merge(acc, 0, bins, q)
                    total += bin_count[q]
                    if total == 0 or right_count[q + 1] == 0:
                        continue
                    r = q + 1
                    cost = total * _half_area(acc[0, 0], acc[0, 1], acc[0, 2], acc[0, 3],
                                              acc[0, 4], acc[0, 5]) \
                        + right_count[r] * _half_area(right[r, 0], right[r, 1], right[r, 2],
                                                      right[r, 3], right[r, 4], right[r, 5])
                    if cost < best:
                        best, split = cost, r
                        axis, c0, scale, nbins = ax, lo_c, sc, nb
                        _empty(kids, 0)
                        _merge(kids, 0, acc, 0)
                        _empty(kids, 1)
                        _merge(kids, 1, right, r)
            area = _half_area(wbox[top, 0], wbox[top, 1], wbox[top, 2], wbox[top, 3],
                              wbox[top, 4], wbox[top, 5])
            if split > 0 and m <= MAX_LEAF and area > 0.0 and \
                    _C_TRAVERSE + _C_PRIM * best / area >= _C_PRIM * m:
                split = -1  # a leaf is cheaper
            elif split > 0:
                i, j = s, e - 1
                while i <= j:
                    if min(nbins - 1, int((rec[i, axis] + rec[i, 3 + axis] - c0) * scale)) < split:
                        i += 1
                    else:
                        for u in range(6):
                            rec[i, u], rec[j, u] = rec[j, u], rec[i, u]
                        order[i], order[j] = order[j], order[i]
                        j -= 1
                mid = i
        if split < 0 and m > MAX_LEAF:
            # identical centroids: any halving is as good as another
            mid = s + m // 2
            split = 0
            _empty(kids, 0)
            _empty(kids, 1)
            for k in range(s, mid):
                _grow(kids, 0, rec, k)
            for k in range(mid, e):
                _grow(kids, 1, rec, k)
        if split < 0 or m <= min_split:
            nodes[node, CHILD] = s
            nodes[node, COUNT] = m
            continue
        left = n_nodes
        n_nodes += 2
        nodes[node, CHILD] = left
        nodes[node, COUNT] = 0
        work[top, 0], work[top, 1], work[top, 2], work[top, 3] = left + 1, mid, e, depth + 1
        _empty(wbox, top)
        _merge(wbox, top, kids, 1)
        work[top + 1, 0], work[top + 1, 1], work[top + 1, 2], work[top + 1, 3] = \
            left, s, mid, depth + 1
        _empty(wbox, top + 1)
        _merge(wbox, top + 1, kids, 0)
        top += 2
    state[0], state[1], state[2] = 0, n_nodes, max_depth
    return True


@njit(**dict(_OPTS, inline="always"))
def _enter(nodes, k, ox, oy, oz, ix, iy, iz, tfar):  # pragma: no cover
    """Entry distance of the ray into node k's box within [0, tfar], or inf."""
    t0 = (nodes[k, BOX] - ox) * ix
    t1 = (nodes[k, BOX + 3] - ox) * ix
    tn, tf = min(t0, t1), max(t0, t1)
    t0 = (nodes[k, BOX + 1] - oy) * iy
    t1 = (nodes[k, BOX + 4] - oy) * iy
    tn, tf = max(tn, min(t0, t1)), min(tf, max(t0, t1))
    t0 = (nodes[k, BOX + 2] - oz) * iz
    t1 = (nodes[k, BOX + 5] - oz) * iz
    tn, tf = max(tn, min(t0, t1), 0.0), min(tf, max(t0, t1), tfar)
    return tn if tn <= tf else np.inf


@njit(**dict(_OPTS, inline="always"))
def _inverse(d):  # pragma: no cover
    """1 / d, with a huge finite value for 0 so that 0 * it is 0, never NaN."""
    return 1.0 / d if d != 0.0 else np.copysign(1e300, d)


@njit(**dict(_OPTS, inline="always"))
def trace(ox, oy, oz, dx, dy, dz, tmax, nodes, prims, inv, n_bvh,
           stack_node, stack_t, any_hit):  # pragma: no cover
    """(t, sorted primitive index or -1, part) of the closest hit (or, with ``any_hit``,
    the first found) in (0, tmax]. Primitives from n_bvh on are unbounded: tested
    first, one by one."""
    best, arg, arg_part = tmax, -1, -1
    for i in range(n_bvh, prims.shape[0]):
        t, part = intersect_prim(prims, inv, i, ox, oy, oz, dx, dy, dz, best)
        if part >= 0 and (arg < 0 or t < best):
            best, arg, arg_part = t, i, part
            if any_hit:
                return best, arg, arg_part
    if n_bvh == 0:
        return best, arg, arg_part
    ix, iy, iz = _inverse(dx), _inverse(dy), _inverse(dz)
    if _enter(nodes, 0, ox, oy, oz, ix, iy, iz, best) == np.inf:
        return best, arg, arg_part
    node = 0
    sp = 0
    while True:
        m = int(nodes[node, COUNT])
        if m > 0:
            first = int(nodes[node, CHILD])
            for i in range(first, first + m):
                t, part = intersect_prim(prims, inv, i, ox, oy, oz, dx, dy, dz, best)
                if part >= 0 and (arg < 0 or t < best):
                    best, arg, arg_part = t, i, part
                    if any_hit:
                        return best, arg, arg_part
        else:
            c = int(nodes[node, CHILD])
            t0 = _enter(nodes, c, ox, oy, oz, ix, iy, iz, best)
            t1 = _enter(nodes, c + 1, ox, oy, oz, ix, iy, iz, best)
            if t0 != np.inf or t1 != np.inf:
                if t1 < t0:
                    near, far, t_far = c + 1, c, t0
                else:
                    near, far, t_far = c, c + 1, t1
                if t_far != np.inf:
                    stack_node[sp] = far
                    stack_t[sp] = t_far
                    sp += 1
                node = near
                continue
        # pop the next box not already beyond the closest hit
        node = -1
        while sp > 0:
            sp -= 1
            if stack_t[sp] <= best:
                node = stack_node[sp]
                break
        if node < 0:
            return best, arg, arg_part


@njit(**_NO_NRT)
def trace_ray(ox, oy, oz, dx, dy, dz, tmax, nodes, prims, inv, n_bvh, stack_node, stack_t,
              any_hit):  # pragma: no cover
    """`trace` compiled as a function of its own, for the path integrator's fused kernel:
    inlined at its closest and its shadow query, the traversal and its intersectors
    were compiled twice more (~23 s of CPU each, cold). It passes any_hit as a runtime
    bool, so one copy serves both. The kernels below inline `trace`: the call costs
    them 6-11 % per ray (measured)."""
    return trace(ox, oy, oz, dx, dy, dz, tmax, nodes, prims, inv, n_bvh, stack_node, stack_t,
                 any_hit)


@njit(**_NO_NRT)
def closest_kernel(a, b, origins, dirs, tmax, nodes, prims, inv, order, n_bvh,
                   stack_node, stack_t, t_out, prim_out, normal_out):  # pragma: no cover
    """Closest hits of rays a..b: t (inf on a miss), original primitive index (-1),
    unit outward normal (zeros on a miss). ``stack_node`` (int64) and ``stack_t`` hold
    depth + 1 entries, the caller's (see `build_kernel` on why kernels allocate none)."""
    for r in range(a, b):
        ox, oy, oz = origins[r, 0], origins[r, 1], origins[r, 2]
        dx, dy, dz = dirs[r, 0], dirs[r, 1], dirs[r, 2]
        t, i, part = trace(ox, oy, oz, dx, dy, dz, tmax[r], nodes, prims, inv,
                           n_bvh, stack_node, stack_t, False)
        if i < 0:
            t_out[r] = np.inf
            prim_out[r] = -1
            normal_out[r, 0] = normal_out[r, 1] = normal_out[r, 2] = 0.0
            continue
        t_out[r] = t
        prim_out[r] = order[i]
        nx, ny, nz = prim_normal(prims, inv, i, part, ox, oy, oz, dx, dy, dz, t)
        normal_out[r, 0], normal_out[r, 1], normal_out[r, 2] = nx, ny, nz


@njit(**_NO_NRT)
def occluded_kernel(a, b, origins, dirs, tmax, rows, nodes, prims, inv, n_bvh, stack_node,
                    stack_t, out):  # pragma: no cover
    """True for rays a..b that hit anything in (0, tmax] (stops at the first hit); with
    ``rows`` not empty, item r is ray rows[r] (gathered here, not copied first). Stacks
    as in `closest_kernel`."""
    gather = rows.shape[0] > 0
    for r in range(a, b):
        k = rows[r] if gather else r
        _, i, _ = trace(origins[k, 0], origins[k, 1], origins[k, 2], dirs[k, 0], dirs[k, 1],
                        dirs[k, 2], tmax[k], nodes, prims, inv, n_bvh,
                        stack_node, stack_t, True)
        out[r] = i >= 0
