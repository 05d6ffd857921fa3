"""numba kernels every integrator shares: camera rays, sky radiance, first-hit AOVs, and
the spawn rule of secondary rays (`spawn_origin`, `leave_side`).

Each kernel is a pure function of its arrays over the items a..b it is given, compiled
nogil: the renderer runs it chunk by chunk on the accelerator's threads, the ones that
run Embree, rather than on numba's OpenMP threads, so that two thread pools do not take
turns on the same cores (and OpenMP workers, which spin-wait after each parallel loop
unless OMP_WAIT_POLICY is passive, cannot slow the Embree calls that follow). Random
numbers come from `rng.uniform(seed, pixel, sample, dim)` or, for the camera's jitter,
the sampler the integrator draws from (`sampler.draw2`, keyed alike), so the image does
not depend on the thread count or on how the rays are chunked.
"""

import numba

from .layout import DIM_PIXEL, MAT_COLOR
from .rng import uniform
from .sampler import INDEPENDENT, draw2
from .vecmath import add, dot, face_forward, length, neg, normalize, scale, store3, sub

__all__ = ["camera_rays", "add_sky", "sky", "first_hit_aovs", "strata_rays",
           "spawn_origin", "leave_side", "shading_frame", "GRAZE"]

GRAZE = 1e-4  # cosine a direction bent back to its side of a surface keeps with it


@numba.njit(inline="always", cache=True)
def spawn_origin(p, ng, err, w):
    """Origin of a ray leaving the hit p in direction w: p moved err (the hit's error
    bound, `tracer.Hits.offset`) along the geometric normal ng, to the side w leaves on
    (pbrt-v4's OffsetRayOrigin). Any kind of hit works: only p, ng and err are asked for.
    """
    if dot(ng, w) < 0.0:
        return sub(p, scale(ng, err))
    return add(p, scale(ng, err))


@numba.njit(inline="always", cache=True)
def leave_side(w, side):
    """Direction w bent, if needed, to make a cosine of at least GRAZE with the unit
    vector side (the geometric normal on the side the ray must leave to): a direction
    from a shading normal can point below the true surface, and would hit it again."""
    c = dot(w, side)
    if c >= GRAZE:
        return w
    return normalize(add(w, scale(side, GRAZE - c)))


@numba.njit(inline="always", cache=True)
def shading_frame(ns, ng, v):
    """(n, gf, outside) for a ray of direction v hitting a surface with shading normal ns
    and geometric normal ng: gf is ng turned to the viewer; n is ns on gf's side (by the
    geometry, so a grazing shading normal that tilts away from the viewer is not flipped
    into the surface), bent to face the viewer (`leave_side`); outside says whether the
    viewer is on the side ns points to, where a mesh's lifted point lies."""
    gf = face_forward(ng, v)
    n = ns if dot(ns, gf) >= 0.0 else neg(ns)
    outside = dot(ns, gf) >= 0.0
    return leave_side(n, neg(v)), gf, outside


@numba.njit(inline="always", cache=True)
def pixel_xy(p, width, inv_width):
    """(x, y) of row-major pixel p >= 0 of an image `width` wide (inv_width = 1 / width):
    y = p // width from a float product corrected by one, exact while p / width < 2^52
    (the product is within 2^-52 relative of p / width). An int64 division costs ~4 ns,
    as much as the rest of a camera ray."""
    y = int(p * inv_width)
    if y * width > p:
        y -= 1
    elif (y + 1) * width <= p:
        y += 1
    return p - y * width, y


