"""Bark and leaves: rough, ridged bark (a bump map of turbulence stretched along the
trunk, y) and leaf greens with veins of noise."""

from fray.expr import noise
from fray.scene.materials import Material
from fray.textures import color_map, scaled, turbulence

from . import material, missing


def _ridges(x, y, z):
    """Bark furrows: turbulence squashed along y (the trunk axis)."""
    return turbulence(6.0 * x, 0.8 * y, 6.0 * z, octaves=4)


def _bark(stops, amount=0.08):
    colour = color_map(_ridges, stops, smooth=True)
    return Material(color=colour, specular=0.05, shininess=10.0, bump=(_ridges, amount))


@material
def Bark():
    """Dark brown furrowed bark (oak-like), bump-mapped ridges."""
    return _bark([(0.0, (0.08, 0.05, 0.03)), (0.5, (0.22, 0.14, 0.08)),
                  (1.0, (0.32, 0.22, 0.14))])


@material
def Birch_Bark():
    """White birch bark with dark horizontal lenticels."""

    def marks(x, y, z):
        return noise(3.0 * x, 25.0 * y, 3.0 * z) * 0.5 + 0.5

    colour = color_map(marks, [(0.0, (0.85, 0.84, 0.80)), (0.72, (0.80, 0.78, 0.74)),
                               (0.8, (0.10, 0.09, 0.08)), (1.0, (0.05, 0.05, 0.05))])
    return Material(color=colour, specular=0.05, bump=(marks, 0.01))


@material
def Leaf_Green():
    """Fresh leaf green, slightly waxy, with faint veins."""

    def veins(x, y, z):
        return noise(8.0 * x, 8.0 * y, 8.0 * z) * 0.5 + 0.5

    colour = color_map(veins, [(0.0, (0.10, 0.35, 0.06)), (1.0, (0.20, 0.55, 0.10))],
                       smooth=True)
    return Material(color=colour, specular=0.25, shininess=40.0)


@material
def Autumn_Leaf():
    """Autumn leaf: blotches of red, orange and yellow."""

    def blotches(x, y, z):
        return noise(3.0 * x, 3.0 * y, 3.0 * z) * 0.5 + 0.5

    colour = color_map(blotches, [(0.0, (0.55, 0.06, 0.02)), (0.5, (0.85, 0.35, 0.05)),
                                  (1.0, (0.90, 0.70, 0.10))], smooth=True)
    return Material(color=colour, specular=0.1)


@material
def Moss():
    """Moss: mottled dark and yellow greens, matte."""
    colour = scaled(color_map(lambda x, y, z: turbulence(x, y, z, octaves=4),
                              [(0.0, (0.04, 0.12, 0.02)), (0.5, (0.15, 0.30, 0.05)),
                               (1.0, (0.35, 0.42, 0.10))], smooth=True), 0.1)
    return Material(color=colour)


__getattr__ = missing(__name__, globals())
