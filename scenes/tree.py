"""Fig. 2 of the paper: Rectree, the recursive tree. Each call draws a wooden cone
(T_Wood7, like the POV-Ray macro) and four smaller trees rotated about z by 30 +- 10
degrees and spread about y at 40, 130, 220, 310 degrees (+- 20), stacked at heights
1, 0.8, 0.75, 0.667 of the branch; at depth `imax` a leaf triangle instead. Seeded,
so the same seed grows the same tree; POV-Ray's `rand(S)` is numpy's generator here."""

import numpy as np

import fray
from fray.geometry.primitives import cone, plane, triangle
from fray.materials.nature import Leaf_Green
from fray.materials.woods import T_Wood7
from fray.textures import color_map, scaled, turbulence

SPREAD = ((40.0, 1.0), (130.0, 0.8), (220.0, 0.75), (310.0, 0.667))  # Obj(a, c)


def rectree(i, length, radius, rng, imax, r, w):
    """The Rectree macro as a function: a Group for level i of imax."""
    length1, radius1 = length * r, radius * w
    if i >= imax:
        leaf = triangle((0.0, 0.0, 0.0), (1.0, 0.0, 1.0), (-1.0, 1.0, 0.0), name="leaf")
        return fray.obj(leaf, Leaf_Green, name="leaf").scale(22.0 * radius1)
    rand = 2.0 * rng.random() - 1.0
    tilt = 30.0 + 10.0 * rand
    branch = fray.obj(cone((0.0, 0.0, 0.0), radius, (0.0, length1, 0.0), radius1,
                           segments=14, caps=False), T_Wood7, name=f"branch {i}")
    kids = [rectree(i + 1, length1, radius1, rng, imax, r, w)
            .rotate((0.0, 0.0, 1.0), tilt).rotate((0.0, 1.0, 0.0), a + 20.0 * rand)
            .translate((0.0, c * length1, 0.0)) for a, c in SPREAD]
    return fray.group(branch, *kids)


def scene(imax=5, seed=3, length=3.2, radius=0.28, r=0.72, w=0.62):
    rng = np.random.default_rng(seed)
    tree = rectree(0, length, radius, rng, imax, r, w)
    soil = color_map(lambda x, y, z: turbulence(x, y, z, octaves=4),
                     [(0.0, (0.20, 0.30, 0.08)), (0.6, (0.28, 0.36, 0.10)),
                      (1.0, (0.36, 0.30, 0.16))], smooth=True)
    ground = fray.obj(plane(size=200.0), fray.Material(color=scaled(soil, 1.5)),
                      name="ground")
    return fray.Scene(
        camera=fray.look_at((0.0, 3.4, 10.5), (0.0, 2.9, 0.0), fov=42),
        objects=[ground, tree],
        lights=[fray.sphere_light((-6.0, 10.0, 7.0), 0.8, intensity=150.0, samples=4),
                fray.point_light((6.0, 5.0, 6.0), intensity=30.0)],
        background=fray.Sky((0.85, 0.88, 0.93), (0.35, 0.52, 0.85)),
        ambient=(0.14, 0.15, 0.16),
    )
