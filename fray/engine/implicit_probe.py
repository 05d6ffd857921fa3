"""numba: the any-hit point probes, the shadow marcher's short cut to a blocked ray.

An any-hit (shadow) ray only needs to know whether it is blocked, and that nothing
before the reported t is.  So instead of halving an undecided piece down to eps, F is
evaluated at the piece's end (`_probe_points`); a defined value on the other side of
the ray's last proven piece proves a crossing inside the piece (`_probe_crossings`),
and the ray is HIT at the piece's start.  Only for fields the mean-value form may take
(continuous: no jumps).  The point tape calls sit in `implicit_kernels._march_chunk`.
"""

from .implicit_roots import _points_at
from .implicit_state import STATUS_HIT, _inside, _step


@_step
def _probed(lanes, r, eps):
    """Whether lane r's undecided piece gets a point probe: longer than eps (shorter ones
    are root candidates, whose ends are evaluated anyway) and after a proven piece."""
    return lanes.side[r] != 0 and lanes.t_end[r] - lanes.t[r] > eps


@_step
def _probe_points(rays, s, eps, nund, lanes, lists, pts):
    """Any-hit rays (see `_probe_crossings`): the end of each `_probed` undecided piece,
    as lane cand[k] and point pts[:, k].  Returns their number."""
    active, undecided, cand = lists.active, lists.undecided, lists.cand
    nprobe = 0
    for q in range(nund):
        r = active[undecided[q]]
        if _probed(lanes, r, eps):
            cand[nprobe] = r
            nprobe += 1
    _points_at(rays, s, lanes.t_end, cand, nprobe, pts)
    return nprobe


@_step
def _probe_crossings(res, s, eps, nund, lanes, work, lists):
    """A shortcut for any-hit rays: given F at the probed piece ends (`_probe_points`,
    f_val in the same order), a defined value on the other side of the ray's last
    proven piece proves a crossing in [t, t_end] (F is continuous there: only fields the
    mean-value form may take come here), so the ray is HIT at once, at t: all of
    [t0, t] is proven free, so t is no later than the first crossing (callers of an
    any-hit query want to know whether the ray is blocked, and that nothing before t
    is).  Without it the ray would halve down to eps pieces first (screw shadow rays:
    23.7 steps per blocked ray), and a chord thinner than eps between two probes is
    caught that the eps pieces step over.  The hit rays leave the undecided list
    (compacted in place).  Returns the number left."""
    t_hit, status = res.t_hit, res.status
    t, side = lanes.t, lanes.side
    active, undecided = lists.active, lists.undecided
    f_val = work.f_val
    k = 0
    left = 0
    for q in range(nund):
        j = undecided[q]
        r = active[j]
        if _probed(lanes, r, eps):
            f = f_val[k]
            k += 1
            if f == f and _inside(f) != (side[r] < 0):
                t_hit[s + r] = t[r]
                status[s + r] = STATUS_HIT
                continue
        undecided[left] = j
        left += 1
    return left
