"""Plastics: Lambert colour with a white Blinn-Phong highlight, glossy or satin."""

from fray.scene.materials import plastic
from fray.textures import checker, color_map, scaled

from . import material, missing


@material
def Red_Plastic():
    """Glossy red plastic."""
    return plastic((0.8, 0.08, 0.06), 0.6, 90.0)


@material
def Blue_Plastic():
    """Glossy blue plastic."""
    return plastic((0.08, 0.2, 0.8), 0.6, 90.0)


@material
def Yellow_Plastic():
    """Glossy yellow plastic."""
    return plastic((0.9, 0.75, 0.08), 0.6, 90.0)


@material
def White_Plastic():
    """Satin white plastic."""
    return plastic((0.85, 0.85, 0.85), 0.3, 30.0)


@material
def Black_Plastic():
    """Glossy black plastic: almost all highlight."""
    return plastic((0.03, 0.03, 0.03), 0.7, 120.0)


@material
def Checker_Plastic():
    """Red and white checker plastic (a checker colour map, 4 squares per unit)."""
    tex = scaled(color_map(checker, [(0.0, (0.85, 0.85, 0.85)), (1.0, (0.8, 0.08, 0.06))]),
                 0.25)
    return plastic(tex, 0.5, 80.0)


__getattr__ = missing(__name__, globals())
