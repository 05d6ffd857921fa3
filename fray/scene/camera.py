"""A pinhole camera: right-handed, y up, looking from `eye` towards `target`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Camera", "look_at"]


@dataclass(frozen=True)
class Camera:
    eye: tuple
    target: tuple
    up: tuple = (0.0, 1.0, 0.0)
    fov: float = 40.0  # vertical field of view, degrees

    def __post_init__(self):
        eye, target, up = (np.asarray(v, dtype=np.float64) for v in (self.eye, self.target,
                                                                       self.up))
        if not (np.all(np.isfinite(eye)) and np.all(np.isfinite(target))):
            raise ValueError("camera eye and target must be finite")
        if np.allclose(eye, target):
            raise ValueError("camera eye and target coincide")
        fwd = target - eye
        if np.linalg.norm(np.cross(fwd, up)) < 1e-12 * np.linalg.norm(fwd):
            raise ValueError("camera up vector is parallel to the view direction")
        if not 0.0 < self.fov < 180.0:
            raise ValueError(f"camera fov must be in (0, 180) degrees, got {self.fov}")

    def basis(self):
        """(eye, right, up, forward) unit vectors in world space."""
        eye = np.asarray(self.eye, dtype=np.float64)
        f = np.asarray(self.target, dtype=np.float64) - eye
        f /= np.linalg.norm(f)
        r = np.cross(f, np.asarray(self.up, dtype=np.float64))
        r /= np.linalg.norm(r)
        u = np.cross(r, f)
        return eye, r, u, f


def look_at(eye, target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0), fov=40.0) -> Camera:
    """A camera at `eye` aimed at `target`; `fov` is the vertical angle in degrees."""
    return Camera(tuple(map(float, eye)), tuple(map(float, target)), tuple(map(float, up)),
                  float(fov))
