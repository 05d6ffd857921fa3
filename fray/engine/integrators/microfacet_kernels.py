"""GGX (Trowbridge-Reitz) microfacets for the path integrator's rough lobes: the isotropic
distribution D, Smith's height-correlated masking-shadowing G2 (Heitz 2014, eq. 99), the
distribution of visible normals sampled by the spherical cap of Dupuy & Benyoub 2023
(exact for Heitz 2018's VNDF), Schlick's conductor Fresnel from a colour, and the
reflection and transmission lobes of a rough interface as pbrt-v4's DielectricBxDF
(Walter et al. 2007 with the generalised half vector; transmission in radiance mode,
so divided by eta'^2).

Everything works in the local frame of the shading normal (z up, wo.z > 0): `local`
and `world` convert with `bsdf_kernels.frame`. alpha is the GGX width, roughness^2 as
Blender and Mitsuba expose it; below SMOOTH_ALPHA a lobe is a delta lobe instead
(pbrt-v4's EffectivelySmooth threshold), which `bsdf_kernels` handles.
All functions are numba inline helpers.
"""

import math

import numba

from ..vecmath import add, dot, fresnel, neg, normalize, normalize_or, scale

__all__ = ["SMOOTH_ALPHA", "ggx_d", "smith_lambda", "smith_g1", "smith_g2", "sample_vndf",
           "vndf_pdf", "schlick", "reflect_eval", "transmit_eval", "half_reflect",
           "half_transmit", "local", "world"]

SMOOTH_ALPHA = 1e-3  # alpha below this: the lobe is a delta lobe (roughness < 0.0316)


@numba.njit(cache=True, inline="always")
def local(t, b, n, v):
    """v in the frame (t, b, n)."""
    return dot(t, v), dot(b, v), dot(n, v)


@numba.njit(cache=True, inline="always")
def world(t, b, n, v):
    """v from the frame (t, b, n) back to world coordinates."""
    return (t[0] * v[0] + b[0] * v[1] + n[0] * v[2], t[1] * v[0] + b[1] * v[1] + n[1] * v[2],
            t[2] * v[0] + b[2] * v[1] + n[2] * v[2])


@numba.njit(cache=True, inline="always")
def ggx_d(alpha, h):
    """Normal distribution D(h) = a^2 / (pi ((a^2 - 1) cos^2 + 1)^2); 0 below the surface."""
    if h[2] <= 0.0:
        return 0.0
    a2 = alpha * alpha
    k = (a2 - 1.0) * h[2] * h[2] + 1.0
    return a2 / (math.pi * k * k)


@numba.njit(cache=True, inline="always")
def smith_lambda(alpha, w):
    """Smith's Lambda(w) for GGX: (sqrt(1 + a^2 tan^2) - 1) / 2, +inf at grazing."""
    z2 = w[2] * w[2]
    if z2 <= 0.0:
        return math.inf
    tan2 = max(0.0, 1.0 - z2) / z2
    return 0.5 * (math.sqrt(1.0 + alpha * alpha * tan2) - 1.0)


@numba.njit(cache=True, inline="always")
def smith_g1(alpha, w):
    """Masking of direction w alone."""
    return 1.0 / (1.0 + smith_lambda(alpha, w))


@numba.njit(cache=True, inline="always")
def smith_g2(alpha, wo, wi):
    """Height-correlated masking-shadowing 1 / (1 + Lambda(wo) + Lambda(wi))."""
    return 1.0 / (1.0 + smith_lambda(alpha, wo) + smith_lambda(alpha, wi))


@numba.njit(cache=True, inline="always")
def sample_vndf(alpha, wo, u1, u2):
    """A microfacet normal h drawn from the normals visible from wo (wo.z > 0), density
    `vndf_pdf`: the hemisphere stretched by alpha becomes a sphere, where the visible
    normals are the spherical cap z >= -wo.z around wo (Dupuy & Benyoub 2023, listing 3)."""
    sx, sy, sz = normalize((wo[0] * alpha, wo[1] * alpha, wo[2]))
    phi = 2.0 * math.pi * u1
    z = (1.0 - u2) * (1.0 + sz) - sz
    r = math.sqrt(max(0.0, 1.0 - z * z))
    h = (r * math.cos(phi) + sx) * alpha, (r * math.sin(phi) + sy) * alpha, z + sz
    return normalize_or(h, (0.0, 0.0, 1.0), 0.0)


