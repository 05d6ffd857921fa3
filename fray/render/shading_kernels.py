"""numba kernels of the Whitted integrator: camera rays, light sampling, new rays.

Each kernel is a pure function of its arrays, parallel over rays, and draws its
random numbers from `rng.uniform(seed, pixel, sample, dim)`, so the image does not
depend on the thread count.
"""

import math

import numba
import numpy as np

from .rng import uniform

__all__ = ["camera_rays", "light_samples", "scatter"]

# random-number dimensions, per bounce (DIM_STRIDE apart)
DIM_PIXEL = 0
DIM_LIGHT = 2
DIM_STRIDE = 4096


@numba.njit(cache=True, parallel=True)
def camera_rays(eye, right, up, fwd, tan_half, width, height, pixels, spp, seed,
                origins, dirs):
    """Rays through pixels (row-major index) with `spp` jittered samples each (none at spp=1)."""
    n = pixels.shape[0]
    aspect = width / height
    for i in numba.prange(n * spp):
        p = pixels[i // spp]
        s = i % spp
        px = p % width
        py = p // width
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
        origins[i, 0] = eye[0]
        origins[i, 1] = eye[1]
        origins[i, 2] = eye[2]
        dirs[i, 0] = dx * inv
        dirs[i, 1] = dy * inv
        dirs[i, 2] = dz * inv


@numba.njit(cache=True, inline="always")
def _facing(nx, ny, nz, dx, dy, dz):
    if nx * dx + ny * dy + nz * dz > 0.0:
        return -nx, -ny, -nz
    return nx, ny, nz


@numba.njit(cache=True, parallel=True)
def light_samples(pos, normal, view, mat, offset, lights, total, seed, pixel, sample, bounce,
                  s_orig, s_dir, s_tmax, s_rgb):
    """For each hit and each light sample: a shadow ray and its unshadowed contribution.

    Lambert + Blinn-Phong, lights as in `build._light_row`; a contribution of 0
    (light behind the surface) comes with tmax = 0 so it is never traced.
    mat columns: r g b diffuse specular shininess reflection metallic ...
    """
    n = pos.shape[0]
    for i in numba.prange(n):
        nx, ny, nz = _facing(normal[i, 0], normal[i, 1], normal[i, 2],
                             view[i, 0], view[i, 1], view[i, 2])
        kd = mat[i, 3]
        ks = mat[i, 4]
        shin = mat[i, 5]
        ox = pos[i, 0] + nx * offset[i]
        oy = pos[i, 1] + ny * offset[i]
        oz = pos[i, 2] + nz * offset[i]
        k = i * total
        for li in range(lights.shape[0]):
            kind = int(lights[li, 0])
            ns = int(lights[li, 15])
            for s in range(ns):
                u1 = uniform(seed, pixel[i], sample[i], bounce * DIM_STRIDE + DIM_LIGHT + 2 * k)
                u2 = uniform(seed, pixel[i], sample[i],
                             bounce * DIM_STRIDE + DIM_LIGHT + 2 * k + 1)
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
                        cx = lights[li, 1] - ox
                        cy = lights[li, 2] - oy
                        cz = lights[li, 3] - oz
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
                    wx = lx - ox
                    wy = ly - oy
                    wz = lz - oz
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
                    s_tmax[k] = dist
                    hx = wx - view[i, 0]
                    hy = wy - view[i, 1]
                    hz = wz - view[i, 2]
                    hl = math.sqrt(hx * hx + hy * hy + hz * hz)
                    spec = 0.0
                    if ks > 0.0 and hl > 0.0:
                        nh = (nx * hx + ny * hy + nz * hz) / hl
                        if nh > 0.0:
                            spec = ks * nh**shin
                    e = falloff * cos_l / ns
                    for c in range(3):
                        s_rgb[k, c] = lights[li, 10 + c] * e * (kd * mat[i, c] + spec)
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


@numba.njit(cache=True, parallel=True)
def scatter(pos, normal, geo_normal, view, mat, weight, offset,
            r_orig, r_dir, r_w, t_orig, t_dir, t_w):
    """Mirror and refracted rays of each hit, with their throughput weights."""
    n = pos.shape[0]
    for i in numba.prange(n):
        dx = view[i, 0]
        dy = view[i, 1]
        dz = view[i, 2]
        nx, ny, nz = _facing(normal[i, 0], normal[i, 1], normal[i, 2], dx, dy, dz)
        entering = (geo_normal[i, 0] * dx + geo_normal[i, 1] * dy + geo_normal[i, 2] * dz) < 0.0
        refl = mat[i, 6]
        metallic = mat[i, 7]
        trans = mat[i, 8]
        ior = mat[i, 9]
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
            tint = mat[i, c] if metallic > 0.0 else 1.0
            r_w[i, c] = weight[i, c] * (refl * tint + wr)
            t_w[i, c] = weight[i, c] * wt * mat[i, c]
        rx = dx + 2.0 * cos_i * nx
        ry = dy + 2.0 * cos_i * ny
        rz = dz + 2.0 * cos_i * nz
        rl = math.sqrt(rx * rx + ry * ry + rz * rz)
        r_dir[i, 0] = rx / rl
        r_dir[i, 1] = ry / rl
        r_dir[i, 2] = rz / rl
        r_orig[i, 0] = pos[i, 0] + nx * offset[i]
        r_orig[i, 1] = pos[i, 1] + ny * offset[i]
        r_orig[i, 2] = pos[i, 2] + nz * offset[i]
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
        t_orig[i, 0] = pos[i, 0] - nx * offset[i]
        t_orig[i, 1] = pos[i, 1] - ny * offset[i]
        t_orig[i, 2] = pos[i, 2] - nz * offset[i]
