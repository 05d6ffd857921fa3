"""BSDFs of the path integrator: a fray `Material` row read as an energy-conserving mix of
a Lambertian base under an optional dielectric coat (plastic), a conductor (mirror or
metal) and a dielectric (glass), each smooth (delta lobes) or rough (GGX microfacets,
`microfacet_kernels`).

Mapping of the material columns (`engine.layout`), chosen so that the Whitted presets
mean what they look like: the lobe weights are MAT_DIFFUSE (base), MAT_REFLECTION
(conductor) and MAT_TRANSMISSION (dielectric, refraction tinted by MAT_COLOR, index
MAT_IOR); where they sum past 1 they are scaled to sum to 1, so no material creates
energy. The base is Lambertian with albedo MAT_COLOR; on a non-metal, MAT_SPECULAR > 0
puts a coat of index MAT_IOR over it that reflects specular * F(cos_o) and lets the rest
reach the base (a plastic). The conductor's Fresnel is Schlick's from F0 = MAT_COLOR on
metals (MAT_METALLIC), F0 = 1 otherwise. MAT_ROUGHNESS r gives every lobe but the base
the GGX width alpha = r^2; below SMOOTH_ALPHA the lobes are the smooth delta ones. The
Blinn-Phong shininess, ambient and the Whitted light-sample counts mean nothing here.

Directions follow the kernels' convention: `d` is the incoming ray direction (towards
the surface), wo = -d, wi the sampled direction away from it; `n` and `ng` are the
shading and geometric normals turned against d, and `entering` says whether d enters
the object (the dielectric's side). `evaluate` and its pdf cover the non-delta lobes;
`sample` returns delta lobes with pdf 0 and delta = True, and an invalid sample (below
the surface) with zero weight, pdf 0 and delta = False.
"""

import math

import numba

from ..layout import (
    MAT_COLOR,
    MAT_DIFFUSE,
    MAT_IOR,
    MAT_METALLIC,
    MAT_REFLECTION,
    MAT_ROUGHNESS,
    MAT_SPECULAR,
    MAT_TRANSMISSION,
)
from ..vecmath import add, dot, fresnel, load3, normalize, reflect, refract, scale, store3
from .microfacet_kernels import (
    SMOOTH_ALPHA,
    local,
    reflect_eval,
    sample_vndf,
    schlick,
    transmit_eval,
    world,
)

__all__ = ["lobe_weights", "coat_reflectance", "alpha_of", "nondelta", "evaluate", "sample",
           "frame", "eval_batch", "sample_batch"]

INV_PI = 1.0 / math.pi


@numba.njit(cache=True, inline="always")
def lobe_weights(materials, m):
    """(base, conductor, dielectric) weights of material m, scaled down to sum to <= 1."""
    wd = materials[m, MAT_DIFFUSE]
    wm = materials[m, MAT_REFLECTION]
    wt = materials[m, MAT_TRANSMISSION]
    total = wd + wm + wt
    if total > 1.0:
        return wd / total, wm / total, wt / total
    return wd, wm, wt


@numba.njit(cache=True, inline="always")
def alpha_of(materials, m):
    """GGX alpha = roughness^2 of the coat, conductor and dielectric; 0 for smooth."""
    r = materials[m, MAT_ROUGHNESS]
    a = r * r
    return a if a >= SMOOTH_ALPHA else 0.0


@numba.njit(cache=True, inline="always")
def nondelta(materials, m):
    """True where some lobe of material m is not a delta lobe, so that next-event
    estimation can reach it."""
    if materials[m, MAT_DIFFUSE] > 0.0:
        return True
    return alpha_of(materials, m) > 0.0 and (
        materials[m, MAT_REFLECTION] > 0.0 or materials[m, MAT_TRANSMISSION] > 0.0)


@numba.njit(cache=True, inline="always")
def coat_reflectance(materials, m, cos_o):
    """Fraction of light the base's coat reflects at cos_o: specular * Fresnel from air
    into MAT_IOR; 0 for metals and uncoated materials."""
    ks = materials[m, MAT_SPECULAR]
    if ks <= 0.0 or materials[m, MAT_METALLIC] > 0.0:
        return 0.0
    return ks * fresnel(cos_o, 1.0 / materials[m, MAT_IOR])[0]


