"""A ball rolling along a floor with t, and a twisted implicit bar: the scene of the
distributed tests (small and quick to build; Embree meshes and an implicit field)."""

import math
import os

import fray
from fray.geometry.primitives import plane, sphere


def bar(p):
    """A square bar twisted by p radians per unit of height."""
    def f(x, y, z):
        c, s = fray.cos(p * y), fray.sin(p * y)
        return fray.max(fray.max(abs(x * c + z * s) - 0.3, abs(z * c - x * s) - 0.3),
                        abs(y) - 0.8)
    return f


def scene(t=0.0, frame=0, fail_at=-1, die_marker=""):
    if frame == fail_at:
        raise ZeroDivisionError(f"frame {frame} cannot be made")  # the test finds this line
    if die_marker and frame == 2:  # the first worker to claim the marker dies mid-task
        try:
            os.remove(die_marker)
        except FileNotFoundError:
            pass
        else:
            os._exit(1)
    x = -1.2 + 0.8 * t
    return fray.Scene(
        camera=fray.look_at((0.0, 1.6, 5.0), (0.0, 0.5, 0.0), fov=40),
        objects=[fray.obj(plane(size=20.0), fray.matte((0.7, 0.7, 0.7)), name="floor"),
                 fray.obj(sphere((x, 0.5, 0.0), 0.5, segments=24, rings=12),
                          fray.plastic((0.8, 0.3, 0.2)), name="ball"),
                 fray.obj(fray.implicit(bar(1.0 + math.sin(t)),
                                        bounds=((-0.5, -0.8, -0.5), (0.5, 0.8, 0.5))),
                          fray.plastic((0.2, 0.4, 0.8)), name="bar").translate((1.2, 0.8, 0))],
        lights=[fray.point_light((3.0, 5.0, 4.0), intensity=40.0)],
        background=fray.Sky((0.8, 0.85, 0.9), (0.3, 0.4, 0.7)),
    )
