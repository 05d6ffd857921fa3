"""numba kernel: robust ray marching of any traced field by interval root isolation.

No `max_gradient` is needed.  Each ray walks its segment [t0, t1] front to back in
pieces [t, t + h].  A piece is skipped when an enclosure of F over it excludes 0 (a
proof that no surface lies there) and halved otherwise.  Two enclosures are tried,
the cheap one first: the plain interval extension of the tape over the piece's
bounding box, then, for continuous fields on pieces short enough to pay, the
mean-value form along the ray, F(mid) ± max|∇F·d|·h/2.  A piece no longer than
`eps` whose end values lie on different sides holds a root, which false position
(Illinois-style) pins down, with bisection where a value is undefined.  Skipped
pieces double in length, so empty space costs a few steps, and no step can jump over
a surface the way a mis-tuned sphere tracer can.

Rays run in chunks of CHUNK lanes so the tape interpreters share each
instruction's decoding across many rays.  `_march_chunk` is the loop; one step of
it, for all the chunk's active rays at once:

1. `_piece_boxes`      boxes of the rays' next pieces, enclosed by the interval tape;
2. `_triage`           pieces proven free are accepted (`_accept`), short undecided
3. `_mean_value_test`  ones get the mean-value form (`_midpoints` feed it);
4. `_halve_or_pick`    undecided pieces longer than eps are halved, others kept;
5. `_find_brackets`    F at the kept pieces' ends: a change of side is a bracket;
6. `_secant_points`,   false position in every bracket, `refine` times,
   `_update_brackets`  then `_report_hits`;
7. `_compact`          finished rays leave the active list.
"""

from collections import namedtuple

import numba
import numpy as np

from ..expr.kernels import CHUNK, run_intervals, run_points

__all__ = ["march", "STATUS_HIT", "STATUS_MISS", "STATUS_LIMIT", "FLAG_NAN"]

STATUS_ACTIVE = 0
STATUS_HIT = 1
STATUS_MISS = 2
STATUS_LIMIT = 3
FLAG_NAN = 1
# pieces shorter than this fraction of the ray's span try the mean-value form; on longer
# ones the gradient's enclosure is too wide to help and only costs time
MVF_FRACTION = 1.0 / 64.0
# rays tested together, one enclosure over the union of their pieces' boxes, before
# each ray's own (neighbouring rays of a chunk are neighbouring pixels)
GROUP = 16

# The marcher's state, per chunk.  "Lane" r is ray s + r of the chunk starting at s;
# "slot" j is a position in the list being processed (slot j of the active list holds
# lane active[j]); the interpreters read and write by slot.

# Per lane, kept from step to step.
#   t        start of the ray's current piece (all of [t0, t] is proven free)
#   h        length of the next piece to try
#   t_end    end of the current piece: min(t + h, t1)
#   mvf_len  pieces no longer than this try the mean-value form (adapted per ray)
#   side     side of the last proven piece: +1 outside, -1 inside, 0 none yet
Lanes = namedtuple("Lanes", "t h t_end mvf_len side")

# Per lane, while the ray refines a root in [ta, tb].
#   ta, tb        bracket ends: ta still on the ray's starting side, tb past the crossing
#   fa, fb        F at ta and tb, scaled down by the Illinois rule
#   start_inside  the ray's starting side (F(ta) <= 0)
#   t_try         the point tried in the current refinement step
#   kept          the end that stayed in the last step: 0 none yet, 1 ta, 2 tb
Brackets = namedtuple("Brackets", "ta tb fa fb start_inside t_try kept")

# Per slot, rewritten by every step.
#   box_lo, box_hi (3, CHUNK)       bounding box of slot j's piece
#   f_lo, f_hi     (CHUNK,)         F's enclosure over box j (rows of the interval registers)
#   pts            (3, CHUNK)       points handed to the point interpreter
#   f_val          (CHUNK,)         F at pts[:, j] (a row of the point registers)
#   f_start        (CHUNK,)         F at the start of candidate j's piece
#   mvf_lo, mvf_hi (3, CHUNK)       boxes of the pieces under the mean-value test
#   glo, ghi       (gnregs, CHUNK)  gradient tape's interval registers over those boxes
#   freed          (CHUNK,)         the mean-value form proved slot q's piece free
Work = namedtuple("Work", "box_lo box_hi f_lo f_hi pts f_val f_start mvf_lo mvf_hi glo ghi "
                          "freed")

