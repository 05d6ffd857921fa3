"""BSDFs of the path integrator: a fray `Material` row read as an energy-conserving mix of
a Lambertian base under an optional smooth dielectric coat (plastic), a smooth conductor
(mirror) and a smooth dielectric (glass with Fresnel).

Mapping of the material columns (`engine.layout`), chosen so that the Whitted presets
mean what they look like: the lobe weights are MAT_DIFFUSE (base), MAT_REFLECTION
(mirror, tinted by MAT_COLOR when MAT_METALLIC) and MAT_TRANSMISSION (glass, refraction
tinted by MAT_COLOR, index MAT_IOR); where they sum past 1 they are scaled to sum to 1,
so no material creates energy. The base is Lambertian with albedo MAT_COLOR; on a
non-metal, MAT_SPECULAR > 0 puts a smooth coat of index MAT_IOR over it that reflects
specular * F(cos_o) and lets the rest reach the base (a plastic). The Blinn-Phong
shininess, ambient and the Whitted light-sample counts mean nothing here.

Directions follow the kernels' convention: `d` is the incoming ray direction (towards
the surface), wo = -d, wi the sampled direction away from it; `n` and `ng` are the
shading and geometric normals turned against d. Only the base is non-delta, so `eval`
and `pdf` cover it alone; `sample` returns delta lobes with pdf 0 and delta = True.
All functions are numba inline helpers, plus two batch kernels for tests and tools.
"""

import math

import numba

from ..layout import (
    MAT_COLOR,
    MAT_DIFFUSE,
    MAT_IOR,
    MAT_METALLIC,
    MAT_REFLECTION,
    MAT_SPECULAR,
    MAT_TRANSMISSION,
)
from ..vecmath import add, dot, fresnel, load3, normalize, reflect, refract, scale, store3

__all__ = ["lobe_weights", "coat_reflectance", "eval_base", "sample", "frame",
           "eval_batch", "sample_batch"]

INV_PI = 1.0 / math.pi


@numba.njit(cache=True, inline="always")
def lobe_weights(materials, m):
    """(base, mirror, glass) weights of material m, scaled down to sum to at most 1."""
    wd = materials[m, MAT_DIFFUSE]
    wm = materials[m, MAT_REFLECTION]
    wt = materials[m, MAT_TRANSMISSION]
    total = wd + wm + wt
    if total > 1.0:
        return wd / total, wm / total, wt / total
    return wd, wm, wt


@numba.njit(cache=True, inline="always")
def coat_reflectance(materials, m, cos_o):
    """Fraction of light the base's coat reflects at cos_o: specular * Fresnel from air
    into MAT_IOR; 0 for metals and uncoated materials."""
    ks = materials[m, MAT_SPECULAR]
    if ks <= 0.0 or materials[m, MAT_METALLIC] > 0.0:
        return 0.0
    return ks * fresnel(cos_o, 1.0 / materials[m, MAT_IOR])[0]


@numba.njit(cache=True, inline="always")
def frame(n):
    """Two unit tangents completing n to an orthonormal basis (Duff et al. 2017)."""
    s = 1.0 if n[2] >= 0.0 else -1.0
    a = -1.0 / (s + n[2])
    b = n[0] * n[1] * a
    return (1.0 + s * n[0] * n[0] * a, s * b, -s * n[0]), (b, s + n[1] * n[1] * a, -n[1])


@numba.njit(cache=True)
def eval_base(materials, m, n, ng, wo, wi):
    """(k, pdf): the base lobe's BSDF is k * MAT_COLOR (no cosine), and pdf the solid-angle
    density with which `sample` draws wi (lobe choice included). 0, 0 where wi is below
    the surface by either normal."""
    cos_i = dot(n, wi)
    if cos_i <= 0.0 or dot(ng, wi) <= 0.0:
        return 0.0, 0.0
    wd, wm, wt = lobe_weights(materials, m)
    total = wd + wm + wt
    if wd <= 0.0:
        return 0.0, 0.0
    keep = 1.0 - coat_reflectance(materials, m, max(dot(n, wo), 0.0))
    return wd * keep * INV_PI, (wd / total) * keep * cos_i * INV_PI


