"""A pinhole camera: right-handed, y up, looking from `eye` towards `target`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .values import MAX_COORDINATE, check_number, check_vector

__all__ = ["Camera", "look_at"]


@dataclass(frozen=True)
class Camera:
    eye: tuple
    target: tuple
    up: tuple = (0.0, 1.0, 0.0)
    fov: float = 40.0  # vertical field of view, degrees

    def __post_init__(self):
        eye, target = (check_vector(getattr(self, k), f"camera {k}", MAX_COORDINATE)
                       for k in ("eye", "target"))
        up = check_vector(self.up, "camera up")
        check_number(self.fov, "camera fov", 0.0, 180.0, low_open=True)
        if np.allclose(eye, target):
            raise ValueError("camera eye and target coincide")
        fwd = target - eye
        if np.linalg.norm(np.cross(fwd, up)) < 1e-12 * np.linalg.norm(fwd):
            raise ValueError("camera up vector is parallel to the view direction")
        if not self.fov < 180.0:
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

    def pixel_rays(self, width, height):
        """(origins (n, 3), unit directions (n, 3)) through the pixel centres, row-major,
        n = width * height: the renderer's rays at 1 spp, in NumPy, for scripts, tests
        and benchmarks that trace by hand."""
        eye, r, u, f = self.basis()
        half = np.tan(np.radians(self.fov) / 2)
        x = ((np.arange(width) + 0.5) / width * 2 - 1) * half * width / height
        y = (1 - (np.arange(height) + 0.5) / height * 2) * half
        d = (f + x[None, :, None] * r + y[:, None, None] * u).reshape(-1, 3)
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        return np.broadcast_to(eye, d.shape).copy(), d


def look_at(eye, target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0), fov=40.0) -> Camera:
    """A camera at `eye` aimed at `target`; `fov` is the vertical angle in degrees."""
    eye, target, up = (tuple(float(c) for c in check_vector(v, f"camera {k}"))
                       for k, v in (("eye", eye), ("target", target), ("up", up)))
    return Camera(eye, target, up, check_number(fov, "camera fov"))
