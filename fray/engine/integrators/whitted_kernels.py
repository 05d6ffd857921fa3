"""numba kernels of the Whitted integrator: light sampling, mirror and refracted rays,
and the sum of a hit's colour.

Like the engine's kernels (`engine.kernels`), each is a pure nogil function of its
arrays over the items a..b, run chunk by chunk on the accelerator's threads, and draws
random numbers only from `rng.uniform`, keyed by image pixel, sample and dimension.
"""

import math

import numba
import numpy as np

from ..kernels import leave_side, shading_frame, spawn_origin
from ..layout import (
    DIM_INTEGRATOR,
    DIM_STRIDE,
    LIGHT_DIRECTIONAL,
    LIGHT_EDGE1,
    LIGHT_EDGE2,
    LIGHT_KIND,
    LIGHT_POINT,
    LIGHT_POS,
    LIGHT_RADIUS,
    LIGHT_RGB,
    LIGHT_SAMPLES,
    LIGHT_SPHERE,
    LIGHT_SPOT,
    MAT_AMBIENT,
    MAT_COLOR,
    MAT_DIFFUSE,
    MAT_EMISSION,
    MAT_IOR,
    MAT_METALLIC,
    MAT_REFLECTION,
    MAT_SHININESS,
    MAT_SPECULAR,
    MAT_TRANSMISSION,
)
from ..light_kernels import spot_profile
from ..rng import uniform
from ..vecmath import (
    add,
    cross,
    div,
    dot,
    fresnel,
    length,
    load3,
    neg,
    normalize,
    reflect,
    refract,
    scale,
    store3,
    sub,
)

__all__ = ["light_samples", "scatter", "add_hit_radiance"]

DIM_LIGHT = DIM_INTEGRATOR  # light sample k of a bounce draws DIM_LIGHT + 2k, + 2k + 1


@numba.njit(cache=True, inline="always")
def _light_uniforms(seed, pixel, sample, bounce, k):
    """The two random numbers of light sample k; drawn only by area lights (point and
    directional lights use none, and hashing costs as much as the rest of their work)."""
    dim = bounce * DIM_STRIDE + DIM_LIGHT + 2 * k
    return uniform(seed, pixel, sample, dim), uniform(seed, pixel, sample, dim + 1)


@numba.njit(cache=True, inline="always")
def _sphere_point(lights, li, p, s, ns, u1, u2):
    """Light sample s of ns on the disc of sphere light li that faces point p, stratified
    in rings by the sample index."""
    centre = load3(lights, li, LIGHT_POS)
    c = normalize(sub(centre, p))
    # an orthonormal pair perpendicular to the centre direction
    if abs(c[0]) > 0.9:
        axis = (0.0, 1.0, 0.0)
    else:
        axis = (1.0, 0.0, 0.0)
    t = normalize(cross(c, axis))
    b = cross(c, t)
    rr = lights[li, LIGHT_RADIUS] * math.sqrt((s + u1) / ns)
    ph = 2.0 * math.pi * u2
    return add(centre, scale(add(scale(t, math.cos(ph)), scale(b, math.sin(ph))), rr))


