"""The paper's Fig. 4: an extruded square twisted into a screw, Torsion(1.4, bbox).

Animated (`fray animate screw`): the twist swings by `swing` radians per unit of height
about 1.4 once every `period` seconds, Torsion(p(t)); t = 0 is the paper's still.
"""

import math

import fray
from fray import cos, max, sin


def torsion(p, f):
    """Twist field `f` about the y axis by `p` radians per unit of height (the paper's macro)."""
    def g(x, y, z):
        return f(x * cos(p * y) + z * sin(p * y), y, -x * sin(p * y) + z * cos(p * y))
    return g


def bbox(x, y, z):
    return max(abs(x) - 1, abs(z) - 1)  # the extruded square


def scene(twist=1.4, height=2.0, t=0.0, swing=1.0, period=5.0):
    screw = torsion(twist + swing * math.sin(2 * math.pi * t / period), bbox)
    capped = lambda x, y, z: max(screw(x, y, z), abs(y) - height)  # noqa: E731
    return fray.Scene(
        camera=fray.look_at((0.0, 1.5, 9.0), (0.0, 0.0, 0.0), fov=35),
        # the twisted square reaches radius sqrt(2); like POV-Ray's contained_by
        objects=[fray.obj(fray.implicit(capped, bounds=((-1.5, -height, -1.5),
                                                        (1.5, height, 1.5))),
                          fray.plastic((0.85, 0.6, 0.25), specular=0.5), name="screw")],
        lights=[fray.point_light((4.0, 6.0, 8.0), intensity=90.0),
                fray.point_light((-6.0, 2.0, 4.0), intensity=25.0)],
        background=fray.Sky((0.3, 0.3, 0.35), (0.1, 0.1, 0.2)),
        ambient=(0.1, 0.1, 0.1),
    )
