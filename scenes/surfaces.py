"""Section 3.3's surfaces as closures: a torus from revol, a ruled surface between two
circles (intpol) and a Coons patch on four Catmull-Rom boundaries."""

import fray
from fray.geometry.examples import coons_patch_mesh, ruled_surface_mesh
from fray.geometry.surfaces import torus
from fray.scene.studio import studio


def scene():
    ring = fray.obj(torus(1.0, 0.35), fray.plastic((0.2, 0.6, 0.4), 0.5), name="torus",
                    resolution=(96, 48)).rotate((1, 0, 0), -90).translate((-2.6, 0.35, 0))
    ruled = fray.obj(ruled_surface_mesh(), fray.plastic((0.9, 0.6, 0.2), 0.4),
                     name="ruled surface").rotate((1, 0, 0), -90)
    patch = fray.obj(coons_patch_mesh(), fray.plastic((0.3, 0.4, 0.9), 0.4),
                     name="coons patch").rotate((1, 0, 0), -90).scale(0.6).translate(
                         (1.8, 0.7, 0.9))
    return studio([ring, ruled, patch], eye=(0.0, 4.0, 8.0), target=(0.0, 0.5, 0.0), fov=40)
