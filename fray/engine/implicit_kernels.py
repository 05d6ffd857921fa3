"""numba kernel: robust ray marching of any traced field by interval root isolation.

No `max_gradient` is needed.  Each ray walks its segment front to back; a piece
[t, t + h] is skipped when the interval enclosure of F over its bounding box
excludes 0 (proof that no surface lies there), and halved otherwise.  A piece
shorter than `eps` whose end values change sign holds a root, which bisection
then pins down.  Skipped pieces double in length, so empty space costs a few
steps, and no step can jump over a surface the way a mis-tuned sphere tracer
can.  Rays run in chunks so the tape interpreters share each instruction's
decoding across many rays; finished rays are compacted out after every step.
"""

import math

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


@numba.njit(cache=True, inline="always")
def _inside(f):
    return f <= 0.0  # NaN is outside


@numba.njit(cache=True, inline="always")
def _accept(r, g, side_new, grow, t, tb, h, sgn, t1, t_hit, status):
    """Step over a piece proven to lie on one side (+1 outside, -1 inside).  If the ray
    was on the other side before it, the crossing sits on the piece's start: a hit
    (rounding can put a root exactly between two proven pieces)."""
    if sgn[r] != 0 and side_new != sgn[r]:
        t_hit[g] = t[r]
        status[g] = STATUS_HIT
        return
    sgn[r] = side_new
    t[r] = tb[r]
    h[r] *= grow
    if t[r] >= t1[g]:
        status[g] = STATUS_MISS