@numba.njit(cache=True, inline="always")
def _f0(materials, m):
    """The conductor's normal-incidence reflectance: the colour on metals, else white."""
    if materials[m, MAT_METALLIC] > 0.0:
        return load3(materials, m, MAT_COLOR)
    return 1.0, 1.0, 1.0


@numba.njit(cache=True, inline="always")
def _eta(materials, m, entering):
    """n(wo's side) / n(the other side) of the dielectric."""
    ior = materials[m, MAT_IOR]
    return 1.0 / ior if entering else ior


@numba.njit(cache=True, inline="always")
def frame(n):
    """Two unit tangents completing n to an orthonormal basis (Duff et al. 2017)."""
    s = 1.0 if n[2] >= 0.0 else -1.0
    a = -1.0 / (s + n[2])
    b = n[0] * n[1] * a
    return (1.0 + s * n[0] * n[0] * a, s * b, -s * n[0]), (b, s + n[1] * n[1] * a, -n[1])


@numba.njit(cache=True)
def evaluate(materials, m, n, ng, wo, wi, entering):
    """(f, pdf): the BSDF of the non-delta lobes for wo -> wi (rgb, no cosine), and the
    solid-angle density with which `sample` draws wi (lobe choice included). Zero where
    wi is on different sides of the two normals, or where no lobe reaches it."""
    zero = (0.0, 0.0, 0.0)
    wd, wm, wt = lobe_weights(materials, m)
    total = wd + wm + wt
    cos_i = dot(n, wi)
    side = dot(ng, wi)
    cos_o = dot(n, wo)
    if total <= 0.0 or cos_i * side <= 0.0:
        return zero, 0.0
    alpha = alpha_of(materials, m)
    col = load3(materials, m, MAT_COLOR)
    if cos_i > 0.0:  # reflection: base, coat, conductor, the dielectric's reflection
        f = zero
        pdf = 0.0
        coat = coat_reflectance(materials, m, max(cos_o, 0.0))
        if wd > 0.0:
            keep = 1.0 - coat
            f = scale(col, wd * keep * INV_PI)
            pdf = (wd / total) * keep * cos_i * INV_PI
        if alpha <= 0.0 or cos_o <= 0.0 or (coat <= 0.0 and wm <= 0.0 and wt <= 0.0):
            return f, pdf
        t, b = frame(n)
        g, p, ch = reflect_eval(alpha, local(t, b, n, wo), local(t, b, n, wi))
        if g <= 0.0:
            return f, pdf
        if wd > 0.0 and coat > 0.0:
            k = wd * materials[m, MAT_SPECULAR] * fresnel(ch, 1.0 / materials[m, MAT_IOR])[0]
            f = add(f, (k * g, k * g, k * g))
            pdf += (wd / total) * coat * p
        if wm > 0.0:
            f = add(f, scale(schlick(_f0(materials, m), ch), wm * g))
            pdf += (wm / total) * p
        if wt > 0.0:
            fr = fresnel(ch, _eta(materials, m, entering))[0]
            f = add(f, (wt * fr * g, wt * fr * g, wt * fr * g))
            pdf += (wt / total) * fr * p
        return f, pdf
    if alpha <= 0.0 or wt <= 0.0 or cos_o <= 0.0:  # transmission: the rough dielectric
        return zero, 0.0
    t, b = frame(n)
    ft, pt = transmit_eval(alpha, local(t, b, n, wo), local(t, b, n, wi),
                           1.0 / _eta(materials, m, entering))
    return scale(col, wt * ft), (wt / total) * pt


@numba.njit(cache=True, inline="always")
def _mirror(d, n, ng, cos_o, weight):
    """The delta reflection about n with this weight; absorbed below ng."""
    wi = normalize(reflect(d, n, cos_o))
    if dot(ng, wi) <= 0.0:
        return wi, (0.0, 0.0, 0.0), 0.0, True, 1.0
    return wi, weight, 0.0, True, 1.0


