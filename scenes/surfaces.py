"""Section 3.3's surfaces as closures: a torus from revol, a ruled surface between two
circles (intpol) and a Coons patch on four Catmull-Rom boundaries."""

import fray
from fray import AZ
from fray.geometry.curves import catrom, circle, crotate, transl1
from fray.geometry.surfaces import coons, intpol, torus
from fray.scene.studio import studio


def scene():
    ring = torus(1.0, 0.35)                                       # revol of an upright circle
    top = transl1(crotate(circle(0.6), AZ, radians=2.0), AZ, 1.5)  # smaller, raised, turned
    ruled = intpol(circle(1.0), top)
    patch = coons(catrom([(0, 0, 0), (1, 0, 0.5), (2, 0, -0.3), (3, 0, 0)]),
                  catrom([(0, 3, 0), (1, 3, -0.5), (2, 3, 0.4), (3, 3, 0)]),
                  catrom([(0, 0, 0), (0, 1, 0.6), (0, 2, 0.6), (0, 3, 0)]),
                  catrom([(3, 0, 0), (3, 1.5, -0.7), (3, 3, 0)]))
    return studio([
        fray.obj(ring, fray.plastic((0.2, 0.6, 0.4), 0.5), name="torus", resolution=(96, 48))
        .rotate((1, 0, 0), -90).translate((-2.6, 0.35, 0)),
        fray.obj(ruled, fray.plastic((0.9, 0.6, 0.2), 0.4), name="ruled surface",
                 resolution=(128, 16)).rotate((1, 0, 0), -90),
        fray.obj(patch, fray.plastic((0.3, 0.4, 0.9), 0.4), name="coons patch",
                 resolution=(64, 64)).rotate((1, 0, 0), -90).scale(0.6).translate((1.8, 0.7, 0.9)),
    ], eye=(0.0, 4.0, 8.0), target=(0.0, 0.5, 0.0), fov=40)