@numba.njit(cache=True)
def sample(materials, m, d, n, ng, entering, u_lobe, u_fresnel, u1, u2):
    """Sample wi for incoming direction d: (wi, weight, pdf, delta, eta2).

    weight = f cos / pdf per channel (0 where the sample is absorbed or lands on the wrong
    side of the geometric normal), pdf the solid-angle density (0 for a delta lobe), and
    eta2 the factor (n_t / n_i)^2 by which refraction scales radiance's "eta scale"
    (1 otherwise), which Russian roulette divides out, as pbrt-v4's etaScale.
    """
    zero = (0.0, 0.0, 0.0)
    wd, wm, wt = lobe_weights(materials, m)
    total = wd + wm + wt
    cos_o = -dot(n, d)
    if cos_o < 0.0:
        cos_o = 0.0
    if total <= 0.0:
        return d, zero, 0.0, True, 1.0
    col = load3(materials, m, MAT_COLOR)
    pick = u_lobe * total
    if pick < wd:  # the base: coat reflection or a cosine-distributed Lambertian bounce
        coat = coat_reflectance(materials, m, cos_o)
        if u_fresnel < coat:
            wi = normalize(reflect(d, n, cos_o))
            if dot(ng, wi) <= 0.0:
                return wi, zero, 0.0, True, 1.0
            return wi, (total, total, total), 0.0, True, 1.0
        t, b = frame(n)
        r = math.sqrt(u1)
        phi = 2.0 * math.pi * u2
        z = math.sqrt(max(0.0, 1.0 - u1))
        wi = add(add(scale(t, r * math.cos(phi)), scale(b, r * math.sin(phi))), scale(n, z))
        cos_i = dot(n, wi)
        if cos_i <= 0.0 or dot(ng, wi) <= 0.0:
            return wi, zero, 0.0, False, 1.0
        pdf = (wd / total) * (1.0 - coat) * cos_i * INV_PI
        return wi, scale(col, total), pdf, False, 1.0
    if pick < wd + wm:  # mirror, tinted on metals
        wi = normalize(reflect(d, n, cos_o))
        if dot(ng, wi) <= 0.0:
            return wi, zero, 0.0, True, 1.0
        if materials[m, MAT_METALLIC] > 0.0:
            return wi, scale(col, total), 0.0, True, 1.0
        return wi, (total, total, total), 0.0, True, 1.0
    # smooth dielectric: Fresnel reflection or refraction (radiance scales by eta^2)
    ior = materials[m, MAT_IOR]
    eta = 1.0 / ior if entering else ior
    f, cos_t = fresnel(cos_o, eta)
    if u_fresnel < f:
        wi = normalize(reflect(d, n, cos_o))
        if dot(ng, wi) <= 0.0:
            return wi, zero, 0.0, True, 1.0
        return wi, (total, total, total), 0.0, True, 1.0
    wi = normalize(refract(d, n, eta, cos_o, cos_t))
    if dot(ng, wi) >= 0.0:
        return wi, zero, 0.0, True, 1.0
    k = total * eta * eta
    return wi, scale(col, k), 0.0, True, 1.0 / (eta * eta)


@numba.njit(cache=True, nogil=True)
def sample_batch(a, b, materials, m, d, n, entering, u, wi, weight, pdf, delta):
    """`sample` for rows a..b of d (n, 3) and u (n, 4), one material and normal (shading =
    geometric): the batch form the χ² and energy tests draw from."""
    for i in range(a, b):
        di = load3(d, i, 0)
        w, wgt, p, dl, _ = sample(materials, m, di, n, n, entering, u[i, 0], u[i, 1],
                                  u[i, 2], u[i, 3])
        store3(wi, i, 0, w)
        store3(weight, i, 0, wgt)
        pdf[i] = p
        delta[i] = dl


@numba.njit(cache=True, nogil=True)
def eval_batch(a, b, materials, m, d, n, wi, k, pdf):
    """`eval_base` for rows a..b of the incoming d (n, 3) and outgoing wi (n, 3)."""
    for i in range(a, b):
        di = load3(d, i, 0)
        wo = (-di[0], -di[1], -di[2])
        k[i], pdf[i] = eval_base(materials, m, n, n, wo, load3(wi, i, 0))
