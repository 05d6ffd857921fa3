"""The scene: camera, lights, objects, background and global settings."""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field

from .camera import Camera
from .environment import Environment
from .lights import DirectionalLight, PointLight, RectLight, SphereLight, SpotLight
from .objects import Group, Object
from .values import check_colour

__all__ = ["Scene", "Sky", "SAMPLERS"]

SAMPLERS = ("sobol", "independent")  # the path integrator's (engine.sampler), default first


@dataclass(frozen=True)
class Sky:
    """Background radiance: `zenith` straight up blending to `horizon` (and below it)."""

    horizon: tuple = (0.8, 0.85, 0.9)
    zenith: tuple = (0.35, 0.5, 0.8)

    def __post_init__(self):
        check_colour(self.horizon, "sky horizon colour")
        check_colour(self.zenith, "sky zenith colour")

    @staticmethod
    def constant(color) -> Sky:
        return Sky(tuple(color), tuple(color))


@dataclass(frozen=True, eq=False)
class Scene:
    camera: Camera
    objects: tuple = ()
    lights: tuple = ()
    background: Sky | Environment = field(default_factory=Sky)
    ambient: tuple = (0.1, 0.1, 0.1)
    max_depth: int = 5
    integrator: str = "whitted"  # what `fray render` uses when not told (--integrator)
    # the path integrator's random numbers: "sobol" (low-discrepancy) or "independent"
    # (--sampler); Whitted always draws independent ones
    sampler: str = "sobol"

    def __post_init__(self):
        if not isinstance(self.camera, Camera):
            raise TypeError(f"Scene camera must be a fray Camera (use fray.look_at), "
                            f"got {type(self.camera).__name__}")
        objs = tuple(self.objects) if not isinstance(self.objects, Object | Group) else (
            self.objects,)
        for o in objs:
            if not isinstance(o, Object | Group):
                raise TypeError(f"Scene objects must be fray objects or groups, "
                                f"got {type(o).__name__}")
        lights = tuple(self.lights)
        for li in lights:
            if not isinstance(li, PointLight | DirectionalLight | SphereLight | RectLight
                              | SpotLight):
                raise TypeError(f"not a fray light: {type(li).__name__}")
        object.__setattr__(self, "objects", objs)
        object.__setattr__(self, "lights", lights)
        check_colour(self.ambient, "scene ambient")
        if not isinstance(self.background, Sky | Environment):
            object.__setattr__(self, "background", Sky.constant(self.background))
        if isinstance(self.max_depth, bool) or not isinstance(self.max_depth, numbers.Integral):
            raise TypeError(f"max_depth must be a whole number, got {self.max_depth!r}")
        if not 0 <= self.max_depth <= 64:
            raise ValueError(f"max_depth must be in 0..64, got {self.max_depth}")
        if not isinstance(self.integrator, str):
            raise TypeError(f"Scene integrator must be a name such as 'path', "
                            f"got {type(self.integrator).__name__}")
        if self.sampler not in SAMPLERS:
            raise ValueError(f"Scene sampler must be one of {', '.join(SAMPLERS)}, "
                             f"got {self.sampler!r}")