@numba.njit(cache=True)
def sample(materials, m, d, n, ng, entering, u_lobe, u_fresnel, u1, u2):
    """Sample wi for incoming direction d: (wi, weight, pdf, delta, eta2).

    weight = f cos / pdf per channel (0 where the sample is absorbed or lands on the wrong
    side of the geometric normal), pdf the solid-angle density (0 for a delta lobe), and
    eta2 the factor (n_t / n_i)^2 by which refraction scales radiance's "eta scale"
    (1 otherwise), which Russian roulette divides out, as pbrt-v4's etaScale. A non-delta
    sample's weight is the whole mix's f cos / pdf (`evaluate` at wi), so MIS sees one
    density however many rough lobes the material has.
    """
    zero = (0.0, 0.0, 0.0)
    wd, wm, wt = lobe_weights(materials, m)
    total = wd + wm + wt
    cos_o = -dot(n, d)
    if cos_o < 0.0:
        cos_o = 0.0
    if total <= 0.0:
        return d, zero, 0.0, True, 1.0
    alpha = alpha_of(materials, m)
    white = (total, total, total)
    wo = (-d[0], -d[1], -d[2])
    t, b = frame(n)
    lo = local(t, b, n, wo)
    up = True  # the side the non-delta sample leaves by
    pick = u_lobe * total
    if pick < wd:  # the base: coat reflection or a cosine-distributed Lambertian bounce
        if u_fresnel < coat_reflectance(materials, m, cos_o):
            if alpha <= 0.0:
                return _mirror(d, n, ng, cos_o, white)
            wl = _reflect_about(lo, sample_vndf(alpha, lo, u1, u2))
        else:
            r = math.sqrt(u1)
            phi = 2.0 * math.pi * u2
            wl = (r * math.cos(phi), r * math.sin(phi), math.sqrt(max(0.0, 1.0 - u1)))
    elif pick < wd + wm:  # conductor: Schlick's Fresnel from F0
        if alpha <= 0.0:
            f = schlick(_f0(materials, m), cos_o)
            return _mirror(d, n, ng, cos_o, scale(f, total))
        wl = _reflect_about(lo, sample_vndf(alpha, lo, u1, u2))
    else:  # dielectric: Fresnel reflection or refraction (radiance scales by eta^2)
        eta = _eta(materials, m, entering)
        if alpha <= 0.0:
            f, cos_t = fresnel(cos_o, eta)
            if u_fresnel < f:
                return _mirror(d, n, ng, cos_o, white)
            wi = normalize(refract(d, n, eta, cos_o, cos_t))
            if dot(ng, wi) >= 0.0:
                return wi, zero, 0.0, True, 1.0
            k = total * eta * eta
            return wi, scale(load3(materials, m, MAT_COLOR), k), 0.0, True, 1.0 / (eta * eta)
        h = sample_vndf(alpha, lo, u1, u2)
        ch = dot(lo, h)
        f, cos_t = fresnel(ch, eta)
        up = u_fresnel < f
        if up:
            wl = _reflect_about(lo, h)
        else:
            wl = normalize(refract((-lo[0], -lo[1], -lo[2]), h, eta, ch, cos_t))
    wi = world(t, b, n, wl)
    if lo[2] <= 0.0 or (wl[2] > 0.0) != up:  # not a reflection / refraction after all
        return wi, zero, 0.0, False, 1.0
    f, pdf = evaluate(materials, m, n, ng, wo, wi, entering)
    if not pdf > 0.0:
        return wi, zero, 0.0, False, 1.0
    cos_i = dot(n, wi)
    if cos_i < 0.0:
        eta = _eta(materials, m, entering)
        return wi, scale(f, -cos_i / pdf), pdf, False, 1.0 / (eta * eta)
    return wi, scale(f, cos_i / pdf), pdf, False, 1.0


@numba.njit(cache=True, inline="always")
def _reflect_about(w, h):
    """w mirrored about the unit normal h: 2 (w.h) h - w."""
    k = 2.0 * dot(w, h)
    return k * h[0] - w[0], k * h[1] - w[1], k * h[2] - w[2]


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
def eval_batch(a, b, materials, m, d, n, entering, wi, f, pdf):
    """`evaluate` for rows a..b of the incoming d (n, 3) and outgoing wi (n, 3)."""
    for i in range(a, b):
        di = load3(d, i, 0)
        wo = (-di[0], -di[1], -di[2])
        fi, pdf[i] = evaluate(materials, m, n, n, wo, load3(wi, i, 0), entering)
        store3(f, i, 0, fi)
