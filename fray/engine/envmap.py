"""Environment map -> the tables its kernels read (`envmap_kernels`), and the background
kernel an integrator adds to rays that leave the scene.

Importance sampling, as pbrt-v4's ImageInfiniteLight on a lat-long map: pixel (r, c)
is drawn with probability proportional to its mean radiance times sin theta of its row
(the solid angle a lat-long pixel covers), by a marginal cdf over rows and a conditional
cdf over the columns of each row; within the pixel (u, v) is uniform. The density in
(u, v) is pdf[r, c] = weight / mean weight, and in solid angle pdf / (2 pi^2 sin theta).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..scene.environment import Environment
from .envmap_kernels import add_env
from .kernels import add_sky

__all__ = ["EnvTables", "tables", "mean_radiance", "background", "NO_ENV"]


class EnvTables(NamedTuple):
    rgb: np.ndarray  # (H, W, 3) float64 radiance, strength included
    pdf: np.ndarray  # (H, W) density in (u, v)
    marginal: np.ndarray  # (H + 1,) cdf of the rows
    conditional: np.ndarray  # (H, W + 1) cdf of the columns, per row
    rotation: np.ndarray  # (cos, sin) of the rotation about +y


def _cdf(weights):
    """Cumulative distribution (last axis, a leading 0, ending at exactly 1); uniform where
    a row's weights sum to 0."""
    w = np.asarray(weights, dtype=np.float64)
    c = np.concatenate([np.zeros(w.shape[:-1] + (1,)), np.cumsum(w, axis=-1)], axis=-1)
    total = c[..., -1:]
    flat = np.broadcast_to(np.linspace(0.0, 1.0, w.shape[-1] + 1), c.shape)
    out = np.where(total > 0, c / np.where(total > 0, total, 1.0), flat)
    out[..., -1] = 1.0
    return out


def _row_sin(h):
    return np.sin((np.arange(h) + 0.5) * np.pi / h)


def tables(env: Environment) -> EnvTables:
    """The sampling tables of an environment map."""
    rgb = np.ascontiguousarray(env.pixels, dtype=np.float64) * env.strength
    h, w, _ = rgb.shape
    weight = rgb.mean(axis=2) * _row_sin(h)[:, None]
    mean = weight.mean()
    if mean > 0:
        pdf = weight / mean
        marginal = _cdf(weight.sum(axis=1))
        conditional = _cdf(weight)
    else:  # a black map: never sampled (its power is 0), but keep the tables valid
        pdf = np.ones((h, w))
        marginal, conditional = _cdf(np.ones(h)), _cdf(np.ones((h, w)))
    a = np.radians(env.rotation)
    return EnvTables(rgb, np.ascontiguousarray(pdf), marginal, np.ascontiguousarray(conditional),
                     np.array([np.cos(a), np.sin(a)]))


def mean_radiance(t: EnvTables) -> np.ndarray:
    """Radiance (3,) averaged over the sphere of directions (solid-angle weighted)."""
    s = _row_sin(t.rgb.shape[0])
    return (t.rgb * s[:, None, None]).sum(axis=(0, 1)) / (s.sum() * t.rgb.shape[1])


# What kernels get where a scene has no map: tables of one black pixel (one array type
# for every call, so one compile).
NO_ENV = tables(Environment(np.zeros((1, 1, 3), dtype=np.float32)))


def background(built, scene):
    """(kernel, extra args) adding the background to missed rays: `kernels.add_sky` with
    the sky's colours, or `envmap_kernels.add_env` with the map's tables. Both are called
    as kernel(a, b, radiance, sample_id, weight, dirs, obj, *extra)."""
    if built.environment is not None:
        return add_env, (built.environment,)
    bg = scene.background
    return add_sky, (np.asarray(bg.horizon, dtype=np.float64),
                     np.asarray(bg.zenith, dtype=np.float64))
