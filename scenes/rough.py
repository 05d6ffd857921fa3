"""Rough metal and glass for the path integrator (the scene's default; `fray render rough`):
gold balls in front and glass balls behind, roughness 0, 0.15, 0.3, 0.5, 0.8 from left
to right (GGX, alpha = roughness^2), on a checker floor under a square light and a sky.
`--integrator whitted` ignores roughness and shows them all polished."""

import fray
from fray.geometry.primitives import plane, sphere
from fray.textures import checker, color_map

ROUGHNESS = (0.0, 0.15, 0.3, 0.5, 0.8)


def scene():
    floor = fray.Material(color=color_map(checker, [(0.0, (0.7, 0.7, 0.7)),
                                                    (1.0, (0.25, 0.25, 0.28))]))
    objs = [fray.obj(plane(), floor, name="floor")]
    for i, r in enumerate(ROUGHNESS):
        x = 1.1 * (i - 2)
        gold = fray.Material(color=(1.0, 0.71, 0.29), diffuse=0.0, specular=0.8,
                             shininess=200.0, reflection=1.0, metallic=True, roughness=r)
        glass = fray.Material(diffuse=0.0, specular=0.8, shininess=400.0, transmission=1.0,
                              ior=1.5, ambient=0.0, roughness=r)
        objs.append(fray.obj(sphere((x, 0.45, 0.9), 0.45), gold, name=f"gold {r}"))
        objs.append(fray.obj(sphere((x, 0.45, -0.7), 0.45), glass, name=f"glass {r}"))
    return fray.Scene(
        camera=fray.look_at((0.0, 3.4, 5.4), (0.0, 0.2, 0.1), fov=40),
        objects=objs,
        lights=[fray.rect_light((-1.5, 4.0, 1.0), (3.0, 0, 0), (0, 0, 2.0), intensity=14.0)],
        background=fray.Sky((0.55, 0.6, 0.7), (0.15, 0.2, 0.35)),
        max_depth=8,
        integrator="path",  # roughness is the path integrator's: `fray render rough`
    )