@numba.njit(cache=True, parallel=True, error_model="numpy")
def march(code, consts, nregs, out, gcode, gconsts, gnregs, gouts, use_mvf,
          origins, dirs, t0, t1, eps, refine, max_steps, t_hit, status, flags):
    """Find the first root of the field along each ray inside [t0, t1].

    origins, dirs: (n, 3); t0, t1: (n,); eps: segment length that is tested for a
    sign change; refine: false-position steps after a bracket is found.  Writes
    t_hit (inf on a miss), status (HIT/MISS/LIMIT) and flags (FLAG_NAN where the
    field was undefined somewhere on the ray).

    With `use_mvf` (only for continuous fields), a piece whose plain enclosure
    may hold 0 gets a second chance from the mean-value form along the ray,
    F(mid) +- max|grad F . d| h/2, with the gradient bounded by the gradient tape
    (gcode, outputs gouts).  Near a surface that bound is far tighter than the
    plain enclosure, so rays leaving a surface (shadows) or grazing it take far
    fewer steps.
    """
    n = origins.shape[0]
    nchunks = (n + CHUNK - 1) // CHUNK
    for ci in numba.prange(nchunks):
        s = ci * CHUNK
        m = min(CHUNK, n - s)
        lo = np.zeros((nregs, CHUNK))
        hi = np.zeros((nregs, CHUNK))
        inlo = np.empty((3, CHUNK))
        inhi = np.empty((3, CHUNK))
        regs = np.zeros((nregs, CHUNK))
        pts = np.empty((3, CHUNK))
        t = np.empty(CHUNK)
        h = np.empty(CHUNK)
        tb = np.empty(CHUNK)
        ba = np.empty(CHUNK)
        bb = np.empty(CHUNK)
        act = np.empty(CHUNK, dtype=np.int64)
        cand = np.empty(CHUNK, dtype=np.int64)
        fa = np.empty(CHUNK)
        va = np.empty(CHUNK)
        vb = np.empty(CHUNK)
        tmid = np.empty(CHUNK)
        side = np.empty(CHUNK, dtype=np.bool_)
        glo = np.zeros((gnregs, CHUNK))
        ghi = np.zeros((gnregs, CHUNK))
        blo = np.empty((3, CHUNK))
        bhi = np.empty((3, CHUNK))
        fail = np.empty(CHUNK, dtype=np.int64)
        keep = np.empty(CHUNK, dtype=np.int64)
        mvf_len = np.empty(CHUNK)
        sgn = np.zeros(CHUNK, dtype=np.int8)  # side of the last proven piece, 0: none
        freed = np.zeros(CHUNK, dtype=np.bool_)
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
                act[nact] = r
                nact += 1
            else:
                status[g] = STATUS_MISS
        steps = 0
        while nact > 0:
            steps += 1
            if steps > max_steps:
                for j in range(nact):
                    status[s + act[j]] = STATUS_LIMIT
                break
            # -- enclose F over each active ray's next piece
            for j in range(nact):
                r = act[j]
                g = s + r
                ta = t[r]
                tbr = min(ta + h[r], t1[g])
                tb[r] = tbr
                for a in range(3):
                    pa = origins[g, a] + ta * dirs[g, a]
                    pb = origins[g, a] + tbr * dirs[g, a]
                    inlo[a, j] = min(pa, pb)
                    inhi[a, j] = max(pa, pb)
            run_intervals(code, consts, lo, hi, inlo, inhi, nact)
            ncand = 0
            nfail = 0
            nkeep = 0
            for j in range(nact):
                r = act[j]
                g = s + r
                fl = lo[out, j]
                fh = hi[out, j]
                if fl != fl:
                    flags[g] |= FLAG_NAN
                if fl != fl or fl > 0.0 or fh < 0.0:
                    # proven free of surface: step over it and grow
                    _accept(r, g, -1 if fh < 0.0 else 1, 2.0, t, tb, h, sgn, t1, t_hit,
                            status)
                elif use_mvf and tb[r] - t[r] <= mvf_len[r]:
                    fail[nfail] = j  # small enough for the mean-value form to pay
                    nfail += 1
                else:
                    keep[nkeep] = j
                    nkeep += 1
            if use_mvf and nfail > 0:
                for q in range(nfail):
                    j = fail[q]
                    r = act[j]
                    g = s + r
                    tm = 0.5 * (t[r] + tb[r])
                    for a in range(3):
                        blo[a, q] = inlo[a, j]
                        bhi[a, q] = inhi[a, j]
                        pts[a, q] = origins[g, a] + tm * dirs[g, a]
                run_intervals(gcode, gconsts, glo, ghi, blo, bhi, nfail)
                run_points(code, consts, regs, pts, nfail)
                for q in range(nfail):
                    r = act[fail[q]]
                    g = s + r
                    # bound of the directional derivative over the box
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
                    slope = max(abs(dl), abs(dh))
                    fm = regs[out, q]
                    # a margin for rounding: F(mid) and the plain enclosures round
                    # differently, and a root on a piece's end must not fall between
                    w = 0.5 * slope * (tb[r] - t[r]) * (1.0 + 1e-6) + 1e-10
                    freed[q] = (fm == fm and w == w and w < np.inf
                                and (fm - w > 0.0 or fm + w < 0.0))
                    # adapt per ray: try the form on longer pieces while it pays
                    span = t1[g] - t0[g]
                    if freed[q]:
                        mvf_len[r] = min(2.0 * mvf_len[r], span)
                    else:
                        mvf_len[r] *= 0.5
                    if freed[q]:
                        _accept(r, g, -1 if fm < 0.0 else 1, 2.0, t, tb, h, sgn, t1, t_hit,
                                status)
            for q in range(nfail):
                if not freed[q]:
                    keep[nkeep] = fail[q]
                    nkeep += 1
            for q in range(nkeep):
                r = act[keep[q]]
                if tb[r] - t[r] <= eps:
                    cand[ncand] = r
                    ncand += 1
                else:
                    h[r] = (tb[r] - t[r]) * 0.5
            # -- small pieces that may hold a surface: look for a sign change
            if ncand > 0:
                for j in range(ncand):
                    r = cand[j]
                    g = s + r
                    for a in range(3):
                        pts[a, j] = origins[g, a] + t[r] * dirs[g, a]
                run_points(code, consts, regs, pts, ncand)
                for j in range(ncand):
                    fa[j] = regs[out, j]
                for j in range(ncand):
                    r = cand[j]
                    g = s + r
                    for a in range(3):
                        pts[a, j] = origins[g, a] + tb[r] * dirs[g, a]
                run_points(code, consts, regs, pts, ncand)
                nbr = 0
                for j in range(ncand):
                    r = cand[j]
                    g = s + r
                    fb = regs[out, j]
                    if fa[j] != fa[j] or fb != fb:
                        flags[g] |= FLAG_NAN
                    if _inside(fa[j]) != _inside(fb):  # NaN counts as outside
                        ba[r] = t[r]
                        bb[r] = tb[r]
                        va[r] = fa[j]
                        vb[r] = fb
                        side[r] = _inside(fa[j])  # the ray's starting side
                        cand[nbr] = r
                        nbr += 1
                    else:
                        # touches, but does not cross: go on
                        _accept(r, g, -1 if _inside(fb) else 1, 1.0, t, tb, h, sgn, t1,
                                t_hit, status)
                # refine the brackets, all lanes in step: false position with the
                # Illinois fix (superlinear on smooth fields), bisection where a value
                # is undefined or the secant falls outside the bracket's middle
                for _ in range(refine):
                    for j in range(nbr):
                        r = cand[j]
                        g = s + r
                        w = bb[r] - ba[r]
                        tm = 0.5 * (ba[r] + bb[r])
                        if va[r] == va[r] and vb[r] == vb[r] and va[r] != vb[r]:
                            ts = ba[r] - va[r] * w / (vb[r] - va[r])
                            if ba[r] + 1e-3 * w < ts < bb[r] - 1e-3 * w:
                                tm = ts
                        tmid[r] = tm
                        for a in range(3):
                            pts[a, j] = origins[g, a] + tm * dirs[g, a]
                    run_points(code, consts, regs, pts, nbr)
                    for j in range(nbr):
                        r = cand[j]
                        fm = regs[out, j]
                        if _inside(fm) == side[r]:
                            ba[r] = tmid[r]
                            va[r] = fm
                            vb[r] *= 0.5  # Illinois: the kept end's weight halves
                        else:
                            bb[r] = tmid[r]
                            vb[r] = fm
                            va[r] *= 0.5
                for j in range(nbr):
                    r = cand[j]
                    g = s + r
                    t_hit[g] = ba[r]  # the last point still on the ray's starting side
                    status[g] = STATUS_HIT
            # -- compact
            k = 0
            for j in range(nact):
                r = act[j]
                if status[s + r] == STATUS_ACTIVE:
                    act[k] = r
                    k += 1
            nact = k


@numba.njit(cache=True, parallel=True)
def clip_to_box(origins, dirs, lo, hi, tmin, tmax, t0, t1):
    """Slab test: the part [t0, t1] of each ray inside the box, within [tmin, tmax]."""
    n = origins.shape[0]
    for i in numba.prange(n):
        a = tmin[i]
        b = tmax[i]
        for k in range(3):
            d = dirs[i, k]
            o = origins[i, k]
            if d != 0.0:
                inv = 1.0 / d
                ta = (lo[k] - o) * inv
                tb = (hi[k] - o) * inv
                if ta > tb:
                    ta, tb = tb, ta
                a = max(a, ta)
                b = min(b, tb)
            elif o < lo[k] or o > hi[k]:
                b = -math.inf
        t0[i] = a
        t1[i] = b
