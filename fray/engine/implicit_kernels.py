"""numba kernel: robust ray marching of any traced field by interval root isolation.

No `max_gradient` is needed.  Each ray walks its segment [t0, t1] front to back in
pieces [t, t + h].  A piece is skipped when an enclosure of F over it excludes 0 (a
proof that no surface lies there) and shrunk otherwise.  Two enclosures are tried,
the cheap one first: the plain interval extension of the tape over the piece's
bounding box, then, for continuous fields on pieces short enough to pay, the
mean-value form along the ray, F(mid) ± max|∇F·d|·h/2.  A piece no longer than
`eps` whose end values lie on different sides holds a root, which false position
(Illinois-style) pins down, with bisection where a value is undefined.  Skipped
pieces double in length, so empty space costs a few steps; an undecided piece shrinks
to the share its enclosure suggests can be proven (`_shrink_share`), and the next
skipped piece keeps that length, so a ray closes in on a surface in fewer tries than
by halving.  No step can jump over a surface the way a mis-tuned sphere tracer can.

Rays run in chunks of up to MAX_WIDTH lanes (`chunk_width`) so the tape interpreters
share each instruction's decoding across many rays.  `_march_chunk` is the loop; one
step of it, for all the chunk's active rays at once:

1. `_piece_boxes`      boxes of the rays' next pieces, enclosed by the interval tape;
2. `_triage`           pieces proven free are accepted (`_accept`), short undecided
3. `_mean_value_test`  ones get the mean-value form (`_midpoints` feed it);
   `_probe_crossings`  any-hit rays on continuous fields: F at the undecided pieces'
                       ends (`_probe_points`); an end past a crossing is a hit at once
                       (`implicit_probe`);
4. `_halve_or_pick`    undecided pieces longer than eps shrink, others are kept;
   (closest hit: `implicit_monotone` makes monotone pieces candidates too, and
   proves near-tangent ones free by F's end values and slope bounds)
5. `_find_brackets`    F at the kept pieces' ends: a change of side is a bracket;
6. `_secant_points`,   false position in every bracket, `refine` times,
   `_update_brackets`  then `_report_hits` (5-6: `implicit_roots`);
7. `_compact`          finished rays leave the active list.
The state tuples and `_accept` are in `implicit_state`.
"""

import numba
import numpy as np

from ..expr.kernels import CHUNK, run_intervals, run_points
from .implicit_monotone import (
    MAX_NARROW,
    _monotone_pick,
    _monotone_test,
    _narrow_points,
    _slope_free,
    _slope_range,
    _wide_brackets,
)
from .implicit_probe import _probe_crossings, _probe_points
from .implicit_roots import (
    Brackets,
    _find_brackets,
    _points_at,
    _report_hits,
    _secant_points,
    _update_brackets,
)
from .implicit_state import (
    FLAG_NAN,
    STATUS_ACTIVE,
    STATUS_HIT,
    STATUS_LIMIT,
    STATUS_MISS,
    Lanes,
    Lists,
    Rays,
    Results,
    Scratch,
    Tapes,
    Work,
    _accept,
    _step,
    new_scratch,
)

__all__ = ["march", "STATUS_HIT", "STATUS_MISS", "STATUS_LIMIT", "FLAG_NAN"]

# pieces shorter than this fraction of the ray's span try the mean-value form; on longer
# ones the gradient's enclosure is too wide to help and only costs time
MVF_FRACTION = 1.0 / 64.0
# rays tested together, one enclosure over the union of their pieces' boxes, before
# each ray's own (neighbouring rays of a chunk are neighbouring pixels)
GROUP = 16
# an undecided piece's next try is this times the share of it that `_shrink_share`
# guesses an enclosure can prove free (a model of the march on screw and field150
# camera rays: 0.4 / 0.5 / 0.6 / 0.7 / 1.0 -> 17.4 / 15.7 / 18.1 / 16.4 / 18.3 interval
# evaluations per screw ray, against 24.1 halving)
GUESS_SCALE = 0.5
# at most this many lanes per chunk (`chunk_width`)
MAX_WIDTH = 1024


