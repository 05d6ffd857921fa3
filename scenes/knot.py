"""The paper's Fig. 9: a square tube along a toroidal knot; left rotation-minimising,
right the naive Frenet frame that twists."""

import math

import fray
from fray.geometry.curves import on_surface, square
from fray.geometry.surfaces import torus, tube
from fray.scene.studio import studio


def knot(rr=2.0, r=0.8):
    """The director: a curve on the torus with its angles tied, theta = 2/3 phi (a trefoil)."""
    return on_surface(torus(rr, r), lambda t: 2 / 3 * t, lambda t: t, (0, 6 * math.pi),
                      name="toroidal knot")


def scene(side=0.35):
    def knot_tube(frenet, color, name):
        return fray.obj(tube(knot(), square(side), frenet=frenet), fray.plastic(color, 0.5),
                        name=name, resolution=(16, 720)).rotate((1, 0, 0), -90)

    rmf = knot_tube(False, (0.2, 0.5, 0.9), "knot (RMF)")
    frenet = knot_tube(True, (0.9, 0.35, 0.2), "knot (Frenet)")
    return studio([rmf.translate((-3.2, 1.0, 0)), frenet.translate((3.2, 1.0, 0))],
                  eye=(0.0, 9.0, 11.0), target=(0.0, 0.8, 0.0), fov=40)
