"""Lights.  Intensities are radiometric-ish, as in POV-Ray: a point light of intensity I
gives irradiance I cos(theta) / d^2 on a surface at distance d."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PointLight", "DirectionalLight", "SphereLight", "RectLight", "point_light",
           "directional_light", "sphere_light", "rect_light"]


def _rgb(c, what):
    c = np.broadcast_to(np.asarray(c, dtype=np.float64), (3,)).copy()
    if not np.all(np.isfinite(c)) or np.any(c < 0):
        raise ValueError(f"{what} must be a finite, non-negative colour, got {c}")
    return tuple(c)


@dataclass(frozen=True)
class PointLight:
    position: tuple
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0


@dataclass(frozen=True)
class DirectionalLight:
    direction: tuple  # the direction the light travels
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0


@dataclass(frozen=True)
class SphereLight:
    """A spherical area light: soft shadows from `samples` shadow rays per shading point."""

    center: tuple
    radius: float
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    samples: int = 16


@dataclass(frozen=True)
class RectLight:
    """A rectangle `corner + a*edge1 + b*edge2`, a, b in [0, 1], emitting on both sides."""

    corner: tuple
    edge1: tuple
    edge2: tuple
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    samples: int = 16


def _point(p, what):
    p = np.asarray(p, dtype=np.float64)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"{what} must be 3 finite numbers, got {p.tolist()}")
    return tuple(float(c) for c in p)


def _intensity(v):
    v = float(v)
    if not (np.isfinite(v) and v >= 0):
        raise ValueError(f"light intensity must be finite and non-negative, got {v}")
    return v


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
    if not (np.isfinite(radius) and radius > 0) or samples < 1:
        raise ValueError("sphere light needs radius > 0 and samples >= 1")
    return SphereLight(_point(center, "light centre"), float(radius),
                       _rgb(color, "light colour"), _intensity(intensity), int(samples))


def rect_light(corner, edge1, edge2, color=(1, 1, 1), intensity=1.0, samples=16):
    corner, edge1, edge2 = (_point(v, "rect light corner/edge") for v in (corner, edge1, edge2))
    if np.linalg.norm(np.cross(edge1, edge2)) == 0 or samples < 1:
        raise ValueError("rect light needs two non-parallel edges and samples >= 1")
    return RectLight(corner, edge1, edge2, _rgb(color, "light colour"), _intensity(intensity),
                     int(samples))
