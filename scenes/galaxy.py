"""The paper's Fig. 3: a galaxy of small objects, spiral-deformed.

A seeded random disc of spheres (and a few ellipsoids) in several colours; each is
turned about the galaxy's axis by an angle that grows with its distance from the
centre, which winds the random arms into a spiral, as the paper's rotation whose
angle depends on the radius. ``count`` goes to 1,000,000: each object is one row of
the quadric table.
"""

import numpy as np

import fray
from fray.shapes import sphere

COLOURS = [(1.0, 0.85, 0.55), (0.55, 0.7, 1.0), (1.0, 0.45, 0.35), (0.95, 0.95, 0.95)]


def stars(count, seed, arms=3, twist=540.0):
    """(centres (n, 3), radii (n,), colour index (n,)) of a spiral galaxy of radius 1."""
    rng = np.random.default_rng(seed)
    r = rng.gamma(2.0, 0.18, count).clip(0.02, 1.2)
    arm = rng.integers(0, arms, count)
    theta = 2 * np.pi * arm / arms + rng.normal(0.0, 0.35, count) / (0.3 + r)
    theta += np.radians(twist) * r  # the spiral: rotation angle grows with the radius
    height = rng.normal(0.0, 0.04, count) * np.exp(-2.0 * r)
    centres = np.stack([r * np.cos(theta), height, r * np.sin(theta)], axis=1)
    radii = 0.006 * rng.uniform(0.6, 1.4, count) * (20000.0 / max(count, 1000)) ** (1 / 3)
    core = r < 0.25
    colour = np.where(core, 0, rng.integers(1, len(COLOURS), count))
    return centres, radii, colour


def scene(count=20000, seed=7):
    centres, radii, colour = stars(int(count), seed)
    mats = [fray.Material(color=c, diffuse=0.6, ambient=3.0, emission=tuple(0.6 * x for x in c))
            for c in COLOURS]
    # Python floats, not NumPy scalars: a million objects are built in a few seconds.
    objs = [fray.obj(sphere(c, r), mats[k])
            for c, r, k in zip(centres.tolist(), radii.tolist(), colour.tolist(), strict=True)]
    # A few ellipsoids: flattened spheres (a non-uniform scale takes the transform path).
    blobs = [fray.obj(sphere((0, 0, 0), 0.12), mats[0]).scale((1.0, 0.35, 1.0)),
             fray.obj(sphere((0, 0, 0), 0.05), mats[2]).scale((1.0, 0.4, 1.6))
             .translate((0.55, 0.0, -0.3))]
    return fray.Scene(
        camera=fray.look_at((0.0, 1.6, 2.2), (0.0, -0.05, 0.0), fov=42.0),
        objects=[fray.group(objs, name="galaxy"), fray.group(blobs, name="core")],
        lights=[fray.point_light((0.0, 3.0, 0.0), intensity=4.0)],
        background=fray.Sky((0.02, 0.02, 0.04), (0.0, 0.0, 0.01)),
        ambient=(0.12, 0.12, 0.14),
        max_depth=1,
    )
