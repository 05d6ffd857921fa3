"""The χ² test of BSDF sampling against its pdf, shared by test_path.py (smooth lobes)
and test_bsdf_rough.py (GGX lobes), after Mitsuba 3's chi2 module: directions drawn by
`sample` are binned on a (theta, phi) grid over the whole sphere and compared with
`evaluate`'s pdf integrated over each cell (adaptive Gauss-Legendre);
delta and invalid samples share one more cell, whose expected count is what the pdf
leaves of 1; cells expecting < 5 are pooled into one; the p-value is scipy's
gammaincc. Every case of every file is listed in CASES, so that Šidák's correction
runs over all of them: each passes at ALPHA = 1 - 0.99^(1 / len(CASES)).
"""

import math

import numpy as np
from scipy.special import gammaincc

import fray
from fray.engine.build import _material_row
from fray.engine.integrators.bsdf_kernels import eval_batch, sample_batch
from fray.engine.layout import MATERIAL_WIDTH

SIGNIFICANCE = 0.01
NORMAL = (0.0, 0.0, 1.0)


def table(*materials):
    """The material table of these materials, one row each."""
    return np.array([_material_row(m) for m in materials]).reshape(-1, MATERIAL_WIDTH)


def incoming(theta):
    """Unit incoming direction (travelling towards the surface, normal +z) at polar angle
    theta from the normal, in the xz-plane."""
    return np.array([math.sin(theta), 0.0, -math.cos(theta)])


def draw(tab, m, d, count, seed, entering=True):
    """(wi, weight, pdf, delta) of `count` samples for incoming direction d."""
    rng = np.random.default_rng(seed)
    u = rng.random((count, 4))
    dirs = np.ascontiguousarray(np.broadcast_to(d, (count, 3)))
    wi, weight, pdf = np.empty((count, 3)), np.empty((count, 3)), np.empty(count)
    delta = np.empty(count, dtype=bool)
    sample_batch(0, count, tab, m, dirs, NORMAL, entering, u, wi, weight, pdf, delta)
    return wi, weight, pdf, delta


def evaluate(tab, m, d, wi, entering=True):
    """(f (n, 3), pdf (n,)) of `evaluate` for incoming d and outgoing directions wi."""
    wi = np.ascontiguousarray(wi, dtype=np.float64)
    f, pdf = np.empty((len(wi), 3)), np.empty(len(wi))
    dirs = np.ascontiguousarray(np.broadcast_to(d, wi.shape))
    eval_batch(0, len(wi), tab, m, dirs, NORMAL, entering, wi, f, pdf)
    return f, pdf


def _gauss(tab, m, d, entering, rects, x, w):
    """Gauss-Legendre integrals of the pdf over rects (k, 4) = theta0, theta1, phi0, phi1
    (dω = sin theta dθ dφ), len(x) x len(x) nodes each."""
    t0, t1, p0, p1 = rects.T
    tt = t0[:, None] + (t1 - t0)[:, None] * (x + 1) / 2  # (k, q)
    pp = p0[:, None] + (p1 - p0)[:, None] * (x + 1) / 2
    st = np.sin(tt)
    dirs = np.stack(np.broadcast_arrays(st[:, :, None] * np.cos(pp)[:, None, :],
                                        st[:, :, None] * np.sin(pp)[:, None, :],
                                        np.cos(tt)[:, :, None]), -1)
    _, pdf = evaluate(tab, m, d, dirs.reshape(-1, 3), entering)
    wt = w * st * ((t1 - t0) / 2)[:, None]
    wp = w * ((p1 - p0) / 2)[:, None]
    return np.einsum("kij,ki,kj->k", pdf.reshape(len(rects), len(x), len(x)), wt, wp)


def _quarters(rects):
    t0, t1, p0, p1 = rects.T
    tm, pm = (t0 + t1) / 2, (p0 + p1) / 2
    kids = [np.stack(r, -1) for r in ((t0, tm, p0, pm), (t0, tm, pm, p1),
                                      (tm, t1, p0, pm), (tm, t1, pm, p1))]
    return np.stack(kids, 1).reshape(-1, 4)


