"""The paper's Fig. 8: a sphere stretched in z near the axis and turned by an angle that
grows with x^2 + z^2, through the generic deform(surface, fn)."""

import fray
from fray import AY, Vec, exp, rotate
from fray.geometry.surfaces import deform, sphere
from fray.scene.studio import studio


def scene(f=0.8, alpha=3.0, beta=0.5):
    def df(p):
        x, y, z = p
        z = z * (1 + f * exp(-alpha * (x * x + y * y)))
        return rotate(Vec(x, y, z), AY, radians=beta * (x * x + z * z))  # beta: a rate

    shape = fray.obj(deform(sphere(radius=1.0), df), fray.plastic((0.85, 0.3, 0.4), 0.5, 80),
                     resolution=(128, 256), name="deformed sphere")
    return studio([shape.translate((0, 1.2, 0))], eye=(3.0, 3.0, 6.0), target=(0, 1.1, 0),
                  fov=38)
