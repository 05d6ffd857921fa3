"""Image statistics of every bundled scene, and one minimal scene per cause of a speckle.

A speckle is a pixel darker than half of each of its eight neighbours (all brighter
than 0.2) on one continuous surface: the same object in the whole 3x3 block and depths
within 2% of the pixel's, so a silhouette or a contact shadow seen across an object
boundary does not count. The normal AOV is deliberately not used to excuse a pixel: the
sea-shell's seam dots sit on a crease, where normals in the 3x3 block differ by up to
106 degrees, so a normal test would hide exactly that defect (a real dark crease is a
line, whose pixels are not darker than all their neighbours). A hit pixel of
exactly zero radiance is a hole in the image (a lit scene has an environment and ambient
light everywhere). The minimal scenes isolate the causes of issue 14: a mirror sphere
seen edge-on (reflected rays below the facet), a coarse smooth-shaded sphere under a
grazing light (the shadow terminator), and a crease between two tubes in a large scene
(a scene-sized ray offset pushes shadow rays into the neighbour).
"""

import numpy as np
import pytest

import fray
from fray.geometry.primitives import plane, sphere
from fray.scene.loader import list_scenes, load_scene

W, H = 320, 240
# Real one-pixel features allowed per this many pixels: hairline shadows of a sheet or a
# thin tube seen edge-on from a light (surfaces' Coons patch, the knot's tube on the
# floor) and a reflected silhouette in the mirror sphere, each checked by tracing it.
PIXELS_PER_REAL_DOT = 100_000
SCENES = [name for name, _ in list_scenes()]
# Scenes with geometry thinner than a pixel at W x H: at 1 spp the fern's twigs cast
# shadows on the floor as isolated dark dots (each traced: the shadow ray really meets a
# cone). They are checked at (w, h, spp) where a pixel averages enough samples.
SUBPIXEL = {"fern": (160, 120, 16)}


def _neighbours(a):
    """(8, H, W) stack of each pixel's eight neighbours (edges repeated)."""
    h, w = a.shape[:2]
    pad = np.pad(a, [(1, 1), (1, 1)] + [(0, 0)] * (a.ndim - 2), mode="edge")
    return np.stack([pad[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
                     for dy in (-1, 0, 1) for dx in (-1, 0, 1) if (dy, dx) != (0, 0)])


def speckles(img):
    """Mask of isolated dark pixels on continuous surfaces, and of zero-radiance hits."""
    lum = img.beauty.mean(axis=2)
    obj = img["object_id"]
    depth = img["depth"]
    nb = _neighbours(lum)
    dark = (lum[None] < 0.5 * nb).all(0) & (nb > 0.2).all(0)
    same = (_neighbours(obj) == obj[None]).all(0) & (obj >= 0)
    with np.errstate(invalid="ignore"):
        flat = (np.abs(_neighbours(depth) - depth[None]) <= 0.02 * depth[None]).all(0)
    zero = (obj >= 0) & (img.beauty.max(axis=2) <= 0.0)
    return dark & same & flat, zero


def _where(mask):
    return list(zip(*np.nonzero(mask), strict=True))[:10]


@pytest.mark.parametrize("name", SCENES)
def test_bundled_scene_has_no_speckles_or_holes(name):
    scene, _ = load_scene(name)
    w, h, spp = SUBPIXEL.get(name, (W, H, 1))
    # Whitted for every scene: a path-traced sample of zero radiance (a path that ended
    # dark) is an estimate, not a hole; the geometry's flaws show in either integrator
    img = fray.render(scene, w, h, spp=spp, seed=0, integrator="whitted")
    dark, zero = speckles(img)
    assert not zero.any(), f"{name}: zero-radiance hits at {_where(zero)}"
    allowed = max(1, w * h // PIXELS_PER_REAL_DOT)
    assert dark.sum() <= allowed, f"{name}: isolated dark pixels at {_where(dark)}"


def _sky():
    return fray.Sky((0.85, 0.88, 0.95), (0.35, 0.5, 0.85))


def test_mirror_sphere_rim_reflects_the_sky():
    """Seen edge-on, a coarse mirror sphere's rim reflects about smooth normals that point
    below its facets; every rim pixel must still show the (bright) sky, never a hole."""
    ball = fray.obj(sphere((0.0, 0.0, 0.0), 1.0, segments=24, rings=12), fray.mirror(1.0))
    scene = fray.Scene(camera=fray.look_at((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), fov=35),
                       objects=[ball], lights=[], background=_sky(), ambient=(0, 0, 0))
    img = fray.render(scene, 160, 120, spp=1, seed=0)
    hit = img["object_id"] >= 0
    assert hit.sum() > 1000
    lum = img.beauty.mean(axis=2)
    assert lum[hit].min() > 0.3, f"dark mirror pixels at {_where(hit & (lum <= 0.3))}"


def test_low_poly_sphere_has_no_shadow_terminator():
    """A smooth-shaded 12 x 6 sphere lit from the side: only the sphere can shadow itself,
    and where its smooth normal faces the light it must be lit (no facet-shaped shadows)."""
    to_light = (1.0, 0.15, 0.0)
    ball = fray.obj(sphere((0.0, 0.0, 0.0), 1.0, segments=12, rings=6), fray.matte((0.8,) * 3))
    scene = fray.Scene(camera=fray.look_at((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), fov=35),
                       objects=[ball],
                       lights=[fray.directional_light(tuple(-c for c in to_light),
                                                      intensity=2.0)],
                       background=fray.Sky.constant((0.0, 0.0, 0.0)), ambient=(0, 0, 0))
    img = fray.render(scene, 160, 120, spp=1, seed=0)
    cos = img["normal"] @ (np.asarray(to_light) / np.linalg.norm(to_light))
    facing = (img["object_id"] >= 0) & (cos > 0.05)
    dark = facing & (img.beauty.mean(axis=2) <= 1e-4)  # no ambient: dark = shadowed
    assert np.count_nonzero(facing) > 3000
    assert not dark.any(), f"{dark.sum()} light-facing pixels in shadow, e.g. {_where(dark)}"


def test_crease_between_tubes_in_a_large_scene_is_clean():
    """Two overlapping spheres meet in a sharp concave crease (normals 128 degrees apart),
    seen close up; lit from straight above, no point of their upper halves is shadowed
    (the other sphere lies below it). A 400-unit floor makes a scene-scaled ray offset
    wide enough to cross from one sphere into the other at the crease, which shows as a
    dark seam (the sea-shell's)."""
    floor = fray.obj(plane(size=400.0), fray.matte((0.5, 0.5, 0.5)))
    a = fray.obj(sphere((-0.9, 1.0, 0.0), 1.0, segments=96, rings=48), fray.matte((0.8,) * 3))
    b = fray.obj(sphere((0.9, 1.0, 0.0), 1.0, segments=96, rings=48), fray.matte((0.8,) * 3))
    scene = fray.Scene(camera=fray.look_at((0.0, 3.0, 1.2), (0.0, 1.44, 0.0), fov=12),
                       objects=[floor, a, b],
                       lights=[fray.directional_light((0.0, -1.0, 0.0), intensity=2.0)],
                       background=_sky(), ambient=(0, 0, 0))
    img = fray.render(scene, 160, 120, spp=1, seed=0)
    on = img["object_id"] >= 1
    up = on & (img["normal"][..., 1] > 0.2)
    lum = img.beauty.mean(axis=2)
    shadowed = up & (lum < 0.05)
    assert np.count_nonzero(up) > 15000
    assert not shadowed.any(), f"{shadowed.sum()} shadowed pixels, e.g. {_where(shadowed)}"
