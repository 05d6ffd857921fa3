"""numba kernels of the Whitted integrator: camera rays, light sampling, new rays, sums.

Each kernel is a pure function of its arrays over the rays a..b it is given, compiled
nogil: the renderer runs it chunk by chunk on the accelerator's threads, the ones that
run Embree, rather than on numba's OpenMP threads, so that two thread pools do not take
turns on the same cores (and OpenMP workers, which spin-wait after each parallel loop
unless OMP_WAIT_POLICY is passive, cannot slow the Embree calls that follow). Random
numbers come from `rng.uniform(seed, pixel, sample, dim)`, so the image does not depend
on the thread count or on how the rays are chunked.
"""

import math

import numba
import numpy as np

from .rng import uniform

__all__ = ["camera_rays", "light_samples", "scatter", "add_sky", "add_hit_radiance",
           "first_hit_aovs"]

# random-number dimensions, per bounce (DIM_STRIDE apart)
DIM_PIXEL = 0
DIM_LIGHT = 2
DIM_STRIDE = 4096


@numba.njit(cache=True, nogil=True)
def camera_rays(a, b, right, up, fwd, tan_half, width, height, pixels, spp, seed, dirs):
    """Unit directions of samples a..b: through pixels (row-major index), `spp` jittered
    samples each (none at spp=1). All start at the eye, which the caller broadcasts
    rather than storing n copies."""
    aspect = width / height
    for i in range(a, b):
        if spp == 1:  # integer divisions are most of this kernel's time: skip what we can
            p = pixels[i]
            s = 0
        else:
            p = pixels[i // spp]
            s = i % spp
        py = p // width
        px = p - py * width
        if spp == 1:
            jx = 0.5
            jy = 0.5
        else:
            jx = uniform(seed, p, s, DIM_PIXEL)
            jy = uniform(seed, p, s, DIM_PIXEL + 1)
        sx = (2.0 * (px + jx) / width - 1.0) * tan_half * aspect
        sy = (1.0 - 2.0 * (py + jy) / height) * tan_half
        dx = fwd[0] + sx * right[0] + sy * up[0]
        dy = fwd[1] + sx * right[1] + sy * up[1]
        dz = fwd[2] + sx * right[2] + sy * up[2]
        inv = 1.0 / math.sqrt(dx * dx + dy * dy + dz * dz)
        dirs[i, 0] = dx * inv
        dirs[i, 1] = dy * inv
        dirs[i, 2] = dz * inv


@numba.njit(cache=True, inline="always")
def _facing(nx, ny, nz, dx, dy, dz):
    if nx * dx + ny * dy + nz * dz > 0.0:
        return -nx, -ny, -nz
    return nx, ny, nz


@numba.njit(cache=True, inline="always")
def _light_uniforms(seed, pixel, sample, bounce, k):
    """The two random numbers of light sample k; drawn only by area lights (point and
    directional lights use none, and hashing costs as much as the rest of their work)."""
    dim = bounce * DIM_STRIDE + DIM_LIGHT + 2 * k
    return uniform(seed, pixel, sample, dim), uniform(seed, pixel, sample, dim + 1)


@numba.njit(cache=True, nogil=True)
def light_samples(a, b, idx, obj, pos, normal, dirs, materials, offset, sample_id, pixels, spp,
                  lights, total, seed, bounce, s_orig, s_dir, s_tmax, s_rgb):
    """For each hit ray idx[i], i in a..b, and each light sample: a shadow ray and its
    unshadowed contribution, written at i * total + sample.

    Reads the hit's data straight from the batch's ray arrays and its material row from
    `materials[obj]`, so no per-hit copies are made. Lambert + Blinn-Phong, lights as in
    `build._light_row`; a contribution with no positive channel (light behind the
    surface) comes with tmax = 0 so it is never traced. Directions, distances and falloff
    are measured from the hit point itself; only the shadow ray starts `offset` off it.
    The random numbers depend on the image pixel (`pixels[sample_id // spp]`), the
    sample and the light sample alone, never on the band or batch layout.
    materials columns: r g b diffuse specular shininess reflection metallic ...
    """
    for i in range(a, b):
        r = idx[i]
        m = obj[r]
        vx = dirs[r, 0]
        vy = dirs[r, 1]
        vz = dirs[r, 2]
        pixel = pixels[sample_id[r] // spp]
        sample = sample_id[r] % spp
        nx, ny, nz = _facing(normal[r, 0], normal[r, 1], normal[r, 2], vx, vy, vz)
        kd = materials[m, 3]
        ks = materials[m, 4]
        shin = materials[m, 5]
        px = pos[r, 0]
        py = pos[r, 1]
        pz = pos[r, 2]
        ox = px + nx * offset[r]
        oy = py + ny * offset[r]
        oz = pz + nz * offset[r]
        k = i * total
        for li in range(lights.shape[0]):
            kind = int(lights[li, 0])
            ns = int(lights[li, 15])
            for s in range(ns):
                if kind == 1:  # directional: travels along (lx, ly, lz)
                    wx = -lights[li, 1]
                    wy = -lights[li, 2]
                    wz = -lights[li, 3]
                    dist = np.inf
                    falloff = 1.0
                else:
                    if kind == 0:
                        lx = lights[li, 1]
                        ly = lights[li, 2]
                        lz = lights[li, 3]
                    elif kind == 2:  # sphere: a point on the disc facing the shading point
                        u1, u2 = _light_uniforms(seed, pixel, sample, bounce, k - i * total)
                        cx = lights[li, 1] - px
                        cy = lights[li, 2] - py
                        cz = lights[li, 3] - pz
                        cl = math.sqrt(cx * cx + cy * cy + cz * cz)
                        cx /= cl
                        cy /= cl
                        cz /= cl
                        # an orthonormal pair perpendicular to the centre direction
                        if abs(cx) > 0.9:
                            ax, ay, az = 0.0, 1.0, 0.0
                        else:
                            ax, ay, az = 1.0, 0.0, 0.0
                        tx = cy * az - cz * ay
                        ty = cz * ax - cx * az
                        tz = cx * ay - cy * ax
                        tl = math.sqrt(tx * tx + ty * ty + tz * tz)
                        tx /= tl
                        ty /= tl
                        tz /= tl
                        bx = cy * tz - cz * ty
                        by = cz * tx - cx * tz
                        bz = cx * ty - cy * tx
                        # stratified over the disc: ring and sector from the sample index
                        su = (s + u1) / ns
                        rr = lights[li, 13] * math.sqrt(su)
                        ph = 2.0 * math.pi * u2
                        lx = lights[li, 1] + rr * (math.cos(ph) * tx + math.sin(ph) * bx)
                        ly = lights[li, 2] + rr * (math.cos(ph) * ty + math.sin(ph) * by)
                        lz = lights[li, 3] + rr * (math.cos(ph) * tz + math.sin(ph) * bz)
                    else:  # rectangle, stratified along a sqrt(ns) grid
                        u1, u2 = _light_uniforms(seed, pixel, sample, bounce, k - i * total)
                        g = int(math.sqrt(ns))
                        if g * g < ns:
                            g += 1
                        a = ((s % g) + u1) / g
                        b = ((s // g) + u2) / g
                        if b > 1.0:
                            b = u2
                        lx = lights[li, 1] + a * lights[li, 4] + b * lights[li, 7]
                        ly = lights[li, 2] + a * lights[li, 5] + b * lights[li, 8]
                        lz = lights[li, 3] + a * lights[li, 6] + b * lights[li, 9]
                    wx = lx - px
                    wy = ly - py
                    wz = lz - pz
                    d2 = wx * wx + wy * wy + wz * wz
                    dist = math.sqrt(d2)
                    wx /= dist
                    wy /= dist
                    wz /= dist
                    falloff = 1.0 / d2
                cos_l = nx * wx + ny * wy + nz * wz
                s_orig[k, 0] = ox
                s_orig[k, 1] = oy
                s_orig[k, 2] = oz
                s_dir[k, 0] = wx
                s_dir[k, 1] = wy
                s_dir[k, 2] = wz
                if cos_l <= 0.0:
                    s_tmax[k] = 0.0
                    s_rgb[k, 0] = 0.0
                    s_rgb[k, 1] = 0.0
                    s_rgb[k, 2] = 0.0
                else:
                    # from the offset origin, stop just short of the light
                    s_tmax[k] = max(dist - offset[r], 0.0) if dist < np.inf else dist
                    hx = wx - vx
                    hy = wy - vy
                    hz = wz - vz
                    hl = math.sqrt(hx * hx + hy * hy + hz * hz)
                    spec = 0.0
                    if ks > 0.0 and hl > 0.0:
                        nh = (nx * hx + ny * hy + nz * hz) / hl
                        if nh > 0.0:
                            spec = ks * nh**shin
                    e = falloff * cos_l / ns
                    for c in range(3):
                        s_rgb[k, c] = lights[li, 10 + c] * e * (kd * materials[m, c] + spec)
                    if not (s_rgb[k, 0] > 0.0 or s_rgb[k, 1] > 0.0 or s_rgb[k, 2] > 0.0):
                        s_tmax[k] = 0.0  # nothing to carry: not worth a shadow ray
                k += 1


@numba.njit(cache=True, inline="always")
def _fresnel(cos_i, eta):
    """Unpolarised Fresnel reflectance; eta = n_incident / n_transmitted; 1 on TIR."""
    sin2_t = eta * eta * (1.0 - cos_i * cos_i)
    if sin2_t >= 1.0:
        return 1.0, 0.0
    cos_t = math.sqrt(1.0 - sin2_t)
    rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t)
    return 0.5 * (rs * rs + rp * rp), cos_t


@numba.njit(cache=True, nogil=True)
def scatter(a, b, idx, obj, pos, normal, geo_normal, dirs, materials, weight, offset,
            r_orig, r_dir, r_w, t_orig, t_dir, t_w):
    """Mirror and refracted rays of each hit ray idx[i], i in a..b, with their throughput
    weights, written at i; the hit's data is read in place, its material from
    `materials[obj]`."""
    for i in range(a, b):
        q = idx[i]
        m = obj[q]
        dx = dirs[q, 0]
        dy = dirs[q, 1]
        dz = dirs[q, 2]
        nx, ny, nz = _facing(normal[q, 0], normal[q, 1], normal[q, 2], dx, dy, dz)
        entering = (geo_normal[q, 0] * dx + geo_normal[q, 1] * dy + geo_normal[q, 2] * dz) < 0.0
        refl = materials[m, 6]
        metallic = materials[m, 7]
        trans = materials[m, 8]
        ior = materials[m, 9]
        cos_i = -(nx * dx + ny * dy + nz * dz)
        if cos_i < 0.0:
            cos_i = 0.0
        wr = 0.0
        wt = 0.0
        cos_t = 0.0
        eta = 1.0 / ior if entering else ior
        if trans > 0.0:
            f, cos_t = _fresnel(cos_i, eta)
            wr = trans * f
            wt = trans * (1.0 - f)
        for c in range(3):
            tint = materials[m, c] if metallic > 0.0 else 1.0
            r_w[i, c] = weight[q, c] * (refl * tint + wr)
            t_w[i, c] = weight[q, c] * wt * materials[m, c]
        rx = dx + 2.0 * cos_i * nx
        ry = dy + 2.0 * cos_i * ny
        rz = dz + 2.0 * cos_i * nz
        rl = math.sqrt(rx * rx + ry * ry + rz * rz)
        r_dir[i, 0] = rx / rl
        r_dir[i, 1] = ry / rl
        r_dir[i, 2] = rz / rl
        r_orig[i, 0] = pos[q, 0] + nx * offset[q]
        r_orig[i, 1] = pos[q, 1] + ny * offset[q]
        r_orig[i, 2] = pos[q, 2] + nz * offset[q]
        if wt > 0.0:
            k = eta * cos_i - cos_t
            tx = eta * dx + k * nx
            ty = eta * dy + k * ny
            tz = eta * dz + k * nz
            tl = math.sqrt(tx * tx + ty * ty + tz * tz)
            t_dir[i, 0] = tx / tl
            t_dir[i, 1] = ty / tl
            t_dir[i, 2] = tz / tl
        else:
            t_dir[i, 0] = dx
            t_dir[i, 1] = dy
            t_dir[i, 2] = dz
        t_orig[i, 0] = pos[q, 0] - nx * offset[q]
        t_orig[i, 1] = pos[q, 1] - ny * offset[q]
        t_orig[i, 2] = pos[q, 2] - nz * offset[q]


@numba.njit(cache=True, nogil=True)
def add_sky(a, b, radiance, sample_id, weight, dirs, obj, horizon, zenith):
    """radiance[sample_id] += weight * sky(dir) for the rays in a..b that missed (obj < 0).

    The sky blends horizon to zenith by the direction's clipped y. Rays are taken in
    order, so where several rays add to one sample (later bounces), one call over all
    of them sums like np.add.at; chunks may run in parallel only where each sample has
    one ray (the first bounce).
    """
    for i in range(a, b):
        if obj[i] < 0:
            t = dirs[i, 1]
            if t < 0.0:  # np.clip(y, 0, 1), NaN stays NaN
                t = 0.0
            elif t > 1.0:
                t = 1.0
            s = sample_id[i]
            for c in range(3):
                radiance[s, c] += weight[i, c] * ((1 - t) * horizon[c] + t * zenith[c])


@numba.njit(cache=True, nogil=True)
def add_hit_radiance(a, b, radiance, sample_id, weight, idx, obj, materials, ambient, s_rgb,
                     vis, total):
    """radiance[sample_id] += weight * colour of each hit ray idx[i], i in a..b.

    colour = emission + ambient * rgb * diffuse * ambient-coefficient, plus the sum over
    its `total` light samples (rows i * total ...) of s_rgb * vis. In ray order, like
    `add_sky`.
    """
    for i in range(a, b):
        r = idx[i]
        m = obj[r]
        s = sample_id[r]
        k = i * total
        for c in range(3):
            col = materials[m, 11 + c] + ambient[c] * materials[m, c] * materials[m, 3] \
                * materials[m, 10]
            if total > 0:
                lsum = s_rgb[k, c] * vis[k, c]
                for j in range(1, total):
                    lsum += s_rgb[k + j, c] * vis[k + j, c]
                col = col + lsum
            radiance[s, c] += weight[r, c] * col


@numba.njit(cache=True, nogil=True)
def first_hit_aovs(a, b, pixels, spp, obj, t, normal, materials, alpha, depth, normal_out,
                   albedo, object_id):
    """Per pixel j in a..b of the band: alpha (fraction of its samples that hit) and, from
    its first sample where that hit, depth, shading normal, object id and albedo."""
    for j in range(a, b):
        p = pixels[j]
        s0 = j * spp
        hits = 0
        for s in range(spp):
            if obj[s0 + s] >= 0:
                hits += 1
        alpha[p] = hits / spp
        m = obj[s0]
        if m >= 0:
            depth[p] = t[s0]
            object_id[p] = m
            for c in range(3):
                normal_out[p, c] = normal[s0, c]
                albedo[p, c] = materials[m, c]
