"""Whitted-style materials: Lambert + Blinn-Phong, mirror reflection, Fresnel glass."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .values import MAX_BRIGHTNESS, check_colour, check_number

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
        """Refuse values that would render NaN, negative or unbounded light."""
        check_colour(self.color, "material color")
        check_colour(self.emission, "material emission")
        for name in ("diffuse", "specular", "reflection", "transmission"):
            check_number(getattr(self, name), f"material {name}", 0.0, 1.0)
        check_number(self.shininess, "material shininess", 0.0, 1e6)
        check_number(self.ior, "material ior", 0.0, 100.0, low_open=True)
        check_number(self.ambient, "material ambient", 0.0, MAX_BRIGHTNESS)
        if not isinstance(self.metallic, bool | np.bool_):
            raise TypeError(f"material metallic must be True or False, got {self.metallic!r}")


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
