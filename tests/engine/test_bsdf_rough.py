"""The path integrator's rough (GGX) lobes: sampling against pdf by χ² (bsdf_chi2, after
Mitsuba 3), the microfacet distribution against its normalisation identities, energy
(a white furnace per lobe), reciprocity, and the limit roughness -> 0."""

import math

import numpy as np
import pytest
from bsdf_chi2 import ALPHA, NORMAL, ROUGH_CASES, chi2_p, draw, evaluate, incoming, table

import fray
from fray.engine.integrators.microfacet_kernels import ggx_d, vndf_pdf

WHITE = (1.0, 1.0, 1.0)


@pytest.mark.parametrize("name, mt, theta, entering", ROUGH_CASES,
                         ids=[f"{c[0]}-{c[2]}" for c in ROUGH_CASES])
def test_rough_sampling_matches_pdf_chi2(name, mt, theta, entering):
    """α = 0.01 with Šidák's correction over every χ² case (bsdf_chi2.CASES)."""
    assert chi2_p(table(mt), 0, theta, entering) > ALPHA, (name, theta, entering)


def _sphere_quadrature(q=96):
    """Gauss-Legendre nodes and weights over the upper hemisphere (dω = dz dφ)."""
    x, w = np.polynomial.legendre.leggauss(q)
    z, wz = (x + 1) / 2, w / 2
    phi, wp = (x + 1) * math.pi, w * math.pi
    return z, wz, phi, wp


@pytest.mark.parametrize("alpha", [0.04, 0.25, 0.81])
def test_ggx_normalisation_identities(alpha):
    """∫ D(h) cos θh dω = 1, and the visible normals' density integrates to 1 for any
    wo (Heitz 2014: ∫ G1(wo) max(0, wo.h) D(h) dω = cos θo, which ties G1 to D)."""
    x, w = np.polynomial.legendre.leggauss(400)
    t = (x + 1) * math.pi / 4  # θ in [0, π/2]: D is sharp near the pole for small alpha
    d = np.array([ggx_d(alpha, (math.sin(a), 0.0, math.cos(a))) for a in t])
    assert 2 * math.pi * np.sum(w * math.pi / 4 * d * np.cos(t) * np.sin(t)) == \
        pytest.approx(1.0, abs=1e-6)
    x, w = np.polynomial.legendre.leggauss(160)
    t, wt = (x + 1) * math.pi / 4, w * math.pi / 4
    p, wp = (x + 1) * math.pi, w * math.pi
    for theta_o in (0.1, 0.8, 1.4):
        wo = (math.sin(theta_o), 0.0, math.cos(theta_o))
        total = sum(wt[i] * wp[j] * math.sin(t[i]) * vndf_pdf(
            alpha, wo, (math.sin(t[i]) * math.cos(p[j]), math.sin(t[i]) * math.sin(p[j]),
                        math.cos(t[i]))) for i in range(len(t)) for j in range(len(p)))
        assert total == pytest.approx(1.0, abs=2e-3), (alpha, theta_o)


def test_conductor_at_normal_incidence_closed_form():
    """wo = wi = n: h = n, D = 1 / (π α²), G2 = 1, F = F0: f = F0 / (4 π α²)."""
    col = (0.9, 0.6, 0.3)
    r = 0.5
    mt = fray.Material(diffuse=0.0, reflection=1.0, metallic=True, color=col, roughness=r)
    f, _ = evaluate(table(mt), 0, (0.0, 0.0, -1.0), np.array([NORMAL]))
    np.testing.assert_allclose(f[0], np.array(col) / (4 * math.pi * r**4), rtol=1e-12)


def test_sample_agrees_with_evaluate():
    """Each valid non-delta sample's pdf is evaluate's pdf at wi and its weight is
    f |cos| / pdf; samples leave by the side their lobe says."""
    mt = fray.Material(diffuse=0.3, specular=0.5, reflection=0.3, transmission=0.4,
                       color=(0.7, 0.5, 0.3), metallic=False, roughness=0.45)
    tab = table(mt)
    for entering in (True, False):
        d = incoming(0.9)
        wi, weight, pdf, delta = draw(tab, 0, d, 20_000, 4, entering)
        ok = ~delta & (pdf > 0)
        assert not delta.any() and ok.mean() > 0.8
        f, pdf_e = evaluate(tab, 0, d, wi[ok], entering)
        np.testing.assert_allclose(pdf_e, pdf[ok], rtol=1e-12)
        np.testing.assert_allclose(weight[ok], f * np.abs(wi[ok, 2:3]) / pdf[ok, None],
                                   rtol=1e-12)
        assert (weight[~ok] == 0).all()


