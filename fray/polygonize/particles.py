"""Particles spread evenly over F = 0: Witkin and Heckbert (1994), the paper's "force field".

Particles start on a coarse polygonization (area-weighted), then repeat: a
Gaussian repulsion from their neighbours, moved in the tangent plane;
Newton steps back onto F = 0 along the exact gradient; and each particle's
radius sigma adapted so that its energy tends to the desired value, which is
what makes the spacing even where the density was not.  Their count is fixed
(no fission or death): the user asks for N.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fray.expr.kernels import eval_points

from .particle_kernels import bucket, nearest, repulse

__all__ = ["Particles", "spread", "particles", "project", "nearest_spacing"]

_DESIRED_ENERGY = 0.8  # Witkin and Heckbert's E-hat, in units of the kernel's height


@dataclass(frozen=True, eq=False)
class Particles:
    points: np.ndarray  # (n, 3) on F = 0
    normals: np.ndarray  # (n, 3) unit, outward
    radii: np.ndarray  # (n,) the adapted sigma
    residual: float  # max |F| / |grad F| at the end: the distance to the surface


def _field_and_grad(tape, gtape, p):
    return eval_points(tape, p.T)[0], eval_points(gtape, p.T).T


def project(tape, gtape, p, steps=4):
    """Newton steps p -= F grad F / |grad F|^2 toward F = 0; returns (points, unit normals)."""
    for _ in range(steps):
        f, g = _field_and_grad(tape, gtape, p)
        g2 = (g * g).sum(axis=1)
        ok = np.isfinite(f) & (g2 > 1e-300)
        p = p - np.where(ok, f / np.where(ok, g2, 1.0), 0.0)[:, None] * g
    f, g = _field_and_grad(tape, gtape, p)
    norm = np.linalg.norm(g, axis=1)
    n = g / np.where(norm > 0, norm, 1.0)[:, None]
    return p, n, np.abs(f) / np.where(norm > 0, norm, np.inf)


def _seed_points(tape, gtape, bounds, n, rng, depth):
    from . import polygonize_tapes

    poly = polygonize_tapes(tape, gtape, bounds, depth)
    if poly.is_empty:
        from .octree import PolygonizeError

        raise PolygonizeError(f"particles: {poly.message}")
    v = poly.vertices[poly.faces]
    area = 0.5 * np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1)
    tri = rng.choice(len(area), size=n, p=area / area.sum())
    r1, r2 = rng.random(n), rng.random(n)
    s = np.sqrt(r1)
    w = np.stack([1 - s, s * (1 - r2), s * r2], -1)
    return (v[tri] * w[:, :, None]).sum(axis=1), float(area.sum())


def spread(tape, gtape, bounds, n, iterations=200, seed=0, depth=5, progress=None) -> Particles:
    """`n` particles evenly over the surface of the compiled field (value and gradient tapes)."""
    rng = np.random.default_rng(seed)
    p, area = _seed_points(tape, gtape, bounds, n, rng, depth)
    p, normal, _ = project(tape, gtape, p)
    spacing = np.sqrt(area / n)  # of a hexagonal packing, up to a constant
    sigma = np.full(n, 0.5 * spacing)
    lo = np.asarray(bounds[0], dtype=np.float64) - spacing
    hi = np.asarray(bounds[1], dtype=np.float64) + spacing
    vel, energy, dsig = np.empty((n, 3)), np.empty(n), np.empty(n)
    for it in range(iterations):
        cell = max(3.0 * sigma.max(), 1e-9 * float((hi - lo).max()))
        dims = np.maximum(np.ceil((hi - lo) / cell), 1).astype(np.int64)
        order, start = bucket(p, lo, cell, dims)
        repulse(p, sigma, lo, cell, dims, order, start, vel, energy, dsig)
        vel -= (vel * normal).sum(axis=1)[:, None] * normal  # stay in the tangent plane
        step = 0.25 * vel
        # no particle moves further than a fraction of its radius in one step
        length = np.linalg.norm(step, axis=1)
        step *= np.minimum(1.0, 0.5 * sigma / np.maximum(length, 1e-300))[:, None]
        p, normal, _ = project(tape, gtape, p + step, steps=2)
        # sigma toward the desired energy (Newton on E_i(sigma_i)), at most 10 % a step
        with np.errstate(divide="ignore", invalid="ignore"):
            ds = -(energy - _DESIRED_ENERGY) / np.where(dsig > 0, dsig, np.inf)
        ds = np.clip(np.nan_to_num(ds), -0.1 * sigma, 0.1 * sigma)
        if it < iterations - 1:
            sigma = np.clip(sigma + ds, 0.1 * spacing, 2.0 * spacing)
        if progress is not None:
            progress()
    p, normal, dist = project(tape, gtape, p)
    return Particles(p, normal, sigma, float(dist.max()) if n else 0.0)


def particles(field, n, iterations=200, seed=0, bounds=None) -> Particles:
    """`n` Witkin-Heckbert particles on F = 0 of a Field, a function or an Expr."""
    from fray.expr import compile_tape, gradient

    from . import field_expr

    expr, own, name = field_expr(field)
    bounds = bounds or own
    if bounds is None:
        from fray.fields import derive_bounds

        bounds = derive_bounds(expr, name=name)
    return spread(compile_tape([expr]), compile_tape(gradient(expr)), bounds, n, iterations,
                  seed)


def nearest_spacing(points) -> np.ndarray:
    """Distance from each point to its nearest other point (exact: the grid grows until the
    nearest found is within one cell)."""
    p = np.asarray(points, dtype=np.float64)
    if len(p) < 2:
        return np.full(len(p), np.inf)
    lo, hi = p.min(axis=0), p.max(axis=0)
    cell = float((hi - lo).max()) / max(1.0, len(p) ** (1 / 3)) + 1e-12
    while True:
        dims = np.maximum(np.ceil((hi - lo) / cell), 1).astype(np.int64) + 1
        order, start = bucket(p, lo, cell, dims)
        d = nearest(p, lo, cell, dims, order, start)
        if (d <= cell).all():
            return d
        cell *= 2.0
