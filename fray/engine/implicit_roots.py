"""numba: the marcher's root steps, from a short undecided piece to the hit.

A piece no longer than eps that no enclosure proved free (`implicit_kernels`) is a
root candidate.  F at its two ends decides (`_find_brackets`): a change of side
brackets a root, no change means the piece at most touches the surface and the ray
steps on.  In each bracket, false position with the Illinois rule (bisection where a
value is undefined) pins the root `refine` times (`_secant_points`, then F at those
points, then `_update_brackets`), and `_report_hits` reports the last point on the
ray's starting side.  The tape interpreter calls between these steps sit in
`implicit_kernels._march_chunk` (see `implicit_state._step`).
"""

from collections import namedtuple

from .implicit_state import FLAG_NAN, STATUS_HIT, _accept, _inside, _step

__all__ = ["Brackets"]

# Per lane, while the ray refines a root in [ta, tb].
#   ta, tb        bracket ends: ta still on the ray's starting side, tb past the crossing
#   fa, fb        F at ta and tb, scaled down by the Illinois rule
#   start_inside  the ray's starting side (F(ta) <= 0)
#   t_try         the point tried in the current refinement step
#   kept          the end that stayed in the last step: 0 none yet, 1 ta, 2 tb
Brackets = namedtuple("Brackets", "ta tb fa fb start_inside t_try kept")



@_step
def _points_at(rays, s, tau, cand, n, pts):
    """pts[:, j] = o + τd of ray s + cand[j] at τ = tau[cand[j]]."""
    origins, dirs = rays.origins, rays.dirs
    for j in range(n):
        r = cand[j]
        g = s + r
        for a in range(3):
            pts[a, j] = origins[g, a] + tau[r] * dirs[g, a]


@_step
def _find_brackets(rays, res, s, ncand, lanes, brackets, work, cand):
    """Given F at each candidate piece's start (f_start) and end (f_val): a change of
    side (F <= 0 is inside; NaN counts as outside) brackets a root, so the piece becomes
    the bracket [ta, tb] and its lane stays in `cand` (compacted in place).  Otherwise
    the piece at most touches the surface: the ray accepts it on its end's side,
    keeping h.  A NaN value flags the ray.  Returns the number of brackets."""
    t1 = rays.t1
    t_hit, status, flags = res
    t, h, t_end, mvf_len, side, shrunk = lanes
    ta, tb, fa, fb, start_inside, t_try, kept = brackets
    f_start, f_val = work.f_start, work.f_val
    nbr = 0
    for j in range(ncand):
        r = cand[j]
        g = s + r
        f0 = f_start[j]
        f1 = f_val[j]
        if f0 != f0 or f1 != f1:
            flags[g] |= FLAG_NAN
        if _inside(f0) != _inside(f1):
            ta[r] = t[r]
            tb[r] = t_end[r]
            fa[r] = f0
            fb[r] = f1
            start_inside[r] = _inside(f0)
            kept[r] = 0
            cand[nbr] = r
            nbr += 1
        else:
            _accept(t, t_end, h, side, shrunk, t1, t_hit, status, r, g,
                    -1 if _inside(f1) else 1, 1.0)
    return nbr


@_step
def _secant_or_mid(ta, tb, fa, fb):
    """The zero of the secant through (ta, fa), (tb, fb) when both values are defined
    and differ, kept 1e-3 of the width inside the bracket (a secant hugging an end
    tries just beside it, so that end's side closes in: a midpoint there would only
    halve the bracket); else the midpoint."""
    w = tb - ta
    tm = 0.5 * (ta + tb)
    if fa == fa and fb == fb and fa != fb:
        ts = ta - fa * w / (fb - fa)
        tm = min(max(ts, ta + 1e-3 * w), tb - 1e-3 * w)
    return tm


@_step
def _secant_points(rays, s, nbr, brackets, work, cand):
    """The point each bracket tries next: t_try from `_secant_or_mid`, and o + t_try·d."""
    ta, t_try = brackets.ta, brackets.t_try
    tb, fa, fb = brackets.tb, brackets.fa, brackets.fb
    for j in range(nbr):
        r = cand[j]
        t_try[r] = _secant_or_mid(ta[r], tb[r], fa[r], fb[r])
    _points_at(rays, s, t_try, cand, nbr, work.pts)


@_step
def _update_brackets(nbr, brackets, work, cand):
    """False position with the Illinois rule: the end on F(t_try)'s side moves to t_try
    and takes its value; when the same end stays twice in a row, its value halves, so
    the secant cannot pin one end of a convex F.  Converges superlinearly (order ~1.44
    per evaluation): cos x = x on [0, 1] has ta 4e-10 from the root after 8 steps,
    where halving at every step only halved the bracket per step (see
    tests/engine/test_march_steps.py)."""
    ta, tb, fa, fb, start_inside, t_try, kept = brackets
    f_val = work.f_val
    for j in range(nbr):
        r = cand[j]
        fm = f_val[j]
        if _inside(fm) == start_inside[r]:
            ta[r] = t_try[r]
            fa[r] = fm
            if kept[r] == 2:
                fb[r] *= 0.5
            kept[r] = 2
        else:
            tb[r] = t_try[r]
            fb[r] = fm
            if kept[r] == 1:
                fa[r] *= 0.5
            kept[r] = 1


@_step
def _report_hits(res, s, nbr, brackets, cand):
    """A refined ray hits at ta, the last point known on its starting side."""
    t_hit, status = res.t_hit, res.status
    ta = brackets.ta
    for j in range(nbr):
        r = cand[j]
        t_hit[s + r] = ta[r]
        status[s + r] = STATUS_HIT