LOBES = {
    "conductor": lambda r: fray.Material(diffuse=0.0, reflection=1.0, color=WHITE,
                                         metallic=True, roughness=r),
    "dielectric": lambda r: fray.Material(diffuse=0.0, transmission=1.0, ior=1.5,
                                          color=WHITE, roughness=r),
    "plastic": lambda r: fray.Material(color=WHITE, specular=1.0, roughness=r),
    "coat": lambda r: fray.Material(color=(0.0, 0.0, 0.0), specular=1.0, roughness=r),
    "mix": lambda r: fray.Material(diffuse=0.5, specular=0.5, reflection=0.5,
                                   transmission=0.5, color=WHITE, roughness=r),
}


@pytest.mark.parametrize("lobe", sorted(LOBES))
def test_white_furnace_per_lobe(lobe):
    """mean f cos / pdf <= 1.01 over incoming directions and roughness, from outside and
    (dielectrics, with the radiance scaling eta^2 divided out) from inside; a white
    conductor loses only what single-scattering GGX loses (>= 0.97 at roughness 0.2)."""
    rng = np.random.default_rng(11)
    for r in (0.2, 0.5, 0.9):
        tab = table(LOBES[lobe](r))
        for theta in rng.uniform(0, 0.49 * math.pi, 4):
            for entering in (True, False):
                d = incoming(theta)
                wi, weight, _, _ = draw(tab, 0, d, 50_000, int(theta * 1e6), entering)
                refracted = wi[:, 2] < 0
                eta = 1 / 1.5 if entering else 1.5
                weight[refracted] /= eta * eta
                mean = weight.mean(axis=0).max()
                assert mean <= 1.01, (lobe, r, theta, entering, mean)
                if lobe == "conductor" and r == 0.2 and theta < 1.2:
                    assert mean >= 0.97, (theta, mean)


def _ggx_albedo(alpha, theta, q=600):
    """Directional albedo of a white GGX conductor by quadrature over wi, written here in
    NumPy from the textbook D and height-correlated Smith G2 (not the kernels')."""
    wo = np.array([math.sin(theta), 0.0, math.cos(theta)])
    x, w = np.polynomial.legendre.leggauss(q)
    t, wt = (x + 1) * math.pi / 4, w * math.pi / 4
    p, wp = (x + 1) * math.pi, w * math.pi
    tt, pp = np.meshgrid(t, p, indexing="ij")
    wi = np.stack([np.sin(tt) * np.cos(pp), np.sin(tt) * np.sin(pp), np.cos(tt)], -1)
    h = wi + wo
    h /= np.linalg.norm(h, axis=-1, keepdims=True)
    a2 = alpha * alpha
    d = a2 / (np.pi * ((a2 - 1) * h[..., 2] ** 2 + 1) ** 2)

    def lam(z):
        return 0.5 * (np.sqrt(1 + a2 * (1 - z * z) / (z * z)) - 1)

    g2 = 1 / (1 + lam(wo[2]) + lam(wi[..., 2]))
    f_cos = d * g2 / (4 * wo[2])
    return float(np.sum(f_cos * np.sin(tt) * wt[:, None] * wp[None, :]))


@pytest.mark.parametrize("r, theta", [(0.5, 0.0), (0.5, 1.3), (0.9, 0.0), (0.9, 0.7)])
def test_conductor_mean_weight_is_its_albedo(r, theta):
    """The sampled estimator of a white conductor's directional albedo (weights F G2 /
    G1) matches the albedo by quadrature within 4 standard errors (0.916, 0.839, 0.420,
    0.461: single-scattering GGX loses energy with roughness)."""
    wi, weight, _, _ = draw(table(LOBES["conductor"](r)), 0, incoming(theta), 200_000, 9)
    got = weight[:, 0]
    assert got.mean() == pytest.approx(_ggx_albedo(r * r, theta),
                                       abs=4 * got.std() / math.sqrt(len(got)) + 1e-4)


