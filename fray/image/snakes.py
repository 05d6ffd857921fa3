"""Active contours (Kass, Witkin and Terzopoulos '88) with gradient vector flow (Xu and
Prince '98) as the external force, as a function (image, initial contour, params) ->
contour.

A closed snake of n points v_i = (x_i, y_i) (pixel coordinates: x along the rows, y
down the columns) minimises elasticity alpha |v'|^2 + rigidity beta |v''|^2 minus an
edge attraction. The semi-implicit step of the paper solves the internal part exactly:
(I + tau A) v_{t+1} = v_t + tau F(v_t), A the circulant pentadiagonal matrix of
alpha, beta; its inverse is computed once. F is the GVF of the edge map
|grad(G_sigma * I)|^2, which reaches far from edges, so a snake started well outside an
object still finds it (the plain gradient pulls only within a few sigma of an edge).
scikit-image's `active_contour` has neither GVF nor the force sampled between pixels.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy import ndimage

from .core import ImageError
from .filters import as_array, gaussian, sobel

__all__ = ["edge_map", "gvf", "snake", "circle_contour", "resample"]


def _grey(img) -> np.ndarray:
    a = as_array(img).astype(np.float64)
    return a.mean(axis=2) if a.ndim == 3 else a


def edge_map(img, sigma: float = 2.0) -> np.ndarray:
    """|grad(G_sigma * I)|^2 summed over the channels, scaled to [0, 1]: large on edges,
    also where only the hue changes (an orange object against a pale sky)."""
    a = as_array(img).astype(np.float64)
    gx, gy = sobel(gaussian(a, sigma, mode="nearest"), mode="nearest")
    e = gx * gx + gy * gy
    e = e.sum(axis=2) if e.ndim == 3 else e
    top = e.max()
    return e / top if top > 0 else e


def gvf(edges, mu: float = 0.2, iterations: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """Gradient vector flow (u, v) of an edge map: the field that equals grad f near
    edges and diffuses smoothly (weight mu) where grad f vanishes. Explicit iteration,
    stable for mu <= 1/4 at unit time step."""
    if not 0 < mu <= 0.25:
        raise ImageError(f"GVF mu must be in (0, 0.25], got {mu}")
    f = np.asarray(edges, dtype=np.float64)
    fx, fy = sobel(f, mode="nearest")
    mag = fx * fx + fy * fy
    u, v = fx.copy(), fy.copy()
    for _ in range(int(iterations)):
        u += mu * ndimage.laplace(u, mode="nearest") - mag * (u - fx)
        v += mu * ndimage.laplace(v, mode="nearest") - mag * (v - fy)
    return u, v


def circle_contour(cx: float, cy: float, r: float, n: int = 100) -> np.ndarray:
    """n points (x, y) on a circle, counter-clockwise on screen."""
    t = np.linspace(0.0, 2.0 * np.pi, int(n), endpoint=False)
    return np.stack([cx + r * np.cos(t), cy - r * np.sin(t)], axis=1)


def resample(contour: np.ndarray, n: int | None = None) -> np.ndarray:
    """The closed polygon re-sampled at n points equally spaced along its length."""
    c = np.asarray(contour, dtype=np.float64)
    n = len(c) if n is None else int(n)
    closed = np.vstack([c, c[:1]])
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(closed, axis=0).T))])
    if s[-1] == 0:
        return np.repeat(c[:1], n, axis=0)
    t = np.linspace(0.0, s[-1], n, endpoint=False)
    return np.stack([np.interp(t, s, closed[:, 0]), np.interp(t, s, closed[:, 1])], axis=1)


def _internal_inverse(n, alpha, beta, tau):
    """(I + tau A)^-1 for the closed snake's circulant A."""
    row = np.zeros(n)
    row[0] = 2 * alpha + 6 * beta
    row[1] = row[-1] = -alpha - 4 * beta
    row[2] = row[-2] = beta
    if n < 5:
        raise ImageError(f"a snake needs at least 5 points, got {n}")
    a = np.stack([np.roll(row, i) for i in range(n)])
    return np.linalg.inv(np.eye(n) + tau * a)


def _outward_normals(v):
    """Unit normals pointing out of the closed polygon, whichever way it runs."""
    t = np.roll(v, -1, axis=0) - np.roll(v, 1, axis=0)
    area2 = np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    n = np.stack([t[:, 1], -t[:, 0]], axis=1) * np.sign(area2)
    return n / np.maximum(np.hypot(n[:, 0], n[:, 1]), 1e-12)[:, None]


def snake(img, init, alpha: float = 0.05, beta: float = 0.05, tau: float = 1.0,
          sigma: float = 2.0, mu: float = 0.2, gvf_iterations: int = 200,
          iterations: int = 1000, force: float = 1.0, balloon: float = 0.0,
          resample_every: int = 20, tol: float = 1e-2,
          progress: Callable[[int, int], None] | None = None) -> np.ndarray:
    """The contour (n, 2) of (x, y) pixel points the snake `init` settles into on `img`.

    `force` scales the GVF (normalised to unit maximum); `balloon` adds Cohen's pressure
    along the normal (> 0 inflates, < 0 shrinks: pulls a snake started far outside an
    object in, past the GVF's reach, until an edge stronger than it stops it). The
    points are re-spaced along the curve every `resample_every` steps; it stops when no
    point moves more than `tol` pixels in a step.
    """
    a = _grey(img)
    v = np.asarray(init, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 2:
        raise ImageError(f"a contour is an (n, 2) array of (x, y) points, got {v.shape}")
    if not np.isfinite(balloon):
        raise ImageError(f"snake balloon must be a finite number, got {balloon}")
    for name, val in (("alpha", alpha), ("beta", beta), ("tau", tau), ("force", force)):
        if not (np.isfinite(val) and val >= 0) or (name == "tau" and val == 0):
            raise ImageError(f"snake {name} must be a finite number >= 0, got {val}")
    u, w = gvf(edge_map(a, sigma), mu, gvf_iterations)
    top = np.hypot(u, w).max()
    if top > 0:
        u, w = u / top * force, w / top * force
    inv = _internal_inverse(len(v), alpha, beta, tau)
    h, wd = a.shape
    for it in range(int(iterations)):
        coords = [v[:, 1], v[:, 0]]
        fx = ndimage.map_coordinates(u, coords, order=1, mode="nearest")
        fy = ndimage.map_coordinates(w, coords, order=1, mode="nearest")
        ext = np.stack([fx, fy], axis=1)
        if balloon:
            ext += balloon * _outward_normals(v)
        new = inv @ (v + tau * ext)
        new[:, 0] = np.clip(new[:, 0], 0, wd - 1)
        new[:, 1] = np.clip(new[:, 1], 0, h - 1)
        moved = np.abs(new - v).max()  # before re-spacing, which slides points along
        if resample_every and (it + 1) % resample_every == 0:
            new = resample(new)
        v = new
        if progress is not None:
            progress(it + 1, int(iterations))
        if moved < tol:
            break
    return v
