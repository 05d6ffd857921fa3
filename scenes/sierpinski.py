"""The paper's Fig. 6: the Sierpinski pyramid, (vertices, faces) pairs folded with reduce."""

import fray
from fray.geometry.combine import sierpinski
from fray.scene.studio import studio


def scene(n=5, size=3.0):
    pyramid = fray.obj(sierpinski(n, size), fray.metal((0.9, 0.75, 0.35), 0.3),
                       name="sierpinski").rotate((0, 1, 0), 35)
    return studio([pyramid], eye=(3.5, 3.5, 6.5), target=(0.0, 1.0, 0.0), fov=40)