# Index lists, each a (CHUNK,) int64 array whose first n entries count.
#   active     lanes still marching
#   mvf        slots of `active` whose piece goes to the mean-value test
#   undecided  slots of `active` whose piece may hold a surface
#   cand       lanes whose undecided piece is no longer than eps; after
#              `_find_brackets`, its first entries are the lanes with a bracket
Lists = namedtuple("Lists", "active mvf undecided cand")

# The field's tapes, the rays and the results, as `march` hands them to the kernel.
#   code, consts, nregs, out      value tape, its register count, the register of F
#   gcode, gconsts, gnregs, gouts gradient tape; gouts: registers of dF/dx, dF/dy, dF/dz
#   origins, dirs (n, 3), t0, t1 (n,): rays and the segments searched
#   t_hit, status, flags (n,): the results
Tapes = namedtuple("Tapes", "code consts nregs out gcode gconsts gnregs gouts")
Rays = namedtuple("Rays", "origins dirs t0 t1")
Results = namedtuple("Results", "t_hit status flags")

# All functions here are plain numba functions, which LLVM inlines.  The steps take the
# state tuples, unpack them before their loops and call no tape interpreter: those
# calls sit in `_march_chunk`, on its own local arrays.  Numba counts references to
# arrays atomically, and could not drop the counts of arrays taken out of a tuple and
# live across a call that may raise (an interpreter), nor of arrays handed to an
# inline="always" function inside a loop: a split built either way was 15-20% slower.
_step = numba.njit(cache=True, error_model="numpy")


@_step
def _inside(f):
    return f <= 0.0  # NaN is outside


@_step
def _start_chunk(rays, res, s, m, lanes, active):
    """Lanes 0..m-1 take rays s..s+m-1.  A ray with t1 > t0 starts at t0 with a first
    piece of 1/16 of its span, trying the mean-value form below MVF_FRACTION of it;
    an empty segment is a miss.  Returns the number of active lanes."""
    t0, t1 = rays.t0, rays.t1
    t_hit, status, flags = res
    t, h, mvf_len = lanes.t, lanes.h, lanes.mvf_len
    nact = 0
    for r in range(m):
        g = s + r
        t_hit[g] = np.inf
        flags[g] = 0
        if t1[g] > t0[g]:
            status[g] = STATUS_ACTIVE
            t[r] = t0[g]
            h[r] = (t1[g] - t0[g]) * 0.0625
            mvf_len[r] = (t1[g] - t0[g]) * MVF_FRACTION
            active[nact] = r
            nact += 1
        else:
            status[g] = STATUS_MISS
    return nact


@_step
def _accept(t, t_end, h, side, t1, t_hit, status, r, g, side_new, grow):
    """Step over a piece proven to lie on one side (+1 outside, -1 inside): t moves to
    its end and h scales by `grow`; past t1 the ray misses.  If the last proven piece
    lay on the other side, the crossing sits on the piece's start: a hit (rounding can
    put a root exactly between two proven pieces).  Arrays as in `Lanes`, `Rays` and
    `Results`; lane r is ray g."""
    if side[r] != 0 and side_new != side[r]:
        t_hit[g] = t[r]
        status[g] = STATUS_HIT
        return
    side[r] = side_new
    t[r] = t_end[r]
    h[r] *= grow
    if t[r] >= t1[g]:
        status[g] = STATUS_MISS


@_step
def _piece_boxes(rays, s, nact, lanes, work, active):
    """Each active ray's piece [t, t_end], t_end = min(t + h, t1), and its bounding box:
    the points o + τd, τ in the piece, lie in the box spanned by the two end points
    (each coordinate is monotone in τ).  The interval tape then encloses F over it."""
    origins, dirs, t1 = rays.origins, rays.dirs, rays.t1
    t, h, t_end = lanes.t, lanes.h, lanes.t_end
    box_lo, box_hi = work.box_lo, work.box_hi
    for j in range(nact):
        r = active[j]
        g = s + r
        ta = t[r]
        tb = min(ta + h[r], t1[g])
        t_end[r] = tb
        for a in range(3):
            pa = origins[g, a] + ta * dirs[g, a]
            pb = origins[g, a] + tb * dirs[g, a]
            box_lo[a, j] = min(pa, pb)
            box_hi[a, j] = max(pa, pb)


@_step
def _group_boxes(nact, work, glo, ghi):
    """Box q (of the returned count) = the union of the boxes of slots GROUP q ..
    GROUP (q + 1) - 1."""
    box_lo, box_hi = work.box_lo, work.box_hi
    ngr = (nact + GROUP - 1) // GROUP
    for q in range(ngr):
        j0 = q * GROUP
        j1 = min(j0 + GROUP, nact)
        for a in range(3):
            bl = box_lo[a, j0]
            bh = box_hi[a, j0]
            for j in range(j0 + 1, j1):
                bl = min(bl, box_lo[a, j])
                bh = max(bh, box_hi[a, j])
            glo[a, q] = bl
            ghi[a, q] = bh
    return ngr


