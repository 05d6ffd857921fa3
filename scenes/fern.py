"""The paper's Fig. 1: the Fern macro, a recursion of exact cones.

    #macro Fern(P0, P1, R, Depth)
      cone { P0, R, P1, 0.8*R }
      #if (Depth > 0)
        #local D = P1 - P0;  #local P2 = P0 + 0.5*D;
        Fern(P1, P1 + 0.9*vrotate(D, 3*z),   0.8*R, Depth - 1)
        Fern(P1, P1 + 0.3*vrotate(D, 45*z),  0.8*R, Depth - 1)
        Fern(P2, P2 + 0.4*vrotate(D, -45*z), 0.9*R, Depth - 1)
      #end
    #end

Depth 8 is 9,841 cones, depth 11 265,720: each is one row of the quadric table, traced
exactly (bench/pov/fern.pov is the POV-Ray twin, same camera and lights).
"""

import math

import fray
from fray.shapes import cone, plane

LEAF = fray.plastic((0.25, 0.6, 0.2), specular=0.2)


def vrotate_z(v, degrees):
    """POV-Ray's vrotate(v, degrees*z): v turned about the z axis."""
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])


def add(p, v, k=1.0):
    return (p[0] + k * v[0], p[1] + k * v[1], p[2] + k * v[2])


def fern(p0, p1, r, depth):
    stem = fray.obj(cone(p0, r, p1, 0.8 * r), LEAF)
    if depth == 0:
        return stem
    d = (p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2])
    p2 = add(p0, d, 0.5)
    return fray.group(
        stem,
        fern(p1, add(p1, vrotate_z(d, 3), 0.9), 0.8 * r, depth - 1),
        fern(p1, add(p1, vrotate_z(d, 45), 0.3), 0.8 * r, depth - 1),
        fern(p2, add(p2, vrotate_z(d, -45), 0.4), 0.9 * r, depth - 1),
    )


def scene(depth=8):
    plant = fray.group(fern((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 0.04, int(depth)), name="fern")
    ground = fray.obj(plane((0.0, 1.0, 0.0), 0.0), fray.matte((0.75, 0.72, 0.66)),
                      name="ground")
    return fray.Scene(
        camera=fray.look_at((0.0, 3.6, 10.5), (0.0, 3.0, 0.0), fov=40.0),
        objects=[ground, plant],
        lights=[fray.point_light((-4.0, 10.0, 8.0), intensity=150.0)],
        background=fray.Sky((0.85, 0.87, 0.92), (0.4, 0.55, 0.85)),
        ambient=(0.15, 0.15, 0.17),
    )
