"""numba: monotone pieces, the closest-hit marcher's short cut to a root.

Near a surface the interval enclosure of F over a piece cannot exclude 0, so a ray
halves its way down to eps (~12 levels on the screw's camera rays).  But a piece on
which the directional derivative d·∇F keeps one sign (its enclosure, from the gradient
tape over the piece's box, excludes 0) holds F strictly monotone, so at most one root:
F's signs at its two ends decide it, like a candidate piece no longer than eps
(`implicit_roots._find_brackets`).  The same sign: the piece is proven free (a proof,
where an eps candidate is only a guess); a change: exactly one root, the ray's first,
in a bracket longer than eps, which false position narrows to CLOSE
(`_wide_brackets`, relative; no `refine` steps follow, they would only move it by
rounding): the reported root is within ~1e-12 t of the crossing, far tighter than eps.
Where the enclosure holds 0 (near a tangent: the silhouettes' grazing rays), F's end
values, evaluated with the candidates', and the same enclosure bound F over the piece
(`_slope_floor`, `_slope_free`): a bound off 0 proves the piece free without halving.
Valid only where the gradient tape encloses F's slopes: continuous fields
(`ImplicitSurface.continuous`, as for the mean-value form).
"""

import numpy as np

from .implicit_roots import _points_at, _secant_or_mid
from .implicit_state import _accept, _step

# with monotone pieces on, every bracket is narrowed until its ends are this close,
# relative to t (instead of the `refine` steps): narrowing a monotone bracket to eps only left
# ta up to 1e-10 short where a shared eps bracket's 4 steps (or a flip between proven
# pieces) give other paths the same float, and the paths should agree to rounding
# (tests/engine/test_fast_path.py: any-hit at most the closest hit).  Replayed screw
# camera calls (CPU, alternated): 4.5e-16 (a few floats) 0.79 of the old march, 1e-12 0.70
CLOSE = 1e-12
# at most this many false-position steps narrow one monotone bracket (Illinois converges
# superlinearly; the cap only guards rounding)
MAX_NARROW = 64


@_step
def _slope_range(dirs, glo, ghi, gouts, g, q):
    """The enclosure [dl, dh] of ∇F·d over slot q's box for ray g, from the gradient
    tape's enclosures [glo, ghi] of each ∂F/∂x_a: the sign of d_a picks the bound."""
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
    return dl, dh


@_step
def _monotone_pick(longest, eps, nund, lanes, work, lists):
    """Undecided pieces longer than eps (`_halve_or_pick` left them to shrink) and at most
    `longest` long go to the monotone test: slot q of `lists.mvf` holds the slot of
    `lists.active`, and their boxes are copied to mvf_lo, mvf_hi for the gradient tape.
    Returns their number."""
    t, t_end = lanes.t, lanes.t_end
    active, mono, undecided = lists.active, lists.mvf, lists.undecided
    box_lo, box_hi, mvf_lo, mvf_hi = work.box_lo, work.box_hi, work.mvf_lo, work.mvf_hi
    nmono = 0
    for q in range(nund):
        j = undecided[q]
        r = active[j]
        w = t_end[r] - t[r]
        if w > eps and w <= longest:
            mono[nmono] = j
            for a in range(3):
                mvf_lo[a, nmono] = box_lo[a, j]
                mvf_hi[a, nmono] = box_hi[a, j]
            nmono += 1
    return nmono


@_step
def _monotone_test(gouts, rays, s, nmono, ncand, lanes, work, lists):
    """Given the gradient tape's enclosures over the picked boxes: a piece whose ∇F·d
    enclosure is finite and excludes 0 joins the candidates (appended to `lists.cand`
    after the first ncand), its h set back to the whole piece (it was shrunk, and a
    candidate the ray steps over keeps h).  The others stay shrunk; those with a finite
    enclosure follow the candidates in `lists.cand` for the slope bound (`_slope_free`),
    their slots of `lists.mvf` in `lists.undecided` (read by the pick already).
    Returns (number of candidates, number for the slope bound)."""
    dirs = rays.dirs
    t, h, t_end = lanes.t, lanes.h, lanes.t_end
    active, mono, undecided, cand = lists.active, lists.mvf, lists.undecided, lists.cand
    glo, ghi = work.glo, work.ghi
    nslope = 0
    for q in range(nmono):
        r = active[mono[q]]
        dl, dh = _slope_range(dirs, glo, ghi, gouts, s + r, q)
        if -np.inf < dl and dh < np.inf:  # finite (not NaN)
            if dl > 0.0 or dh < 0.0:
                h[r] = t_end[r] - t[r]
                cand[ncand] = r
                ncand += 1
            else:
                undecided[nslope] = q
                nslope += 1
    for k in range(nslope):
        cand[ncand + k] = active[mono[undecided[k]]]
    return ncand, nslope