@_step
def _group_accept(rays, res, s, nact, lanes, work, active, rest):
    """Given F's enclosures over the group boxes (f_lo, f_hi rows 0..): every ray of a
    group proven free accepts its piece, as `_triage` would (each piece's own enclosure
    lies inside the group's: interval arithmetic is inclusion-monotone, so the same
    side); the other rays go to `rest`, in order.  Returns their number.  (A ray whose
    own box is undefined everywhere inside a free group is not flagged NaN.)"""
    t1 = rays.t1
    t_hit, status, flags = res
    t, h, t_end, mvf_len, side = lanes
    f_lo, f_hi = work.f_lo, work.f_hi
    nrest = 0
    for q in range((nact + GROUP - 1) // GROUP):
        fl = f_lo[q]
        fh = f_hi[q]
        free = fl == fl and (fl > 0.0 or fh < 0.0)
        for j in range(q * GROUP, min(q * GROUP + GROUP, nact)):
            r = active[j]
            if free:
                _accept(t, t_end, h, side, t1, t_hit, status, r, s + r,
                        -1 if fh < 0.0 else 1, 2.0)
            else:
                rest[nrest] = r
                nrest += 1
    return nrest


@_step
def _triage(use_mvf, rays, res, s, nact, lanes, work, lists):
    """Sort the active rays by their enclosure [f_lo, f_hi] of F over the piece.  f_lo > 0
    or f_hi < 0 proves the piece free of surface (so does a NaN enclosure, which flags
    the ray): the ray accepts it and doubles h.  An undecided piece no longer than the
    ray's mvf_len goes to the mean-value test, any other joins the undecided.
    Returns (number for the mean-value test, number undecided)."""
    t1 = rays.t1
    t_hit, status, flags = res
    t, h, t_end, mvf_len, side = lanes
    active, mvf, undecided = lists.active, lists.mvf, lists.undecided
    f_lo, f_hi = work.f_lo, work.f_hi
    nmvf = 0
    nund = 0
    for j in range(nact):
        r = active[j]
        g = s + r
        fl = f_lo[j]
        fh = f_hi[j]
        if fl != fl:
            flags[g] |= FLAG_NAN
        if fl != fl or fl > 0.0 or fh < 0.0:
            _accept(t, t_end, h, side, t1, t_hit, status, r, g, -1 if fh < 0.0 else 1, 2.0)
        elif use_mvf and t_end[r] - t[r] <= mvf_len[r]:
            mvf[nmvf] = j
            nmvf += 1
        else:
            undecided[nund] = j
            nund += 1
    return nmvf, nund


@_step
def _midpoints(rays, s, nmvf, lanes, work, lists):
    """Inputs of the mean-value test, slot q for piece mvf[q]: its box again (for the
    gradient tape's enclosure) and its midpoint o + τd, τ = (t + t_end)/2 (for F)."""
    origins, dirs = rays.origins, rays.dirs
    t, t_end = lanes.t, lanes.t_end
    active, mvf = lists.active, lists.mvf
    box_lo, box_hi, mvf_lo, mvf_hi, pts = (work.box_lo, work.box_hi, work.mvf_lo,
                                           work.mvf_hi, work.pts)
    for q in range(nmvf):
        j = mvf[q]
        r = active[j]
        g = s + r
        tm = 0.5 * (t[r] + t_end[r])
        for a in range(3):
            mvf_lo[a, q] = box_lo[a, j]
            mvf_hi[a, q] = box_hi[a, j]
            pts[a, q] = origins[g, a] + tm * dirs[g, a]


@_step
def _slope_bound(dirs, glo, ghi, gouts, g, q):
    """max |∇F·d| over slot q's box for ray g, from the gradient tape's enclosures
    [glo, ghi] of each ∂F/∂x_a: interval arithmetic on Σ d_a ∂F/∂x_a, the sign of d_a
    picking the bound."""
    dl = 0.0
    dh = 0.0
    for a in range(3):
        da = dirs[g, a]
        gl = glo[gouts[a], q]
        gh = ghi[gouts[a], q]
        if da >= 0.0:
            dl += da * gl
            dh += da * gh
        else:
            dl += da * gh
            dh += da * gl
    return max(abs(dl), abs(dh))


@_step
def _mean_value_test(gouts, rays, res, s, nmvf, nund, lanes, work, lists):
    """The mean-value form along the ray: over the piece [t, t_end], F lies in F(mid) ± w
    with w = max|∇F·d| · (t_end - t)/2, widened by a relative 1e-6 and an absolute
    1e-10 for rounding (F(mid) and the plain enclosures round differently, and a root
    on a piece's end must not fall between).  If 0 lies outside, the ray accepts the
    piece and doubles mvf_len (at most its span); otherwise it halves mvf_len and the
    piece joins the undecided.  Returns the number undecided."""
    dirs, t0, t1 = rays.dirs, rays.t0, rays.t1
    t_hit, status, flags = res
    t, h, t_end, mvf_len, side = lanes
    active, mvf, undecided = lists.active, lists.mvf, lists.undecided
    f_val, glo, ghi, freed = work.f_val, work.glo, work.ghi, work.freed
    for q in range(nmvf):
        r = active[mvf[q]]
        g = s + r
        slope = _slope_bound(dirs, glo, ghi, gouts, g, q)
        fm = f_val[q]
        w = 0.5 * slope * (t_end[r] - t[r]) * (1.0 + 1e-6) + 1e-10
        freed[q] = (fm == fm and w == w and w < np.inf
                    and (fm - w > 0.0 or fm + w < 0.0))
        span = t1[g] - t0[g]
        if freed[q]:
            mvf_len[r] = min(2.0 * mvf_len[r], span)
        else:
            mvf_len[r] *= 0.5
        if freed[q]:
            _accept(t, t_end, h, side, t1, t_hit, status, r, g, -1 if fm < 0.0 else 1, 2.0)
    for q in range(nmvf):
        if not freed[q]:
            undecided[nund] = mvf[q]
            nund += 1
    return nund


@_step
def _halve_or_pick(eps, nund, lanes, lists):
    """An undecided piece longer than eps is halved (the ray retries from the same t
    with h = (t_end - t)/2); a shorter one becomes a root candidate.
    Returns the number of candidates."""
    t, h, t_end = lanes.t, lanes.h, lanes.t_end
    active, undecided, cand = lists.active, lists.undecided, lists.cand
    ncand = 0
    for q in range(nund):
        r = active[undecided[q]]
        if t_end[r] - t[r] <= eps:
            cand[ncand] = r
            ncand += 1
        else:
            h[r] = (t_end[r] - t[r]) * 0.5
    return ncand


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
    t, h, t_end, mvf_len, side = lanes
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
            _accept(t, t_end, h, side, t1, t_hit, status, r, g, -1 if _inside(f1) else 1, 1.0)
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


@_step
def _compact(res, s, nact, active):
    """Keep the lanes still ACTIVE, in order.  Returns their number."""
    status = res.status
    k = 0
    for j in range(nact):
        r = active[j]
        if status[s + r] == STATUS_ACTIVE:
            active[k] = r
            k += 1
    return k


@_step
def _march_chunk(tapes, rays, res, use_mvf, eps, refine, max_steps, s, m):
    """March rays s..s+m-1 (m <= CHUNK) to their first root, step by step; after
    max_steps steps, the rays still marching give up (LIMIT).  Every evaluation of
    the field is here, on local arrays (see `_step`)."""
    code, consts, nregs, out, gcode, gconsts, gnregs, gouts = tapes
    status = res.status
    lo = np.zeros((nregs, CHUNK))  # interval registers of the value tape
    hi = np.zeros((nregs, CHUNK))
    box_lo = np.empty((3, CHUNK))
    box_hi = np.empty((3, CHUNK))
    regs = np.zeros((nregs, CHUNK))  # point registers of the value tape
    pts = np.empty((3, CHUNK))
    glo = np.zeros((gnregs, CHUNK))  # interval registers of the gradient tape
    ghi = np.zeros((gnregs, CHUNK))
    mvf_lo = np.empty((3, CHUNK))
    mvf_hi = np.empty((3, CHUNK))
    f_start = np.empty(CHUNK)
    work = Work(box_lo, box_hi, lo[out], hi[out], pts, regs[out], f_start, mvf_lo, mvf_hi,
                glo, ghi, np.zeros(CHUNK, dtype=np.bool_))
    lanes = Lanes(np.empty(CHUNK), np.empty(CHUNK), np.empty(CHUNK), np.empty(CHUNK),
                  np.zeros(CHUNK, dtype=np.int8))
    brackets = Brackets(np.empty(CHUNK), np.empty(CHUNK), np.empty(CHUNK), np.empty(CHUNK),
                        np.empty(CHUNK, dtype=np.bool_), np.empty(CHUNK),
                        np.zeros(CHUNK, dtype=np.int8))
    active = np.empty(CHUNK, dtype=np.int64)
    cand = np.empty(CHUNK, dtype=np.int64)
    lists = Lists(active, np.empty(CHUNK, dtype=np.int64), np.empty(CHUNK, dtype=np.int64),
                  cand)
    rest = np.empty(CHUNK, dtype=np.int64)  # active lanes left by the group test
    rest_lists = Lists(rest, lists.mvf, lists.undecided, cand)
    nact = _start_chunk(rays, res, s, m, lanes, active)
    steps = 0
    while nact > 0:
        steps += 1
        if steps > max_steps:
            for j in range(nact):
                status[s + active[j]] = STATUS_LIMIT
            break
        _piece_boxes(rays, s, nact, lanes, work, active)
        # one enclosure per GROUP rays first; only the rays of undecided groups go on
        ngr = _group_boxes(nact, work, mvf_lo, mvf_hi)
        run_intervals(code, consts, lo, hi, mvf_lo, mvf_hi, ngr)
        nrest = _group_accept(rays, res, s, nact, lanes, work, active, rest)
        if nrest > 0:
            if nrest < nact:  # slots moved: the rest's boxes again
                _piece_boxes(rays, s, nrest, lanes, work, rest)
            run_intervals(code, consts, lo, hi, box_lo, box_hi, nrest)
            nmvf, nund = _triage(use_mvf, rays, res, s, nrest, lanes, work, rest_lists)
        else:
            nmvf, nund = 0, 0
        if use_mvf and nmvf > 0:
            _midpoints(rays, s, nmvf, lanes, work, rest_lists)
            run_intervals(gcode, gconsts, glo, ghi, mvf_lo, mvf_hi, nmvf)
            run_points(code, consts, regs, pts, nmvf)
            nund = _mean_value_test(gouts, rays, res, s, nmvf, nund, lanes, work,
                                    rest_lists)
        ncand = _halve_or_pick(eps, nund, lanes, rest_lists)
        if ncand > 0:
            _points_at(rays, s, lanes.t, cand, ncand, pts)
            run_points(code, consts, regs, pts, ncand)
            for j in range(ncand):
                f_start[j] = regs[out, j]
            _points_at(rays, s, lanes.t_end, cand, ncand, pts)
            run_points(code, consts, regs, pts, ncand)
            nbr = _find_brackets(rays, res, s, ncand, lanes, brackets, work, cand)
            for _ in range(refine if nbr > 0 else 0):  # no interpreter call for no ray
                _secant_points(rays, s, nbr, brackets, work, cand)
                run_points(code, consts, regs, pts, nbr)
                _update_brackets(nbr, brackets, work, cand)
            _report_hits(res, s, nbr, brackets, cand)
        nact = _compact(res, s, nact, active)


@numba.njit(cache=True, parallel=True, error_model="numpy")
def _march(tapes, rays, res, use_mvf, eps, refine, max_steps):
    """`march` on the arrays, chunks of CHUNK rays in parallel."""
    n = rays.origins.shape[0]
    nchunks = (n + CHUNK - 1) // CHUNK
    for ci in numba.prange(nchunks):
        s = ci * CHUNK
        _march_chunk(tapes, rays, res, use_mvf, eps, refine, max_steps, s, min(CHUNK, n - s))


def march(value_tape, grad_tape, use_mvf, origins, dirs, t0, t1, eps, refine, max_steps):
    """Find the first root of the field along each ray inside [t0, t1].

    value_tape: F; grad_tape: its gradient, whose bound gives the mean-value form if
    `use_mvf` (only for continuous fields).  origins, dirs: (n, 3) contiguous; t0, t1:
    (n,); eps: pieces this short are tested for a sign change; refine: false-position
    steps per bracket; max_steps: steps per chunk of CHUNK rays before the rays still
    marching give up.  Returns t_hit (inf unless hit), status (HIT/MISS/LIMIT) and
    flags (FLAG_NAN where the field was undefined somewhere on the ray).
    """
    n = len(origins)
    res = Results(np.empty(n), np.empty(n, dtype=np.int8), np.empty(n, dtype=np.int8))
    tapes = Tapes(value_tape.code, value_tape.consts, value_tape.nregs,
                  int(value_tape.outs[0]), grad_tape.code, grad_tape.consts, grad_tape.nregs,
                  grad_tape.outs)
    _march(tapes, Rays(origins, dirs, t0, t1), res, use_mvf, eps, refine, max_steps)
    return res
