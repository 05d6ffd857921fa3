"""Materials: Lambert + Blinn-Phong, mirror reflection and Fresnel glass for the Whitted
integrator; the path integrator reads the same fields as BSDF lobes
(`engine.integrators.bsdf_kernels`), where `roughness` makes the coat, the mirror and
the glass rough (GGX, alpha = roughness^2); Whitted ignores `roughness`.

Every numeric field (and the colours) may be a constant or a texture: a function of the
object-space point (`fray.textures`), evaluated per hit by `fray.engine.texturing`.
`bump=(texture, amount)` tilts the shading normal by the gradient of a scalar texture
(exact, by the expression AD). This module holds the Material type and a few generic
presets (matte, plastic, mirror, metal, glass); the named library of POV-Ray-like
materials (woods, stones, metals, glass, plastics, nature) lives in the top-level
`materials/` folder, imported as `fray.materials.<family>`, and builds on these.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .values import MAX_BRIGHTNESS, check_colour, check_number

__all__ = ["Material", "TEXTURABLE", "matte", "plastic", "mirror", "metal", "glass"]

# the fields a texture may drive, with their channel counts
TEXTURABLE = {"color": 3, "diffuse": 1, "specular": 1, "shininess": 1, "reflection": 1,
              "transmission": 1, "ior": 1, "ambient": 1, "emission": 3, "roughness": 1}


@dataclass(frozen=True)
class Material:
    color: tuple = (0.8, 0.8, 0.8)  # albedo, linear RGB
    diffuse: float = 1.0
    specular: float = 0.0  # Blinn-Phong highlight strength
    shininess: float = 50.0
    reflection: float = 0.0  # mirror reflectance (tinted by color for metals)
    metallic: bool = False  # reflection tinted by color, no diffuse
    transmission: float = 0.0  # glass: Fresnel-weighted refraction
    ior: float = 1.5
    ambient: float = 1.0  # scales the scene's ambient light
    emission: tuple = (0.0, 0.0, 0.0)
    roughness: float = 0.0  # path integrator only: GGX alpha = roughness^2; 0 = smooth
    bump: tuple | None = None  # (scalar texture, amount): normal tilted by its gradient
    name: str = ""  # for error messages and swatch labels

    def __post_init__(self):
        """Refuse values that would render NaN, negative or unbounded light; a texture
        is checked when the scene is built (its channels) and clamped per hit."""
        what = f"material {self.name} " if self.name else "material "
        for name in ("color", "emission"):
            if not callable(getattr(self, name)):
                check_colour(getattr(self, name), what + name)
        for name in ("diffuse", "specular", "reflection", "transmission", "roughness"):
            if not callable(getattr(self, name)):
                check_number(getattr(self, name), what + name, 0.0, 1.0)
        if not callable(self.shininess):
            check_number(self.shininess, what + "shininess", 0.0, 1e6)
        if not callable(self.ior):
            check_number(self.ior, what + "ior", 0.0, 100.0, low_open=True)
        if not callable(self.ambient):
            check_number(self.ambient, what + "ambient", 0.0, MAX_BRIGHTNESS)
        if not isinstance(self.metallic, bool | np.bool_):
            raise TypeError(f"{what}metallic must be True or False, got {self.metallic!r}")
        if self.bump is not None:
            try:
                tex, amount = self.bump
            except (TypeError, ValueError):
                raise TypeError(f"{what}bump must be (texture, amount), got "
                                f"{self.bump!r}") from None
            if not callable(tex):
                raise TypeError(f"{what}bump needs a function of (x, y, z), got "
                                f"{type(tex).__name__}")
            check_number(amount, what + "bump amount", -1e6, 1e6)

    @property
    def textured(self) -> bool:
        """True when some field is a texture or there is a bump map."""
        return self.bump is not None or any(
            callable(getattr(self, f)) for f in TEXTURABLE)
        if not isinstance(self.metallic, bool | np.bool_):
            raise TypeError(f"material metallic must be True or False, got {self.metallic!r}")


def _colour(c):
    """A colour as a tuple; a texture (a function) as is."""
    return c if callable(c) else tuple(c)


def matte(color=(0.8, 0.8, 0.8)) -> Material:
    return Material(color=_colour(color))


def plastic(color=(0.8, 0.2, 0.2), specular=0.5, shininess=80.0) -> Material:
    return Material(color=_colour(color), specular=specular, shininess=shininess)


def mirror(reflection=0.9, color=(1.0, 1.0, 1.0)) -> Material:
    return Material(color=_colour(color), diffuse=0.0, specular=0.8, shininess=300.0,
                    reflection=reflection, metallic=True, ambient=0.0)


def metal(color=(0.9, 0.7, 0.3), reflection=0.7) -> Material:
    return Material(color=_colour(color), diffuse=0.2, specular=0.6, shininess=120.0,
                    reflection=reflection, metallic=True)


def glass(ior=1.5, color=(1.0, 1.0, 1.0)) -> Material:
    return Material(color=_colour(color), diffuse=0.0, specular=0.8, shininess=400.0,
                    transmission=1.0, ior=ior, ambient=0.0)