@numba.njit(cache=True, inline="always")
def _rect_point(lights, li, s, ns, u1, u2):
    """Light sample s of ns on rect light li, stratified along a sqrt(ns) grid."""
    g = int(math.sqrt(ns))
    if g * g < ns:
        g += 1
    a = ((s % g) + u1) / g
    b = ((s // g) + u2) / g
    if b > 1.0:
        b = u2
    return add(add(load3(lights, li, LIGHT_POS), scale(load3(lights, li, LIGHT_EDGE1), a)),
               scale(load3(lights, li, LIGHT_EDGE2), b))


@numba.njit(cache=True, nogil=True)
def light_samples(a, b, idx, mrow, pos, lift, normal, geo_normal, dirs, materials, offset,
                  sample_id, pixels, spp, lights, total, seed, bounce, s_orig, s_dir, s_tmax,
                  s_rgb):
    """For each hit ray idx[i], i in a..b, and each light sample: a shadow ray and its
    unshadowed contribution, written at i * total + sample.

    Reads the hit's data straight from the batch's ray arrays and its material row from
    `materials[mrow[r]]` (the object's row, or the hit's own row where the material is
    textured: `texturing.hit_materials`), so no per-hit copies are made. Lambert +
    Blinn-Phong, lights as in `build._light_row`; a contribution with no positive
    channel (light behind the surface) comes with tmax = 0 so it is never traced.
    Directions, distances and falloff are measured from the hit point itself; the shadow
    ray starts from its `lift` (when the viewer is on the normal's side, where the lifted
    surface is), `offset` off along the geometric normal to the light's side
    (`kernels.spawn_origin`), and aims at the light sample from there.
    The random numbers depend on the image pixel (`pixels[sample_id // spp]`), the
    sample and the light sample alone, never on the band or batch layout.
    """
    for i in range(a, b):
        r = idx[i]
        m = mrow[r]
        v = load3(dirs, r, 0)
        if spp == 1:  # integer divisions cost more than the rest of a point light's work
            pixel = pixels[sample_id[r]]
            sample = 0
        else:
            pixel = pixels[sample_id[r] // spp]
            sample = sample_id[r] % spp
        ng = load3(geo_normal, r, 0)
        n, _, outside = shading_frame(load3(normal, r, 0), ng, v)
        kd = materials[m, MAT_DIFFUSE]
        ks = materials[m, MAT_SPECULAR]
        shin = materials[m, MAT_SHININESS]
        p = load3(pos, r, 0)
        base = load3(lift, r, 0) if outside else p
        k = i * total
        for li in range(lights.shape[0]):
            kind = int(lights[li, LIGHT_KIND])
            ns = int(lights[li, LIGHT_SAMPLES])
            for s in range(ns):
                if kind == LIGHT_DIRECTIONAL:  # travels along its direction
                    w = neg(load3(lights, li, LIGHT_POS))
                    lp = p  # unused: no end point
                    dist = np.inf
                    falloff = 1.0
                else:
                    if kind == LIGHT_POINT or kind == LIGHT_SPOT:
                        lp = load3(lights, li, LIGHT_POS)
                    elif kind == LIGHT_SPHERE:
                        u1, u2 = _light_uniforms(seed, pixel, sample, bounce, k - i * total)
                        lp = _sphere_point(lights, li, p, s, ns, u1, u2)
                    else:
                        u1, u2 = _light_uniforms(seed, pixel, sample, bounce, k - i * total)
                        lp = _rect_point(lights, li, s, ns, u1, u2)
                    w = sub(lp, p)
                    d2 = dot(w, w)
                    dist = math.sqrt(d2)
                    w = div(w, dist)
                    falloff = 1.0 / d2
                    if kind == LIGHT_SPOT:  # a point light limited to its cone
                        falloff *= spot_profile(lights, li, w)
                cos_l = dot(n, w)
                o = spawn_origin(base, ng, offset[r], w)
                store3(s_orig, k, 0, o)
                if cos_l <= 0.0:
                    store3(s_dir, k, 0, w)
                    s_tmax[k] = 0.0
                    store3(s_rgb, k, 0, (0.0, 0.0, 0.0))
                else:
                    if dist < np.inf:  # from the spawned origin, stop short of the light
                        wo = sub(lp, o)
                        do = length(wo)
                        store3(s_dir, k, 0, div(wo, do))
                        s_tmax[k] = max(do - offset[r], 0.0)
                    else:
                        store3(s_dir, k, 0, w)
                        s_tmax[k] = dist
                    h = sub(w, v)
                    hl = length(h)
                    spec = 0.0
                    if ks > 0.0 and hl > 0.0:
                        nh = dot(n, h) / hl
                        if nh > 0.0:
                            spec = ks * nh**shin
                    e = falloff * cos_l / ns
                    for c in range(3):
                        s_rgb[k, c] = lights[li, LIGHT_RGB + c] * e \
                            * (kd * materials[m, MAT_COLOR + c] + spec)
                    if not (s_rgb[k, 0] > 0.0 or s_rgb[k, 1] > 0.0 or s_rgb[k, 2] > 0.0):
                        s_tmax[k] = 0.0  # nothing to carry: not worth a shadow ray
                k += 1


@numba.njit(cache=True, nogil=True)
def scatter(a, b, idx, mrow, pos, normal, geo_normal, dirs, materials, weight, offset,
            r_orig, r_dir, r_w, t_orig, t_dir, t_w):
    """Mirror and refracted rays of each hit ray idx[i], i in a..b, with their throughput
    weights, written at i; the hit's data is read in place, its material from
    `materials[mrow[q]]` (see `light_samples`).

    Directions come from the shading normal, then are bent back to their side of the
    geometric surface (reflected: the side the ray came from; refracted: the other) when
    the shading normal sends them below it (`kernels.leave_side`); origins follow the
    spawn rule (`kernels.spawn_origin`)."""
    for i in range(a, b):
        q = idx[i]
        m = mrow[q]
        d = load3(dirs, q, 0)
        ng = load3(geo_normal, q, 0)
        n, gf, _ = shading_frame(load3(normal, q, 0), ng, d)
        entering = dot(load3(geo_normal, q, 0), d) < 0.0
        refl = materials[m, MAT_REFLECTION]
        metallic = materials[m, MAT_METALLIC]
        trans = materials[m, MAT_TRANSMISSION]
        ior = materials[m, MAT_IOR]
        cos_i = -dot(n, d)
        if cos_i < 0.0:
            cos_i = 0.0
        wr = 0.0
        wt = 0.0
        cos_t = 0.0
        eta = 1.0 / ior if entering else ior
        if trans > 0.0:
            f, cos_t = fresnel(cos_i, eta)
            wr = trans * f
            wt = trans * (1.0 - f)
        for c in range(3):
            tint = materials[m, MAT_COLOR + c] if metallic > 0.0 else 1.0
            r_w[i, c] = weight[q, c] * (refl * tint + wr)
            t_w[i, c] = weight[q, c] * wt * materials[m, MAT_COLOR + c]
        p = load3(pos, q, 0)
        rd = leave_side(normalize(reflect(d, n, cos_i)), gf)
        store3(r_dir, i, 0, rd)
        store3(r_orig, i, 0, spawn_origin(p, ng, offset[q], rd))
        td = leave_side(normalize(refract(d, n, eta, cos_i, cos_t)), neg(gf)) if wt > 0.0 \
            else d
        store3(t_dir, i, 0, td)
        store3(t_orig, i, 0, spawn_origin(p, ng, offset[q], td))


@numba.njit(cache=True, nogil=True)
def add_hit_radiance(a, b, radiance, sample_id, weight, idx, mrow, materials, ambient, s_rgb,
                     vis, total):
    """radiance[sample_id] += weight * colour of each hit ray idx[i], i in a..b.

    colour = emission + ambient * rgb * diffuse * ambient-coefficient, plus the sum over
    its `total` light samples (rows i * total ...) of s_rgb * vis; the material is
    `materials[mrow[r]]` (see `light_samples`). In ray order, like `engine.kernels.add_sky`.
    """
    for i in range(a, b):
        r = idx[i]
        m = mrow[r]
        s = sample_id[r]
        k = i * total
        for c in range(3):
            col = materials[m, MAT_EMISSION + c] + ambient[c] * materials[m, MAT_COLOR + c] \
                * materials[m, MAT_DIFFUSE] * materials[m, MAT_AMBIENT]
            if total > 0:
                lsum = s_rgb[k, c] * vis[k, c]
                for j in range(1, total):
                    lsum += s_rgb[k + j, c] * vis[k + j, c]
                col = col + lsum
            radiance[s, c] += weight[r, c] * col