def _random_pairs(rng, k, lower=False):
    """k pairs of unit directions above the surface (wi below it when lower)."""
    def hemi():
        v = rng.normal(size=(k, 3))
        v[:, 2] = np.abs(v[:, 2]) + 0.05
        return v / np.linalg.norm(v, axis=1, keepdims=True)
    a, b = hemi(), hemi()
    if lower:
        b[:, 2] = -b[:, 2]
    return a, b


def _f(tab, wo, wi, entering):
    out = np.empty((len(wo), 3))
    for i in range(len(wo)):  # one incoming direction per call
        out[i] = evaluate(tab, 0, -wo[i], wi[i:i + 1], entering)[0][0]
    return out


@pytest.mark.parametrize("lobe", ["conductor", "dielectric", "coat"])
def test_reflection_is_reciprocal(lobe):
    """f(wo, wi) = f(wi, wo) for the microfacet reflections (not for the plastic's
    Lambertian base, which keeps 1 - F(cos_o) of the light: pbrt's simplification)."""
    rng = np.random.default_rng(5)
    tab = table(LOBES[lobe](0.4))
    wo, wi = _random_pairs(rng, 200)
    for entering in (True, False):
        a, b = _f(tab, wo, wi, entering), _f(tab, wi, wo, entering)
        assert (a > 0).all()
        np.testing.assert_allclose(a, b, rtol=1e-10)


def test_transmission_obeys_the_adjoint_rule():
    """In radiance units the transmission from side i into side o satisfies
    f(wo -> wi) = f(wi -> wo) / eta'^2 with eta' = n_o / n_i (Veach's thesis, 5.2)."""
    rng = np.random.default_rng(6)
    tab = table(LOBES["dielectric"](0.5))
    wo, wi = _random_pairs(rng, 300, lower=True)
    fwd = _f(tab, wo, wi, True)  # wo outside, wi inside the glass
    back = _f(tab, -wi, -wo, False)  # the same pair seen from inside (normal flipped)
    on = fwd[:, 0] > 0
    assert on.mean() > 0.1  # the rest cannot refract into each other
    np.testing.assert_allclose(fwd[on], back[on] / 1.5**2, rtol=1e-10)


@pytest.mark.parametrize("lobe", ["conductor", "dielectric"])
def test_roughness_to_zero_is_the_smooth_lobe(lobe):
    """Below the threshold (alpha = r^2 < 1e-3) the lobe is the delta lobe itself; just
    above it, samples stay within a degree or two of the mirror / refracted direction
    and carry the smooth lobe's mean weight."""
    d = incoming(0.6)
    smooth = draw(table(LOBES[lobe](0.0)), 0, d, 4000, 1)
    tiny = draw(table(LOBES[lobe](0.03)), 0, d, 4000, 1)
    for got, want in zip(tiny, smooth, strict=True):
        np.testing.assert_array_equal(got, want)
    wi_s, w_s, _, delta_s = smooth
    wi_r, w_r, pdf_r, delta_r = draw(table(LOBES[lobe](0.05)), 0, d, 40_000, 2)
    assert delta_s.all() and not delta_r.any() and (pdf_r > 0).mean() > 0.99
    for side in (1, -1):
        ref = wi_s[np.sign(wi_s[:, 2]) == side]
        got = wi_r[np.sign(wi_r[:, 2]) == side]
        if len(ref) == 0:
            assert len(got) < 0.01 * len(wi_r)
            continue
        cosines = got @ ref[0]
        assert np.quantile(cosines, 0.9) > math.cos(math.radians(2.0)), side
    share = (wi_r[:, 2] > 0).mean(), (wi_s[:, 2] > 0).mean()
    assert share[0] == pytest.approx(share[1], abs=0.02)
    refl = wi_r[:, 2] > 0
    if lobe == "conductor":
        assert w_r.mean() == pytest.approx(w_s.mean(), rel=0.01)
    else:  # per side: both lobes carry eta^2-scaled radiance the same way
        assert w_r[refl].mean() == pytest.approx(w_s[wi_s[:, 2] > 0].mean(), rel=0.02)
        assert w_r[~refl].mean() == pytest.approx(w_s[wi_s[:, 2] < 0].mean(), rel=0.02)


def test_roughness_is_validated():
    with pytest.raises(ValueError):
        fray.Material(roughness=1.5)
    assert fray.Material(roughness=0.3).roughness == 0.3
