"""Whitted-style materials: Lambert + Blinn-Phong, mirror reflection, Fresnel glass."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Material", "matte", "plastic", "mirror", "metal", "glass"]


@dataclass(frozen=True)
class Material:
    color: tuple = (0.8, 0.8, 0.8)  # albedo, linear RGB
    diffuse: float = 1.0
    specular: float = 0.0  # Blinn-Phong highlight strength
    shininess: float = 50.0
    reflection: float = 0.0  # mirror reflectance (tinted by color for metals)
    metallic: bool = False  # reflection tinted by color, no diffuse
    transmission: float = 0.0  # glass: Fresnel-weighted refraction
    ior: float = 1.5
    ambient: float = 1.0  # scales the scene's ambient light
    emission: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        c = np.asarray(self.color, dtype=np.float64)
        if c.shape != (3,) or not np.all(np.isfinite(c)) or np.any(c < 0):
            raise ValueError(f"material color must be 3 non-negative numbers, got {self.color}")
        for name in ("diffuse", "specular", "reflection", "transmission"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"material {name} must be in [0, 1], got {v}")
        if self.ior <= 0:
            raise ValueError(f"material ior must be positive, got {self.ior}")


def matte(color=(0.8, 0.8, 0.8)) -> Material:
    return Material(color=tuple(color))


def plastic(color=(0.8, 0.2, 0.2), specular=0.5, shininess=80.0) -> Material:
    return Material(color=tuple(color), specular=specular, shininess=shininess)


def mirror(reflection=0.9, color=(1.0, 1.0, 1.0)) -> Material:
    return Material(color=tuple(color), diffuse=0.0, specular=0.8, shininess=300.0,
                    reflection=reflection, metallic=True, ambient=0.0)


def metal(color=(0.9, 0.7, 0.3), reflection=0.7) -> Material:
    return Material(color=tuple(color), diffuse=0.2, specular=0.6, shininess=120.0,
                    reflection=reflection, metallic=True)


def glass(ior=1.5, color=(1.0, 1.0, 1.0)) -> Material:
    return Material(color=tuple(color), diffuse=0.0, specular=0.8, shininess=400.0,
                    transmission=1.0, ior=ior, ambient=0.0)
