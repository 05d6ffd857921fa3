"""A gallery of procedural textures (fray.textures): eleven spheres, each wearing a
pattern through a colour map, a library material, a blend of two textures by a
pattern, or a bump map (the normal tilted by the gradient of a scalar texture)."""

import fray
from fray.geometry.primitives import plane, sphere
from fray.materials.stones import Brown_Agate, Grey_Granite, White_Marble
from fray.materials.woods import T_Wood7
from fray.textures import (
    blend,
    bricks,
    cells,
    checker,
    color_map,
    leopard,
    onion,
    radial,
    ripples,
    scaled,
    translated,
    waves,
)


def _mat(tex, **kw):
    return fray.Material(color=tex, specular=kw.pop("specular", 0.3), **kw)


def materials():
    """The gallery's materials, left to right, back row first."""
    brick = scaled(color_map(lambda x, y, z: bricks(x, y, z, mortar=0.4),
                             [(0.0, (0.55, 0.16, 0.08)), (1.0, (0.8, 0.78, 0.72))]), 0.12)
    spots = scaled(color_map(leopard, [(0.0, (0.85, 0.6, 0.2)), (0.3, (0.8, 0.55, 0.18)),
                                       (0.6, (0.1, 0.06, 0.03))]), 0.08)
    rings = translated(scaled(color_map(onion, [(0.0, (0.9, 0.9, 0.3)), (0.5, (0.2, 0.5, 0.8)),
                                                (1.0, (0.9, 0.9, 0.3))], smooth=True), 0.3),
                       (0.5, 0.9, 0.3))  # off-centre: onion is constant on a centred sphere
    rainbow = color_map(radial, [(0.0, (0.9, 0.1, 0.1)), (0.33, (0.1, 0.8, 0.1)),
                                 (0.67, (0.1, 0.2, 0.9)), (1.0, (0.9, 0.1, 0.1))])
    cellular = scaled(color_map(cells, [(0.0, (0.05, 0.05, 0.1)), (0.5, (0.3, 0.6, 0.8)),
                                        (1.0, (0.9, 0.95, 1.0))]), 0.3)
    tiles = scaled(color_map(checker, [(0.0, (0.9, 0.9, 0.85)), (1.0, (0.1, 0.3, 0.6))]), 0.25)
    mixed = blend(lambda x, y, z: ripples(x + 1.0, y, z, frequency=1.5), tiles, T_Wood7.color)
    water = fray.Material(color=(0.15, 0.35, 0.6), specular=0.8, shininess=200.0,
                          reflection=0.15,
                          bump=(lambda x, y, z: waves(3 * x + 2.5, 3 * y - 1.0, 3 * z + 1.5), 0.1))
    return [("T_Wood7", T_Wood7), ("White_Marble", White_Marble),
            ("Grey_Granite", Grey_Granite), ("Brown_Agate", Brown_Agate),
            ("bricks", _mat(brick, specular=0.05)), ("leopard", _mat(spots)),
            ("onion", _mat(rings)), ("radial", _mat(rainbow)),
            ("cells", _mat(cellular)), ("ripples blend", _mat(mixed)), ("waves bump", water)]


def scene(columns=6):
    objs = []
    for k, (name, mat) in enumerate(materials()):
        row, col = divmod(k, columns)
        x = 1.75 * (col - (columns - 1) / 2) + 0.875 * row
        z = -2.0 * row
        objs.append(fray.obj(sphere((0.0, 0.0, 0.0), 0.75, segments=96, rings=48), mat,
                             name=name).rotate((0, 1, 0), 25.0 * k).translate((x, 0.75, z)))
    ground = fray.obj(plane(size=200.0), fray.matte((0.7, 0.68, 0.64)), name="ground")
    return fray.Scene(
        camera=fray.look_at((0.0, 4.6, 7.6), (0.0, 0.7, -1.0), fov=52),
        objects=[ground, *objs],
        lights=[fray.sphere_light((-5.0, 9.0, 6.0), 0.8, intensity=120.0, samples=4),
                fray.point_light((6.0, 4.0, 5.0), intensity=25.0)],
        background=fray.Sky((0.85, 0.87, 0.92), (0.4, 0.55, 0.85)),
        ambient=(0.12, 0.12, 0.13),
    )
