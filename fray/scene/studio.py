"""A ready stage for showing one model: a ground plane, a soft key light, a fill light
and a sky, so a scene module can be a few lines about its geometry."""

from __future__ import annotations

from ..geometry.primitives import plane
from .camera import look_at
from .lights import point_light, sphere_light
from .materials import matte
from .objects import obj
from .scene import Scene, Sky

__all__ = ["studio"]


def studio(objects, eye=(0.0, 2.0, 8.0), target=(0.0, 0.5, 0.0), fov=40.0, ground=0.0,
           soft=True):
    """A Scene showing `objects` from `eye`, on a matte ground at height `ground`."""
    floor = obj(plane((0.0, 1.0, 0.0), ground, size=400.0), matte((0.72, 0.7, 0.66)),
                name="ground")
    key = (sphere_light((-5.0, 9.0, 6.0), 0.8, intensity=110.0, samples=12) if soft
           else point_light((-5.0, 9.0, 6.0), intensity=110.0))
    return Scene(
        camera=look_at(eye, target, fov=fov),
        objects=[floor, *objects],
        lights=[key, point_light((6.0, 4.0, 4.0), intensity=25.0)],
        background=Sky((0.85, 0.87, 0.92), (0.4, 0.55, 0.85)),
        ambient=(0.1, 0.1, 0.12),
    )