def cell_integrals(tab, m, d, entering, nt, nphi, count, sub=6, depth=8):
    """(nt, nphi) integrals of the pdf over the cells of the (theta, phi) grid, adaptive:
    a rectangle whose Gauss-Legendre integral differs from the sum over its quarters by
    more than 0.05 sigma of a count of `count` samples is split, down to `depth` levels
    (the GGX lobes end abruptly where microfacet normals reach the horizon)."""
    x, w = np.polynomial.legendre.leggauss(sub)
    it, ip = np.meshgrid(np.arange(nt), np.arange(nphi), indexing="ij")
    ht, hp = np.pi / nt, 2 * np.pi / nphi
    rects = np.stack([it * ht, (it + 1) * ht, ip * hp, (ip + 1) * hp], -1).reshape(-1, 4)
    owner = np.arange(nt * nphi)
    whole = _gauss(tab, m, d, entering, rects, x, w)
    out = np.zeros(nt * nphi)
    for level in range(depth + 1):
        kids = _quarters(rects)
        parts = _gauss(tab, m, d, entering, kids, x, w).reshape(-1, 4)
        fine = parts.sum(axis=1)
        tol = 0.05 * np.sqrt(np.maximum(np.abs(fine) * count, 1.0)) / count
        done = (np.abs(fine - whole) <= tol) | (level == depth)
        np.add.at(out, owner[done], fine[done])
        rects, whole = kids.reshape(-1, 4, 4)[~done].reshape(-1, 4), parts[~done].ravel()
        owner = np.repeat(owner[~done], 4)
        if len(rects) == 0:
            break
    return out.reshape(nt, nphi)


def chi2_p(tab, m, theta, entering=True, count=1_000_000, nt=40, nphi=80, seed=0):
    """p-value of the χ² test of `sample` against `evaluate`'s pdf (module docstring)."""
    d = incoming(theta)
    wi, _, pdf_s, delta = draw(tab, m, d, count, seed, entering)
    valid = ~delta & (pdf_s > 0)
    w = wi[valid]
    t = np.arccos(np.clip(w[:, 2], -1, 1))
    phi = np.arctan2(w[:, 1], w[:, 0]) % (2 * np.pi)
    it = np.minimum((t / np.pi * nt).astype(int), nt - 1)
    ip = np.minimum((phi / (2 * np.pi) * nphi).astype(int), nphi - 1)
    observed = np.bincount(it * nphi + ip, minlength=nt * nphi).astype(float)
    expected = count * cell_integrals(tab, m, d, entering, nt, nphi, count).ravel()
    observed = np.append(observed, (~valid).sum())
    expected = np.append(expected, max(count - expected.sum(), 0.0))
    small = expected < 5
    obs = np.append(observed[~small], observed[small].sum())
    exp = np.append(expected[~small], expected[small].sum())
    keep = exp > 0
    assert obs[~keep].sum() == 0, "samples where the pdf is zero"
    chi2 = float(((obs[keep] - exp[keep]) ** 2 / exp[keep]).sum())
    return float(gammaincc((keep.sum() - 1) / 2, chi2 / 2))


def _rough(**kw):
    return fray.Material(**kw)


# (name, material, theta, entering): every χ² case of both files
CASES = [(name, mt, theta, True) for name, mt in (
    ("lambert", fray.Material(color=(0.8, 0.8, 0.8))),
    ("plastic", fray.plastic()),
    ("mixed", fray.Material(diffuse=0.7, reflection=0.4, transmission=0.3, specular=0.5)),
) for theta in (0.3, 1.3)]
ROUGH_CASES = [
    (f"conductor r={r}", fray.Material(diffuse=0.0, reflection=1.0, metallic=True,
                                       color=(0.9, 0.6, 0.3), roughness=r), theta, True)
    for r in (0.2, 0.5, 0.9) for theta in (0.2, 1.2)
] + [
    (f"dielectric r={r} {'in' if e else 'out'}",
     fray.Material(diffuse=0.0, transmission=1.0, ior=1.5, roughness=r), theta, e)
    for r in (0.3, 0.7) for theta in (0.3, 1.1) for e in (True, False)
] + [
    ("rough plastic", fray.Material(color=(0.5, 0.6, 0.7), specular=0.8, roughness=0.4),
     0.7, True),
    ("rough mix", fray.Material(diffuse=0.4, specular=0.6, reflection=0.3,
                                transmission=0.3, roughness=0.5), 0.9, True),
]
CASES += ROUGH_CASES
ALPHA = 1 - (1 - SIGNIFICANCE) ** (1 / len(CASES))