@_step
def _slope_floor(fa, fb, dl, dh, w):
    """A lower bound of F over a piece of length w with F(0) = fa, F(w) = fb and F' in
    [dl, dh] (dl <= 0 <= dh): F(τ) >= fa + dl τ and F(τ) >= fb - dh (w - τ), and the
    larger of the two lines is lowest where they meet (below that point elsewhere, so
    the value is a bound wherever they meet), less a margin for rounding as in
    `_mean_value_test`'s.  -inf when no bound follows (a NaN, or dl = dh = 0)."""
    span = dh - dl
    if not (fa > 0.0 and fb > 0.0 and span > 0.0):
        return -np.inf
    v = (fa * dh - fb * dl + dl * dh * w) / span
    return v - 1e-6 * (fa + fb + span * w) - 1e-10


@_step
def _slope_free(gouts, rays, res, s, ncand, nslope, lanes, work, lists):
    """The slope bound on the pieces the monotone test left (`_monotone_test`): F at their
    ends (f_start, f_val at slots ncand .. ncand + nslope - 1 of `lists.cand`) and the
    ∇F·d enclosure [dl, dh] over their boxes bound F from below (`_slope_floor`), and,
    negated, from above.  A bound that keeps F off 0 proves the piece free: the ray
    accepts all of it (h back to its length; it stays that long, as after a shrink).
    A grazing ray's F has a shallow minimum between two positive ends, which a box's
    enclosure cannot separate from 0 without many halvings."""
    dirs, t1 = rays.dirs, rays.t1
    t_hit, status, flags = res
    t, h, t_end, mvf_len, side, shrunk = lanes
    undecided, cand = lists.undecided, lists.cand
    f_start, f_val, glo, ghi = work.f_start, work.f_val, work.glo, work.ghi
    for k in range(nslope):
        j = ncand + k
        r = cand[j]
        g = s + r
        dl, dh = _slope_range(dirs, glo, ghi, gouts, g, undecided[k])
        fa = f_start[j]
        fb = f_val[j]
        w = t_end[r] - t[r]
        if _slope_floor(fa, fb, dl, dh, w) > 0.0:
            h[r] = w
            _accept(t, t_end, h, side, shrunk, t1, t_hit, status, r, g, 1, 2.0)
        elif _slope_floor(-fa, -fb, -dh, -dl, w) > 0.0:
            h[r] = w
            _accept(t, t_end, h, side, shrunk, t1, t_hit, status, r, g, -1, 2.0)


@_step
def _wide_brackets(nbr, brackets, cand, wide):
    """The lanes of cand[:nbr] whose bracket is still wider than CLOSE (relative), in
    order, into `wide`.  Returns their number."""
    ta, tb = brackets.ta, brackets.tb
    nw = 0
    for j in range(nbr):
        r = cand[j]
        if tb[r] - ta[r] > CLOSE * max(abs(ta[r]), abs(tb[r])):
            wide[nw] = r
            nw += 1
    return nw


@_step
def _narrow_points(rays, s, n, brackets, work, lanes):
    """The point each of lanes[:n]'s brackets tries next while narrowing: `_secant_or_mid`'s,
    or the midpoint where that rounds onto an end (a bracket a few floats wide, whose
    1e-3 margin is below a float: the try would not move it)."""
    ta, tb, fa, fb, t_try = brackets.ta, brackets.tb, brackets.fa, brackets.fb, brackets.t_try
    for j in range(n):
        r = lanes[j]
        tt = _secant_or_mid(ta[r], tb[r], fa[r], fb[r])
        if not (ta[r] < tt and tt < tb[r]):
            tt = 0.5 * (ta[r] + tb[r])
        t_try[r] = tt
    _points_at(rays, s, t_try, lanes, n, work.pts)
