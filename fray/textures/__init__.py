"""Procedural textures: functions of the point traced to the tape, like fields.

`texture` says what a texture is and evaluates one; `noise` holds fBm, turbulence and
Worley noise on fray's Perlin noise; `patterns` POV-Ray's patterns; `colormap` turns
patterns into colours (color_map, pigment_map, blend, layer). A Material field set to
a texture is evaluated per hit by `fray.engine.texturing`.
"""

from .colormap import blend, check_stops, color_map, layer, pigment_map
from .noise import fbm, fbm_bound, noise2, noise3, turbulence, vnoise, worley
from .patterns import (
    agate,
    bricks,
    cells,
    checker,
    crackle,
    gradient,
    granite,
    leopard,
    marble,
    onion,
    radial,
    ramp,
    ripples,
    spherical,
    triangle,
    warp,
    waves,
    wood,
)
from .texture import evaluate, rotated, scaled, trace_texture, transformed, translated

__all__ = [
    "blend", "check_stops", "color_map", "layer", "pigment_map",
    "fbm", "fbm_bound", "noise2", "noise3", "turbulence", "vnoise", "worley",
    "agate", "bricks", "cells", "checker", "crackle", "gradient", "granite", "leopard",
    "marble", "onion", "radial", "ramp", "ripples", "spherical", "triangle", "warp",
    "waves", "wood",
    "evaluate", "rotated", "scaled", "trace_texture", "transformed", "translated",
]
