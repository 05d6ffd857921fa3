"""The paper's Fig. 7: a sea-shell, a circle turned about z and shrunk by exp(kappa*phi)."""

import math

import fray
from fray import AX, AZ, exp, rotate
from fray.geometry.curves import circle, crotate, translate
from fray.geometry.surfaces import Surface
from fray.scene.studio import studio


def seashell(gen, kappa, turns):
    """revol(gen, AZ), the generator scaled by exp(kappa*phi) as it turns: phi runs up to 0,
    so gen is the mouth and the whorls shrink towards the apex at the origin (a pole)."""
    def f(s, phi):
        return rotate(gen(s), AZ, radians=phi) * exp(kappa * phi)
    return Surface(f, gen.domain, (-2 * math.pi * turns, 0.0), (gen.closed, False),
                   poles=("t0",), name="seashell")


def scene(kappa=0.1, turns=6.0):
    mouth = translate(crotate(circle(0.6), AX, 90), (1.0, 0.0, -1.5))  # beside, below the apex
    shell = fray.obj(seashell(mouth, kappa, turns), fray.plastic((0.9, 0.75, 0.6), 0.4, 60),
                     name="seashell", resolution=(48, 600))
    return studio([shell.rotate((1, 0, 0), -90).translate((0, 1.9, 0))],
                  eye=(0.0, 3.0, 9.0), target=(0.0, 1.5, 0.0), fov=35)