@numba.njit(cache=True, nogil=True)
def camera_rays(a, b, right, up, fwd, tan_half, width, height, pixels, spp, seed, dirs,
                sampler=INDEPENDENT):
    """Unit directions of samples a..b: through pixels (row-major index), `spp` samples
    each jittered by `sampler`'s pair DIM_PIXEL (none at spp=1). All start at the eye,
    which the caller broadcasts rather than storing n copies."""
    aspect = width / height
    inv_width = 1.0 / width
    r = (right[0], right[1], right[2])
    u = (up[0], up[1], up[2])
    f = (fwd[0], fwd[1], fwd[2])
    for i in range(a, b):
        if spp == 1:  # integer divisions are most of this kernel's time: skip what we can
            p = pixels[i]
            s = 0
        else:
            p = pixels[i // spp]
            s = i % spp
        px, py = pixel_xy(p, width, inv_width)
        if spp == 1:
            jx = 0.5
            jy = 0.5
        else:
            jx, jy = draw2(sampler, seed, p, s, DIM_PIXEL)
        sx = (2.0 * (px + jx) / width - 1.0) * tan_half * aspect
        sy = (1.0 - 2.0 * (py + jy) / height) * tan_half
        d = add(add(f, scale(r, sx)), scale(u, sy))
        store3(dirs, i, 0, scale(d, 1.0 / length(d)))


@numba.njit(inline="always", cache=True)
def sky(d, horizon, zenith):
    """The sky's radiance along d: horizon blended to zenith by d's clipped y."""
    t = d[1]
    if t < 0.0:  # np.clip(y, 0, 1), NaN stays NaN
        t = 0.0
    elif t > 1.0:
        t = 1.0
    return ((1 - t) * horizon[0] + t * zenith[0], (1 - t) * horizon[1] + t * zenith[1],
            (1 - t) * horizon[2] + t * zenith[2])


@numba.njit(cache=True, nogil=True)
def add_sky(a, b, radiance, sample_id, weight, dirs, obj, horizon, zenith):
    """radiance[sample_id] += weight * sky(dir) for the rays in a..b that missed (obj < 0).

    Rays are taken in order, so where several rays add to one sample (later bounces), one
    call over all of them sums like np.add.at; chunks may run in parallel only where each
    sample has one ray (the first bounce).
    """
    for i in range(a, b):
        if obj[i] < 0:
            le = sky((dirs[i, 0], dirs[i, 1], dirs[i, 2]), horizon, zenith)
            s = sample_id[i]
            for c in range(3):
                radiance[s, c] += weight[i, c] * le[c]


@numba.njit(inline="always", cache=True)
def hits_among(obj, s0, n):
    """How many of the n samples s0 .. s0 + n - 1 hit an object (obj >= 0): a pixel's
    alpha is this over its sample count (`first_hit_aovs`, adaptive `fold_level`)."""
    hits = 0
    for k in range(n):
        if obj[s0 + k] >= 0:
            hits += 1
    return hits


@numba.njit(cache=True, nogil=True)
def first_hit_aovs(a, b, pixels, spp, obj, t, normal, materials, alpha, depth, normal_out,
                   albedo, object_id):
    """Per pixel j in a..b of the band: alpha (fraction of its samples that hit) and, from
    its first sample where that hit, depth, shading normal, object id and albedo."""
    for j in range(a, b):
        p = pixels[j]
        s0 = j * spp
        alpha[p] = hits_among(obj, s0, spp) / spp
        m = obj[s0]
        if m >= 0:
            depth[p] = t[s0]
            object_id[p] = m
            for c in range(3):
                normal_out[p, c] = normal[s0, c]
                albedo[p, c] = materials[m, MAT_COLOR + c]


@numba.njit(cache=True, nogil=True)
def strata_rays(a, b, right, up, fwd, tan_half, width, height, pixels, grid, seed, dirs):
    """Unit directions of samples a..b for adaptive anti-aliasing: sample s of pixel
    ``pixels[i // grid**2]`` is jittered inside cell (s % grid, s // grid) of a grid x grid
    split of the pixel (stratified: no two samples of a level crowd one corner)."""
    aspect = width / height
    inv_width = 1.0 / width
    n = grid * grid
    r = (right[0], right[1], right[2])
    u = (up[0], up[1], up[2])
    f = (fwd[0], fwd[1], fwd[2])
    for i in range(a, b):
        p = pixels[i // n]
        s = i % n
        px, py = pixel_xy(p, width, inv_width)
        jx = ((s % grid) + uniform(seed, p, s, DIM_PIXEL)) / grid
        jy = ((s // grid) + uniform(seed, p, s, DIM_PIXEL + 1)) / grid
        sx = (2.0 * (px + jx) / width - 1.0) * tan_half * aspect
        sy = (1.0 - 2.0 * (py + jy) / height) * tan_half
        d = add(add(f, scale(r, sx)), scale(u, sy))
        store3(dirs, i, 0, scale(d, 1.0 / length(d)))
