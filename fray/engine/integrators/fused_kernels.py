"""numba kernel of the path integrator's fused route (`fused.py`): whole paths, one
sample at a time, every bounce, light hit, next-event estimation with its shadow ray,
MIS and Russian roulette inside one nogil kernel over samples a..b.

It runs the very per-ray bodies the wavefront kernels of `path_kernels` run
(`nearest_light`, `emission`, `environment`, `first_aov`, `direct`, `scatter_one`), in
the same order per sample and on the same sampler dimensions, so it adds the same terms
to a sample's radiance in the same order; only the tracing differs: exact shapes and
triangles (`quadric_layout.TRIANGLE`) in one numba BVH (`bvh_kernels.trace`), with a
quadric hit's data computed as `tracer_kernels.merge_quadrics_kernel` does. Each sample
is one path on its own: the image is the same for any chunking or thread count.
"""

import numba
import numpy as np

from ..bvh_kernels import trace_ray
from ..kernels import sky
from ..quadric_kernels import prim_normal, triangle_uv
from ..quadric_layout import KIND, TRIANGLE
from ..vecmath import load3, normalize_or, store3
from .bsdf_kernels import nondelta
from .path_kernels import (
    direct,
    emission,
    environment,
    first_aov,
    light_aov,
    nearest_light,
    scatter_one,
)

__all__ = ["closest", "path_kernel"]


@numba.njit(cache=True, inline="always")
def closest(o, d, nodes, prims, inv, n_bvh, obj_of, tri_of, vertex_normals, stack_node,
            stack_t, offset_scale, scale, no):
    """(t, object, position, shading normal, geometric normal, spawn offset) of ray
    o + t d's closest hit; (inf, -1, ...) for a miss. A quadric's position is o + t d,
    its normals the exact one and its offset offset_scale (max |p| + scale), as
    `tracer.closest_hit` gives them; a triangle's shading normal interpolates its vertex
    normals (`tri_of[i]`: its row of `vertex_normals`, v0 v1 v2), falling back to the
    face where they cancel, as `embree_kernels.surface_kernel` does. `no` is False (the
    any_hit flag of `bvh_kernels.trace_ray`, a runtime value: see `path_kernel`)."""
    t, i, part = trace_ray(o[0], o[1], o[2], d[0], d[1], d[2], np.inf, nodes, prims, inv,
                           n_bvh, stack_node, stack_t, no)
    zero = (0.0, 0.0, 0.0)
    if i < 0:
        return np.inf, np.int32(-1), zero, zero, zero, 0.0  # int32: the driver's ids
    ng = prim_normal(prims, inv, i, part, o[0], o[1], o[2], d[0], d[1], d[2], t)
    p = (o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2])
    m = 0.0
    for c in range(3):
        m = max(m, abs(p[c]))
    ns = ng
    if int(prims[i, KIND]) == TRIANGLE:
        u, v = triangle_uv(prims, i, o[0], o[1], o[2], d[0], d[1], d[2])
        w = 1.0 - u - v
        k = tri_of[i]
        sn = (w * vertex_normals[k, 0] + u * vertex_normals[k, 3] + v * vertex_normals[k, 6],
              w * vertex_normals[k, 1] + u * vertex_normals[k, 4] + v * vertex_normals[k, 7],
              w * vertex_normals[k, 2] + u * vertex_normals[k, 5] + v * vertex_normals[k, 8])
        ns = normalize_or(sn, ng, 1e-12)
    return t, obj_of[i], p, ns, ng, offset_scale * (m + scale)