@numba.njit(cache=True, inline="always")
def vndf_pdf(alpha, wo, h):
    """Density of `sample_vndf` over h: G1(wo) max(0, wo.h) D(h) / wo.z."""
    c = dot(wo, h)
    if c <= 0.0 or wo[2] <= 0.0:
        return 0.0
    return smith_g1(alpha, wo) * c * ggx_d(alpha, h) / wo[2]


@numba.njit(cache=True, inline="always")
def schlick(f0, c):
    """Schlick's Fresnel F0 + (1 - F0)(1 - c)^5 per channel of the colour f0."""
    m = 1.0 - min(max(c, 0.0), 1.0)
    m5 = m * m * m * m * m
    return f0[0] + (1.0 - f0[0]) * m5, f0[1] + (1.0 - f0[1]) * m5, f0[2] + (1.0 - f0[2]) * m5


@numba.njit(cache=True, inline="always")
def half_reflect(wo, wi):
    """Half vector of a reflection (wo.z, wi.z > 0); (0, 0, 0) when wi = -wo."""
    return normalize_or(add(wo, wi), (0.0, 0.0, 0.0), 0.0)


@numba.njit(cache=True, inline="always")
def reflect_eval(alpha, wo, wi):
    """(D G2 / (4 wo.z wi.z), pdf / F, wo.h) of the microfacet reflection wo -> wi: the BRDF
    is F(wo.h) times the first, and `sample_vndf` + mirroring draws wi with density the
    second (times the lobe's own selection probability). Zeros where wi is not above."""
    if wo[2] <= 0.0 or wi[2] <= 0.0:
        return 0.0, 0.0, 0.0
    h = half_reflect(wo, wi)
    c = dot(wo, h)
    if h[2] <= 0.0 or c <= 0.0:
        return 0.0, 0.0, 0.0
    d = ggx_d(alpha, h)
    f = d * smith_g2(alpha, wo, wi) / (4.0 * wo[2] * wi[2])
    return f, smith_g1(alpha, wo) * d / (4.0 * wo[2]), c


@numba.njit(cache=True, inline="always")
def half_transmit(wo, wi, etap):
    """Generalised half vector wo + etap wi of a refraction, turned to z > 0; etap =
    n(wi's side) / n(wo's side)."""
    h = normalize_or(add(wo, scale(wi, etap)), (0.0, 0.0, 0.0), 0.0)
    return h if h[2] >= 0.0 else neg(h)


@numba.njit(cache=True, inline="always")
def transmit_eval(alpha, wo, wi, etap):
    """(f, pdf) of the rough dielectric's transmission wo -> wi (wo.z > 0 > wi.z), with
    etap = n(wi's side) / n(wo's side): f = (1 - F) D G2 |wi.h wo.h| / (|wi.z| wo.z
    (wi.h + wo.h / etap)^2) / etap^2 (radiance), pdf = vndf_pdf(h) (1 - F) |wi.h| /
    (wi.h + wo.h / etap)^2 (the half-vector Jacobian, times the chance of refracting).
    Zeros for microfacets facing away from either direction."""
    if wo[2] <= 0.0 or wi[2] >= 0.0:
        return 0.0, 0.0
    h = half_transmit(wo, wi, etap)
    co, ci = dot(wo, h), dot(wi, h)
    if h[2] <= 0.0 or co <= 0.0 or ci >= 0.0:
        return 0.0, 0.0
    t = 1.0 - fresnel(co, 1.0 / etap)[0]
    s = ci + co / etap
    denom = s * s
    d = ggx_d(alpha, h)
    f = t * d * smith_g2(alpha, wo, wi) * abs(ci * co) / (-wi[2] * wo[2] * denom)
    return f / (etap * etap), vndf_pdf(alpha, wo, h) * t * abs(ci) / denom
