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

__all__ = ["PointLight", "DirectionalLight", "SphereLight", "RectLight", "SpotLight",
           "point_light", "directional_light", "sphere_light", "rect_light", "spot_light"]


# The largest spot light tightness (POV-Ray's examples go to 100): cos^t of a direction in
# the cone underflows to 0 long before this, so larger values mean nothing more.
MAX_TIGHTNESS = 1e4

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


@dataclass(frozen=True)
class SpotLight:
    """POV-Ray's spotlight: a point light whose intensity I in direction w, at angle theta
    from the axis `position -> point_at`, is I cos(theta)^tightness s(cos theta), s the
    smoothstep from 0 at cos(falloff) to 1 at cos(radius) (POV-Ray's cubic_spline, which
    pbrt-v4's SpotLight also uses). `radius` and `falloff` are half-angles in degrees."""

    position: tuple
    point_at: tuple
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    radius: float = 30.0  # POV-Ray's defaults
    falloff: float = 45.0
    tightness: float = 0.0

    def __post_init__(self):
        _check_light(self, "spot light", position="position", point_at="point_at")
        axis = np.subtract(self.point_at, self.position, dtype=np.float64)
        if not np.linalg.norm(axis) > 0:
            raise ValueError("spot light point_at must differ from its position")
        check_number(self.radius, "spot light radius (degrees)", 0.0, 90.0, low_open=True)
        check_number(self.falloff, "spot light falloff (degrees)", 0.0, 90.0, low_open=True)
        if self.falloff < self.radius:
            raise ValueError(f"spot light falloff ({self.falloff:g} degrees) must be at least "
                             f"its radius ({self.radius:g} degrees)")
        check_number(self.tightness, "spot light tightness", 0.0, MAX_TIGHTNESS)

    @property
    def axis(self) -> np.ndarray:
        """The unit direction the spot points along."""
        a = np.subtract(self.point_at, self.position, dtype=np.float64)
        return a / np.linalg.norm(a)

    @property
    def cos_radius(self) -> float:
        return float(np.cos(np.radians(self.radius)))

    @property
    def cos_falloff(self) -> float:
        return float(np.cos(np.radians(self.falloff)))

    def solid_angle(self) -> float:
        """Integral of the profile over the sphere (steradians): power = I x this. Exact
        2 pi (1 - (cos radius + cos falloff) / 2) at tightness 0 (pbrt-v4's SpotLight::Phi);
        otherwise the hot spot in closed form and the smoothstep band by 16-point
        Gauss-Legendre on panels narrow enough (about 1 / tightness in cos) that
        cos^tightness changes by at most e^2 on each: smooth there, so to ~1e-12."""
        ci, co, t = self.cos_radius, self.cos_falloff, self.tightness
        hot = (1.0 - ci ** (t + 1.0)) / (t + 1.0)
        if ci <= co:
            return 2.0 * np.pi * hot
        x, w = np.polynomial.legendre.leggauss(16)
        edges = np.linspace(co, ci, int(np.ceil(t * (ci - co))) + 2)
        a, b = edges[:-1, None], edges[1:, None]
        c = a + (b - a) * (x + 1.0) / 2.0
        u = (c - co) / (ci - co)
        band = np.sum((b - a) / 2.0 * w * c ** t * u * u * (3.0 - 2.0 * u))
        return 2.0 * np.pi * (hot + band)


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


def spot_light(position, point_at, color=(1, 1, 1), intensity=1.0, radius=30.0, falloff=45.0,
               tightness=0.0):
    """POV-Ray's `spotlight` with `point_at` (defaults radius 30, falloff 45, tightness 0):
    full intensity within `radius` degrees of the axis, none beyond `falloff` degrees."""
    return SpotLight(_point(position, "spot light position"),
                     _point(point_at, "spot light point_at"), _rgb(color, "spot light colour"),
                     check_number(intensity, "spot light intensity", 0.0, MAX_BRIGHTNESS),
                     radius, falloff, tightness)
