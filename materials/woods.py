"""Woods, after POV-Ray's woods.inc: ring patterns with turbulence through colour maps.

Rings run about the object's y axis (fray scenes are y-up, so a trunk or a branch
modelled along y shows its grain lengthwise; POV-Ray's wood pattern rings about z).
The ring spacing is `1 / rings` units; transform the object, not the texture, and the
grain moves with it (textures are in object space).
"""

from fray.scene.materials import Material
from fray.textures import color_map, layer, noise3, scaled, wood

from . import material, missing


def _grain(stops, rings, turbulence, stretch=4.0, seed=0):
    """A colour texture: wood rings about y, `rings` per unit, slightly stretched along
    the grain and warped by `turbulence`."""

    def pattern(x, y, z):
        return wood(x, z, y / stretch, turbulence=turbulence, seed=seed)

    return scaled(color_map(pattern, stops, smooth=True), 1.0 / rings)


def _wood(stops, rings=6.0, turbulence=0.06, specular=0.15, shininess=30.0, seed=0,
          fibres=0.0):
    colour = _grain(stops, rings, turbulence, seed=seed)
    if fibres:
        dark = tuple(0.55 * c for c in stops[-1][1])

        def streaks(x, y, z):
            return fibres * (0.5 + 0.5 * noise3(40.0 * x, 1.5 * y, 40.0 * z, seed + 5))

        colour = layer(colour, dark, streaks)
    return Material(color=colour, specular=specular, shininess=shininess)


@material
def T_Wood7():
    """Close to POV-Ray's T_Wood7: a warm, medium golden-brown wood with soft dark
    rings and fine streaks (the paper's Rectree branches wear it)."""
    return _wood([(0.0, (0.52, 0.27, 0.11)), (0.45, (0.45, 0.22, 0.08)),
                  (0.8, (0.30, 0.13, 0.04)), (1.0, (0.22, 0.09, 0.03))],
                 rings=7.0, turbulence=0.05, fibres=0.5, seed=7)


@material
def T_Wood1():
    """Light pale wood with thin reddish rings (POV-Ray's T_Wood1 palette)."""
    return _wood([(0.0, (0.85, 0.60, 0.35)), (0.7, (0.78, 0.50, 0.28)),
                  (1.0, (0.55, 0.28, 0.13))], rings=5.0, seed=1)


@material
def T_Wood2():
    """Dark brown wood with strong, wavy rings."""
    return _wood([(0.0, (0.35, 0.17, 0.07)), (0.6, (0.25, 0.11, 0.04)),
                  (1.0, (0.12, 0.05, 0.02))], rings=8.0, turbulence=0.12, seed=2)


@material
def T_Wood3():
    """Reddish-orange wood, tight rings, slightly glossy."""
    return _wood([(0.0, (0.70, 0.32, 0.12)), (0.5, (0.60, 0.24, 0.08)),
                  (1.0, (0.38, 0.12, 0.04))], rings=10.0, specular=0.3, seed=3)


@material
def Oak():
    """Oak: light tan with broad, irregular darker rings and streaks."""
    return _wood([(0.0, (0.72, 0.52, 0.30)), (0.6, (0.62, 0.42, 0.22)),
                  (1.0, (0.40, 0.25, 0.11))], rings=4.0, turbulence=0.15, fibres=0.6,
                 seed=11)


@material
def Pine():
    """Pine: pale yellow wood with distinct orange-brown late-wood rings."""
    return _wood([(0.0, (0.90, 0.72, 0.45)), (0.75, (0.85, 0.65, 0.38)),
                  (1.0, (0.60, 0.32, 0.12))], rings=5.0, turbulence=0.08, seed=12)


@material
def Walnut():
    """Walnut: deep chocolate brown with subtle rings, satin finish."""
    return _wood([(0.0, (0.26, 0.15, 0.08)), (0.6, (0.20, 0.11, 0.06)),
                  (1.0, (0.10, 0.05, 0.03))], rings=6.0, specular=0.35, shininess=60.0,
                 seed=13)


@material
def Cherry():
    """Cherry: warm red-brown, fine rings, polished."""
    return _wood([(0.0, (0.60, 0.25, 0.12)), (0.6, (0.52, 0.20, 0.09)),
                  (1.0, (0.32, 0.11, 0.05))], rings=9.0, specular=0.45, shininess=80.0,
                 seed=14)


@material
def Mahogany():
    """Mahogany: dark red-brown with long swirling grain."""
    return _wood([(0.0, (0.42, 0.14, 0.07)), (0.6, (0.34, 0.10, 0.05)),
                  (1.0, (0.18, 0.05, 0.03))], rings=6.0, turbulence=0.2, specular=0.3,
                 seed=15)


@material
def Birch():
    """Birch wood (not the bark): near-white with faint yellowish rings."""
    return _wood([(0.0, (0.88, 0.80, 0.64)), (0.8, (0.84, 0.75, 0.58)),
                  (1.0, (0.70, 0.58, 0.40))], rings=5.0, turbulence=0.04, seed=16)


@material
def Ebony():
    """Ebony: almost black with faint brown rings, high polish."""
    return _wood([(0.0, (0.06, 0.04, 0.03)), (0.7, (0.05, 0.03, 0.02)),
                  (1.0, (0.12, 0.07, 0.04))], rings=8.0, specular=0.6, shininess=120.0,
                 seed=17)


__getattr__ = missing(__name__, globals())