@_step
def _start_chunk(rays, res, s, m, first, lanes, active):
    """Lanes 0..m-1 take rays s..s+m-1.  A ray with t1 > t0 starts at t0 with a first
    piece of 1/16 of its span but at most `first`, trying the mean-value form below
    MVF_FRACTION of it; an empty segment is a miss.  Returns the number of active
    lanes."""
    t0, t1 = rays.t0, rays.t1
    t_hit, status, flags = res
    t, h, mvf_len, side, shrunk = lanes.t, lanes.h, lanes.mvf_len, lanes.side, lanes.shrunk
    nact = 0
    for r in range(m):
        g = s + r
        t_hit[g] = np.inf
        flags[g] = 0
        side[r] = 0  # no piece proven yet (the scratch holds the last chunk's state)
        shrunk[r] = 0
        if t1[g] > t0[g]:
            status[g] = STATUS_ACTIVE
            t[r] = t0[g]
            h[r] = min((t1[g] - t0[g]) * 0.0625, first)
            mvf_len[r] = (t1[g] - t0[g]) * MVF_FRACTION
            active[nact] = r
            nact += 1
        else:
            status[g] = STATUS_MISS
    return nact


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
    t, h, t_end, mvf_len, side, shrunk = lanes
    f_lo, f_hi = work.f_lo, work.f_hi
    nrest = 0
    for q in range((nact + GROUP - 1) // GROUP):
        fl = f_lo[q]
        fh = f_hi[q]
        free = fl == fl and (fl > 0.0 or fh < 0.0)
        for j in range(q * GROUP, min(q * GROUP + GROUP, nact)):
            r = active[j]
            if free:
                _accept(t, t_end, h, side, shrunk, t1, t_hit, status, r, s + r,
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
    t, h, t_end, mvf_len, side, shrunk = lanes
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
            _accept(t, t_end, h, side, shrunk, t1, t_hit, status, r, g, -1 if fh < 0.0 else 1, 2.0)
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
    """max |∇F·d| over slot q's box for ray g (`_slope_range`)."""
    dl, dh = _slope_range(dirs, glo, ghi, gouts, g, q)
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
    t, h, t_end, mvf_len, side, shrunk = lanes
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
            _accept(t, t_end, h, side, shrunk, t1, t_hit, status, r, g, -1 if fm < 0.0 else 1, 2.0)
    for q in range(nmvf):
        if not freed[q]:
            undecided[nund] = mvf[q]
            nund += 1
    return nund


@_step
def _shrink_share(fl, fh, side):
    """Which share of an undecided piece to try next, from F's enclosure [fl, fh] over it
    and the side of the ray's last proven piece.  Coming from outside (side +1), F falls
    towards the surface, so the enclosure's lower end belongs to the piece's far part:
    the share fh / (fh - fl) of it (the part of the range above 0) is a guess at how
    much of the piece an enclosure could still prove free; from inside, -fl / (fh - fl).
    Taken at GUESS_SCALE and kept in [1/8, 1/2]; 1/2 (bisection) where no guess is
    possible.  Only the cost depends on it: every piece stepped over is still proven."""
    w = fh - fl
    if not (w > 0.0 and w < np.inf) or side == 0:
        return 0.5
    share = fh / w if side > 0 else -fl / w
    return min(max(GUESS_SCALE * share, 0.125), 0.5)


@_step
def _halve_or_pick(eps, guess, nund, lanes, work, lists):
    """An undecided piece longer than eps shrinks (the ray retries from the same t): to
    `_shrink_share` of it if `guess`, else to half, and the next proven piece keeps
    that h instead of doubling it (`shrunk`); a shorter one becomes a root candidate.
    Returns the number of candidates."""
    t, h, t_end, side, shrunk = lanes.t, lanes.h, lanes.t_end, lanes.side, lanes.shrunk
    f_lo, f_hi = work.f_lo, work.f_hi
    active, undecided, cand = lists.active, lists.undecided, lists.cand
    ncand = 0
    for q in range(nund):
        j = undecided[q]
        r = active[j]
        if t_end[r] - t[r] <= eps:
            cand[ncand] = r
            ncand += 1
        elif guess:
            h[r] = (t_end[r] - t[r]) * _shrink_share(f_lo[j], f_hi[j], side[r])
            shrunk[r] = 1
        else:
            h[r] = (t_end[r] - t[r]) * 0.5
    return ncand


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
def _march_chunk(tapes, rays, res, scratch, use_mvf, guess, eps, first, refine, max_steps,
                 s, m, monotone):
    """March rays s..s+m-1 (m <= the scratch's width) to their first root, step by step;
    after max_steps steps, the rays still marching give up (LIMIT).  Every evaluation
    of the field is here, on views of one thread's scratch (see `implicit_state`)."""
    code, consts, nregs, out, gcode, gconsts, gnregs, gouts = tapes
    status = res.status
    regs3, gregs, rows, index, small, bits = scratch
    lo = regs3[0]  # interval registers of the value tape
    hi = regs3[1]
    regs = regs3[2]  # point registers of the value tape
    glo = gregs[0]  # interval registers of the gradient tape
    ghi = gregs[1]
    box_lo = rows[0:3]
    box_hi = rows[3:6]
    pts = rows[6:9]
    mvf_lo = rows[9:12]
    mvf_hi = rows[12:15]
    f_start = rows[15]
    work = Work(box_lo, box_hi, lo[out], hi[out], pts, regs[out], f_start, mvf_lo, mvf_hi,
                glo, ghi, bits[0])
    lanes = Lanes(rows[16], rows[17], rows[18], rows[19], small[0], small[1])
    brackets = Brackets(rows[20], rows[21], rows[22], rows[23], bits[1], rows[24], small[2])
    active = index[0]
    cand = index[3]
    lists = Lists(active, index[1], index[2], cand)
    rest = index[4]  # active lanes left by the group test
    rest_lists = Lists(rest, lists.mvf, lists.undecided, cand)
    nact = _start_chunk(rays, res, s, m, first, lanes, active)
    probe = refine == 0 and use_mvf  # any-hit on a continuous field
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
        if probe and nund > 0:
            nprobe = _probe_points(rays, s, eps, nund, lanes, rest_lists, pts)
            if nprobe > 0:
                run_points(code, consts, regs, pts, nprobe)
                nund = _probe_crossings(res, s, eps, nund, lanes, work, rest_lists)
        ncand = _halve_or_pick(eps, guess, nund, lanes, work, rest_lists)
        nslope = 0  # pieces the slope bound tries, after the candidates in cand
        if monotone > 0.0 and nund > 0:  # pieces up to `monotone` long: one root at most?
            nmono = _monotone_pick(monotone, eps, nund, lanes, work, rest_lists)
            if nmono > 0:
                run_intervals(gcode, gconsts, glo, ghi, mvf_lo, mvf_hi, nmono)
                ncand, nslope = _monotone_test(gouts, rays, s, nmono, ncand, lanes, work,
                                               rest_lists)
        if ncand + nslope > 0:
            npts = ncand + nslope  # F at both ends of each
            _points_at(rays, s, lanes.t, cand, npts, pts)
            run_points(code, consts, regs, pts, npts)
            for j in range(npts):
                f_start[j] = regs[out, j]
            _points_at(rays, s, lanes.t_end, cand, npts, pts)
            run_points(code, consts, regs, pts, npts)
            if nslope > 0:
                _slope_free(gouts, rays, res, s, ncand, nslope, lanes, work, rest_lists)
            nbr = _find_brackets(rays, res, s, ncand, lanes, brackets, work, cand)
            for _ in range(MAX_NARROW if monotone > 0.0 and nbr > 0 else 0):
                nwide = _wide_brackets(nbr, brackets, cand, lists.mvf)  # monotone ones
                if nwide == 0:
                    break
                _narrow_points(rays, s, nwide, brackets, work, lists.mvf)
                run_points(code, consts, regs, pts, nwide)
                _update_brackets(nwide, brackets, work, lists.mvf)
            # narrowed brackets are within CLOSE already: the `refine` steps only moved
            # ta by rounding (replayed screw camera calls: 11.55 -> 7.55 point
            # evaluations per hit after the bracket's two ends)
            for _ in range(refine if nbr > 0 and monotone == 0.0 else 0):
                _secant_points(rays, s, nbr, brackets, work, cand)
                run_points(code, consts, regs, pts, nbr)
                _update_brackets(nbr, brackets, work, cand)
            _report_hits(res, s, nbr, brackets, cand)
        nact = _compact(res, s, nact, active)


@numba.njit(cache=True, parallel=True, error_model="numpy")
def _march(tapes, rays, res, scratch, use_mvf, guess, eps, first, refine, max_steps,
           monotone):
    """`march` on the arrays, in chunks of the scratch's width, on as many threads as it
    has blocks (`new_scratch`: `numba.get_num_threads` in a kernel stops it from being
    cached).  Every argument is given: an omitted one would be a second specialisation,
    a second compile of this, fray's largest kernel (~40 s).  Thread w takes
    chunks w, w + nw, w + 2 nw, ...: prange alone gives each thread one contiguous run
    of chunks, and the costly rays (those that reach the surface) sit together in a
    band, so one thread idled (field150's march: the slower thread had 1.26x half the
    work; interleaved 1.02x)."""
    n = rays.origins.shape[0]
    nw, width = scratch.index.shape[0], scratch.index.shape[2]
    nchunks = (n + width - 1) // width
    for w in numba.prange(nw):
        mine = Scratch(scratch.regs[w], scratch.gregs[w], scratch.rows[w], scratch.index[w],
                       scratch.small[w], scratch.bits[w])
        for ci in range(w, nchunks, nw):
            s = ci * width
            _march_chunk(tapes, rays, res, mine, use_mvf, guess, eps, first, refine,
                         max_steps, s, min(width, n - s), monotone)


def chunk_width(n, threads):
    """Lanes per chunk for n rays: the interpreters' cost per instruction is shared by
    the lanes still marching, and most lanes of a chunk finish long before its last
    one, so wide chunks pay (replayed march calls of screw and field150, CPU: 256 lanes
    0.94 of 128, 512 0.86, 1024 0.81, 2048 0.80); at least 4 chunks per thread, for
    balance, and at least CHUNK lanes."""
    return int(min(MAX_WIDTH, max(CHUNK, -(-n // (4 * threads)))))


def march(value_tape, grad_tape, use_mvf, origins, dirs, t0, t1, eps, refine, max_steps,
          guess=True, first=np.inf, monotone=0.0):
    """Find the first root of the field along each ray inside [t0, t1].

    value_tape: F; grad_tape: its gradient, whose bound gives the mean-value form if
    `use_mvf` (only for continuous fields).  origins, dirs: (n, 3) contiguous; t0, t1:
    (n,); eps: pieces this short are tested for a sign change; refine: false-position
    steps per bracket (none where `monotone` narrowed it already; 0: any-hit, where
    `use_mvf` also turns on the point probes of `_probe_crossings`, and t_hit is only
    no later than the first root); max_steps:
    steps before a ray still marching gives up (each active ray of a chunk takes one
    step per round, so this counts per ray); guess:
    shrink undecided pieces by `_shrink_share` (False: plain bisection, the reference
    path of the tests); first: the first piece of a ray is at most this long (rays
    that start on a surface: a long first piece there only shrinks back); monotone:
    undecided pieces at most this long try the monotone test (`implicit_monotone`;
    0: never; only for continuous fields).  Returns t_hit (inf unless
    hit), status (HIT/MISS/LIMIT) and flags (FLAG_NAN where the field was undefined
    somewhere on the ray).
    """
    n = len(origins)
    nw = numba.get_num_threads()
    res = Results(np.empty(n), np.empty(n, dtype=np.int8), np.empty(n, dtype=np.int8))
    tapes = Tapes(value_tape.code, value_tape.consts, value_tape.nregs,
                  int(value_tape.outs[0]), grad_tape.code, grad_tape.consts, grad_tape.nregs,
                  grad_tape.outs)
    scratch = new_scratch(value_tape.nregs, grad_tape.nregs, chunk_width(n, nw), nw)
    _march(tapes, Rays(origins, dirs, t0, t1), res, scratch, use_mvf, guess, eps, first,
           refine, max_steps, monotone)
    return res
