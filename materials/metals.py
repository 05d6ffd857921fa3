"""Metals, after POV-Ray's metals.inc: polished gold, copper, chrome, brass, silver,
and brushed finishes whose fine scratches are a bump map of stretched noise (and, under
the path integrator, a GGX roughness)."""

from fray.expr import noise
from fray.scene.materials import Material

from . import material, missing


def _metal(color, reflection=0.75, specular=0.8, shininess=150.0, bump=None, roughness=0.0):
    return Material(color=color, diffuse=0.15, specular=specular, shininess=shininess,
                    reflection=reflection, metallic=True, bump=bump, roughness=roughness)


def _brushed(x, y, z):
    """Scratches along x: noise squashed 45x across them."""
    return noise(2.0 * x, 90.0 * y, 90.0 * z)


@material
def Gold():
    """Polished yellow gold."""
    return _metal((1.0, 0.71, 0.29))


@material
def Copper():
    """Polished copper."""
    return _metal((0.95, 0.50, 0.33))


@material
def Chrome():
    """Chrome: a bright, slightly blue-white mirror."""
    return _metal((0.95, 0.96, 0.98), reflection=0.9, shininess=400.0)


@material
def Brass():
    """Polished brass: greenish yellow."""
    return _metal((0.88, 0.73, 0.35), reflection=0.65)


@material
def Silver():
    """Polished silver."""
    return _metal((0.97, 0.96, 0.91), reflection=0.85, shininess=300.0)


@material
def Brushed_Aluminium():
    """Brushed aluminium: dull grey metal with fine scratches along x (a bump map)."""
    return _metal((0.91, 0.92, 0.92), reflection=0.45, specular=0.5, shininess=60.0,
                  bump=(_brushed, 0.0015), roughness=0.3)


@material
def Brushed_Steel():
    """Brushed stainless steel: darker, with scratches along x."""
    return _metal((0.66, 0.67, 0.68), reflection=0.5, specular=0.5, shininess=70.0,
                  bump=(_brushed, 0.0015), roughness=0.35)


__getattr__ = missing(__name__, globals())
