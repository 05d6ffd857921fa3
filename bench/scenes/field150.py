"""A never-seen ~150-node field (153 DAG nodes at count=4): exponential smooth union of
random capsules; every seed gives a field fray has never traced."""

import numpy as np

import fray
from fray import exp, log, max, sqrt


def scene(seed=1, count=4):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1.0, 1.0, (count, 2, 3))
    radii = rng.uniform(0.15, 0.3, count)

    def capsule(a, b, r):
        ab = b - a
        def f(x, y, z):
            px, py, pz = x - a[0], y - a[1], z - a[2]
            h = (px * ab[0] + py * ab[1] + pz * ab[2]) / float(ab @ ab)
            h = fray.clamp(h, 0.0, 1.0)
            dx, dy, dz = px - h * ab[0], py - h * ab[1], pz - h * ab[2]
            return sqrt(dx * dx + dy * dy + dz * dz) - r
        return f

    parts = [capsule(p[0], p[1], r) for p, r in zip(pts, radii, strict=True)]

    def field(x, y, z):
        k = 8.0  # exponential smooth-min
        s = sum(exp(-k * p(x, y, z)) for p in parts)
        return max(-log(s) / k, abs(y) - 2.0)

    return fray.Scene(
        camera=fray.look_at((0.0, 1.0, 5.0), (0.0, 0.0, 0.0), fov=45),
        objects=[fray.obj(fray.implicit(field, bounds=((-1.5,) * 3, (1.5,) * 3)),
                          fray.plastic((0.7, 0.4, 0.8)))],
        lights=[fray.point_light((3.0, 5.0, 5.0), intensity=60.0)],
    )
