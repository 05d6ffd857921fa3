"""Lights.  Intensities are radiometric-ish, as in POV-Ray: a point light of intensity I
gives irradiance I cos(theta) / d^2 on a surface at distance d."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .values import (
    MAX_BRIGHTNESS,
    MAX_COORDINATE,
    check_colour,
    check_count,
    check_number,
    check_vector,
)

__all__ = ["PointLight", "DirectionalLight", "SphereLight", "RectLight", "point_light",
           "directional_light", "sphere_light", "rect_light"]


# Shadow rays per shading point of an area light: each costs memory per sample (the
# renderer holds all of a band's shadow rays at once), so an absurd count is refused here.
MAX_LIGHT_SAMPLES = 4096


def _rgb(c, what):
    """A colour, or one number for grey."""
    try:
        c = np.broadcast_to(np.asarray(c, dtype=np.float64), (3,))
    except (TypeError, ValueError):
        raise TypeError(f"{what} must be 3 numbers or one, got {c!r}") from None
    return tuple(float(x) for x in check_colour(c, what))


def _check_light(light, kind, **points):
    """Validate a light dataclass's fields; ``points`` maps field names to what they are."""
    for field_name, what in points.items():
        check_vector(getattr(light, field_name), f"{kind} {what}", MAX_COORDINATE)
    check_colour(light.color, f"{kind} colour")
    check_number(light.intensity, f"{kind} intensity", 0.0, MAX_BRIGHTNESS)
    if hasattr(light, "samples"):
        check_count(light.samples, f"{kind} samples", MAX_LIGHT_SAMPLES)


@dataclass(frozen=True)
class PointLight:
    position: tuple
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0

    def __post_init__(self):
        _check_light(self, "point light", position="position")


@dataclass(frozen=True)
class DirectionalLight:
    direction: tuple  # the direction the light travels
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0

    def __post_init__(self):
        _check_light(self, "directional light", direction="direction")
        if not np.linalg.norm(np.asarray(self.direction, dtype=np.float64)) > 0:
            raise ValueError("directional light direction has zero length")


@dataclass(frozen=True)
class SphereLight:
    """A spherical area light: soft shadows from `samples` shadow rays per shading point."""

    center: tuple
    radius: float
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    samples: int = 16

    def __post_init__(self):
        _check_light(self, "sphere light", center="centre")
        check_number(self.radius, "sphere light radius", 0.0, 1e12, low_open=True)


@dataclass(frozen=True)
class RectLight:
    """A rectangle `corner + a*edge1 + b*edge2`, a, b in [0, 1], emitting on both sides."""

    corner: tuple
    edge1: tuple
    edge2: tuple
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    samples: int = 16

    def __post_init__(self):
        _check_light(self, "rect light", corner="corner", edge1="edge1", edge2="edge2")
        if not np.linalg.norm(np.cross(self.edge1, self.edge2)) > 0:
            raise ValueError("rect light needs two non-parallel edges")


def _point(p, what):
    return tuple(float(c) for c in check_vector(p, what, MAX_COORDINATE))


def _intensity(v):
    return check_number(v, "light intensity", 0.0, MAX_BRIGHTNESS)


def point_light(position, color=(1, 1, 1), intensity=1.0):
    return PointLight(_point(position, "light position"), _rgb(color, "light colour"),
                      _intensity(intensity))


def directional_light(direction, color=(1, 1, 1), intensity=1.0):
    d = np.asarray(_point(direction, "light direction"))
    if np.linalg.norm(d) == 0:
        raise ValueError("directional light direction has zero length")
    return DirectionalLight(tuple(d / np.linalg.norm(d)), _rgb(color, "light colour"),
                            _intensity(intensity))


def sphere_light(center, radius, color=(1, 1, 1), intensity=1.0, samples=16):
    return SphereLight(_point(center, "light centre"), float(radius),
                       _rgb(color, "light colour"), _intensity(intensity),
                       check_count(samples, "sphere light samples", MAX_LIGHT_SAMPLES))


def rect_light(corner, edge1, edge2, color=(1, 1, 1), intensity=1.0, samples=16):
    corner, edge1, edge2 = (_point(v, "rect light corner/edge") for v in (corner, edge1, edge2))
    return RectLight(corner, edge1, edge2, _rgb(color, "light colour"), _intensity(intensity),
                     check_count(samples, "rect light samples", MAX_LIGHT_SAMPLES))
