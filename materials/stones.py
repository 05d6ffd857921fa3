"""Stones, after POV-Ray's stones.inc: marbles (turbulent bands), granites (fractal
crystals), agate and slate (Worley cells), polished or honed."""

from fray.scene.materials import Material
from fray.textures import agate, color_map, crackle, granite, marble, scaled

from . import material, missing


def _stone(pattern, stops, scale=1.0, specular=0.4, shininess=90.0, reflection=0.0,
           smooth=True):
    return Material(color=scaled(color_map(pattern, stops, smooth=smooth), scale),
                    specular=specular, shininess=shininess, reflection=reflection)


@material
def White_Marble():
    """White Carrara marble: near-white with soft grey veins, polished."""
    return _stone(marble, [(0.0, (0.92, 0.92, 0.90)), (0.75, (0.85, 0.85, 0.84)),
                           (0.95, (0.45, 0.46, 0.48)), (1.0, (0.30, 0.31, 0.33))],
                  scale=0.6, reflection=0.05)


@material
def Red_Marble():
    """Rosso marble: deep red with cream veins."""
    return _stone(marble, [(0.0, (0.45, 0.06, 0.05)), (0.7, (0.55, 0.10, 0.07)),
                           (0.92, (0.85, 0.70, 0.60)), (1.0, (0.95, 0.88, 0.80))], scale=0.5)


@material
def Black_Marble():
    """Nero Marquina: black marble with thin white veins, high polish."""
    return _stone(marble, [(0.0, (0.03, 0.03, 0.035)), (0.85, (0.05, 0.05, 0.055)),
                           (0.97, (0.70, 0.70, 0.72)), (1.0, (0.85, 0.85, 0.86))],
                  scale=0.4, specular=0.7, shininess=200.0, reflection=0.1)


@material
def Green_Marble():
    """Verde marble: dark green with pale green veins."""
    return _stone(marble, [(0.0, (0.05, 0.20, 0.10)), (0.6, (0.08, 0.28, 0.14)),
                           (0.9, (0.55, 0.75, 0.60)), (1.0, (0.80, 0.90, 0.82))], scale=0.5)


@material
def Grey_Granite():
    """Grey granite: speckled black, white and grey crystals, honed."""
    return _stone(granite, [(0.0, (0.10, 0.10, 0.10)), (0.3, (0.35, 0.35, 0.36)),
                            (0.6, (0.60, 0.60, 0.62)), (1.0, (0.90, 0.90, 0.90))],
                  scale=0.6, specular=0.2, smooth=False)


@material
def Pink_Granite():
    """Pink granite: salmon feldspar with black and white flecks."""
    return _stone(granite, [(0.0, (0.08, 0.06, 0.06)), (0.35, (0.72, 0.42, 0.36)),
                            (0.7, (0.82, 0.55, 0.48)), (1.0, (0.95, 0.90, 0.88))],
                  scale=0.6, specular=0.25, smooth=False)


@material
def Brown_Agate():
    """Banded agate: translucent-looking brown and cream layers."""
    return _stone(agate, [(0.0, (0.35, 0.16, 0.06)), (0.5, (0.70, 0.45, 0.25)),
                          (1.0, (0.92, 0.85, 0.70))], scale=0.5, specular=0.5)


@material
def Slate():
    """Slate: blue-grey stone split into cells with darker cracks (Worley crackle)."""
    return _stone(crackle, [(0.0, (0.05, 0.05, 0.06)), (0.08, (0.20, 0.22, 0.25)),
                            (1.0, (0.32, 0.34, 0.38))], scale=0.35, specular=0.1)


__getattr__ = missing(__name__, globals())
