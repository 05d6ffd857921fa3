"""The paper's Fig. 7: a sea-shell, a circle turned about z and shrunk by exp(kappa*phi)."""

import fray
from fray.geometry.examples import seashell_mesh
from fray.scene.studio import studio


def scene(kappa=0.1, turns=6.0):
    shell = fray.obj(seashell_mesh(kappa, turns), fray.plastic((0.9, 0.75, 0.6), 0.4, 60),
                     name="seashell").rotate((1, 0, 0), -90).translate((0, 1.9, 0))
    return studio([shell], eye=(0.0, 3.0, 9.0), target=(0.0, 1.5, 0.0), fov=35)
