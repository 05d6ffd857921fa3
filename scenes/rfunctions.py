"""Section 2.3's R-functions beside plain min/max: a box and a sphere joined five ways,
left to right: min (union, creased), Rvachev's R-union (the same solid, a smooth field),
the R-union plus the bump blend a0 / (1 + (F1/a1)^2 + (F2/a2)^2) filling the crease,
max (intersection) and the R-intersection. min and the R-union bound the same solid;
only a blend built on the R-function's smooth field changes the shape."""

import fray
from fray.fields import box, bump_union, intersection, r_intersection, r_union, sphere, union
from fray.scene.studio import studio

KINDS = ("min", "r_union", "bump_union", "max", "r_intersection")


def _pair(kind, a0):
    cube = box((-0.6, 0.0, -0.6), (0.6, 0.9, 0.6))
    ball = sphere((0.35, 0.95, 0.3), 0.55)
    if kind == "min":
        return union(cube, ball)
    if kind == "r_union":
        return r_union(cube, ball)
    if kind == "bump_union":
        return bump_union(cube, ball, a0, 0.25, 0.25)
    ball = sphere((0.2, 0.75, 0.2), 0.75)
    return intersection(cube, ball) if kind == "max" else r_intersection(cube, ball)


def scene(a0=0.12):
    colours = {"min": (0.8, 0.35, 0.25), "r_union": (0.85, 0.6, 0.2),
               "bump_union": (0.6, 0.35, 0.75), "max": (0.25, 0.5, 0.8),
               "r_intersection": (0.3, 0.7, 0.45)}
    objects = []
    for k, kind in enumerate(KINDS):
        mat = fray.plastic(colours[kind], 0.5, 80.0)
        shape = fray.implicit(_pair(kind, a0), bounds=((-0.9, -0.05, -0.9), (1.0, 1.6, 1.0)))
        objects.append(fray.obj(shape, mat, name=kind).translate((2.1 * (k - 2), 0.0, 0.0)))
    return studio(objects, eye=(0.0, 3.4, 8.8), target=(0.0, 0.6, 0.0), fov=46)
