"""The paper's Fig. 9: a square tube along a toroidal knot; left rotation-minimising,
right the naive Frenet frame that twists."""

import fray
from fray.geometry.examples import knot_tube_mesh
from fray.scene.studio import studio


def scene(side=0.35):
    rmf = fray.obj(knot_tube_mesh(False, side), fray.plastic((0.2, 0.5, 0.9), 0.5),
                   name="knot (RMF)")
    frenet = fray.obj(knot_tube_mesh(True, side), fray.plastic((0.9, 0.35, 0.2), 0.5),
                      name="knot (Frenet)")
    return studio([rmf.rotate((1, 0, 0), -90).translate((-3.2, 1.0, 0)),
                   frenet.rotate((1, 0, 0), -90).translate((3.2, 1.0, 0))],
                  eye=(0.0, 9.0, 11.0), target=(0.0, 0.8, 0.0), fov=40)
