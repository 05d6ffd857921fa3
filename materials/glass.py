"""Glass, after POV-Ray's glass.inc: clear and tinted (the colour tints the light that
passes through; Fresnel-weighted reflection and refraction)."""

from fray.expr import noise
from fray.scene.materials import glass as _glass

from . import material, missing


@material
def Clear_Glass():
    """Clear window glass, ior 1.5."""
    return _glass(1.5)


@material
def Crystal():
    """Lead crystal: ior 1.65, a little more sparkle."""
    return _glass(1.65)


@material
def Green_Glass():
    """Bottle-green tinted glass."""
    return _glass(1.5, (0.55, 0.9, 0.6))


@material
def Blue_Glass():
    """Cobalt-blue tinted glass."""
    return _glass(1.5, (0.45, 0.6, 0.95))


@material
def Ruby_Glass():
    """Deep red tinted glass."""
    return _glass(1.52, (0.95, 0.3, 0.3))


@material
def Amber_Glass():
    """Amber (brown-orange) tinted glass."""
    return _glass(1.5, (0.95, 0.7, 0.35))


@material
def Frosted_Glass():
    """Frosted glass: clear glass whose surface is roughened by a fine noise bump (and,
    under the path integrator, a GGX roughness of 0.4)."""
    from dataclasses import replace

    return replace(_glass(1.5), bump=(lambda x, y, z: noise(60 * x, 60 * y, 60 * z), 0.01),
                   roughness=0.4)


__getattr__ = missing(__name__, globals())