@numba.njit(cache=True, nogil=True, _nrt=False)
def path_kernel(a, b, origins, dirs, camera, f_t, f_obj, f_pos, f_normal, f_geo, f_offset, nodes,
                prims, inv, n_bvh, obj_of, tri_of, vertex_normals, stack_node, stack_t,
                offset_scale, scale, materials, lights, area_lights, emitter_of, tris, env,
                env_light, cdf, pick, nee, horizon, zenith, pixels, spp, seed, sampler,
                max_depth, roulette_depth, radiance, albedo, normal_out):
    """Radiance of samples a..b, whose camera rays (origins, dirs) have the closest hits
    f_* (t, object, position, shading and geometric normal, offset): the driver's, or
    with `camera` traced here and written there; into radiance[i]; the albedo and
    normal of each path's first non-delta vertex, or of the area light it ends on before one
    (`light_aov`), into albedo / normal_out (left as they are where it has neither).
    Without `nee` (no light emits) there is no next-event estimation; without a map
    (env_light < 0) a ray that leaves the scene sees the sky (horizon, zenith). Stacks
    as `bvh_kernels.closest_kernel`'s: the caller's, one pair per call. No reference
    counting (`_nrt=False`): it allocates nothing, see `path_kernels`."""
    # trace_ray's any_hit flags as runtime bools, not literals (a literal argument makes a
    # nested call compile a specialization of its own): one compiled traversal for both
    yes = b > a
    no = not yes
    for i in range(a, b):
        pixel = pixels[i // spp]
        smp = i % spp
        o = load3(origins, i, 0)
        d = load3(dirs, i, 0)
        if camera:
            t, m, p, ns, ng, off = closest(o, d, nodes, prims, inv, n_bvh, obj_of, tri_of,
                                           vertex_normals, stack_node, stack_t, offset_scale,
                                           scale, no)
            f_t[i], f_obj[i], f_offset[i] = t, m, off
            store3(f_pos, i, 0, p)
            store3(f_normal, i, 0, ns)
            store3(f_geo, i, 0, ng)
        else:
            t, m, p = f_t[i], f_obj[i], load3(f_pos, i, 0)
            ns, ng, off = load3(f_normal, i, 0), load3(f_geo, i, 0), f_offset[i]
        beta = (1.0, 1.0, 1.0)
        eta = 1.0
        prev_pdf = 0.0
        prev_delta = True  # the camera: emission seen from it is unweighted
        found = False
        r0 = r1 = r2 = 0.0
        for depth in range(max_depth + 1):
            if depth > 0:
                t, m, p, ns, ng, off = closest(o, d, nodes, prims, inv, n_bvh, obj_of, tri_of,
                                               vertex_normals, stack_node, stack_t,
                                               offset_scale, scale, no)
            li, light_t = nearest_light(area_lights, o, d, t)
            le, w, emits = emission(li, light_t, m, t, o, d, ng, lights, tris, pick,
                                    emitter_of, materials, prev_pdf, prev_delta)
            if emits:
                r0 += beta[0] * le[0] * w
                r1 += beta[1] * le[1] * w
                r2 += beta[2] * le[2] * w
            if li >= 0:
                if not found:  # a light seen from the camera or through delta lobes
                    alb, n = light_aov(lights, li, o, d, light_t, beta)
                    for c in range(3):
                        albedo[i, c] = alb[c]
                        normal_out[i, c] = n[c]
                break
            if m < 0:
                if env_light >= 0:
                    le_env, w_env = environment(env, env_light, pick, d, prev_pdf, prev_delta)
                    r0 += beta[0] * le_env[0] * w_env
                    r1 += beta[1] * le_env[1] * w_env
                    r2 += beta[2] * le_env[2] * w_env
                else:
                    le_sky = sky(d, horizon, zenith)
                    r0 += beta[0] * le_sky[0]
                    r1 += beta[1] * le_sky[1]
                    r2 += beta[2] * le_sky[2]
                break
            if not found and nondelta(materials, m):
                found = True
                alb, n = first_aov(materials, m, ns, d, beta)
                for c in range(3):
                    albedo[i, c] = alb[c]
                    normal_out[i, c] = n[c]
            if depth == max_depth:
                break
            if nee:
                so, sd, st, rgb, target = direct(m, p, ns, ng, d, off, materials, lights,
                                                 tris, env, cdf, pick, pixel, smp, seed,
                                                 sampler, depth, beta)
                if st > 0.0:  # unblocked, or (a proxy light) first on its emitter
                    _, k, _ = trace_ray(so[0], so[1], so[2], sd[0], sd[1], sd[2], st, nodes,
                                        prims, inv, n_bvh, stack_node, stack_t,
                                        yes if target < 0 else no)
                    if (k < 0) if target < 0 else (k >= 0 and obj_of[k] == target):
                        r0 += rgb[0]
                        r1 += rgb[1]
                        r2 += rgb[2]
            o, d, beta, eta, prev_pdf, prev_delta, live = scatter_one(
                m, p, ns, ng, d, off, materials, beta, eta, pixel, smp, seed, sampler, depth,
                roulette_depth)
            if not live:
                break
        radiance[i, 0] = r0
        radiance[i, 1] = r1
        radiance[i, 2] = r2
