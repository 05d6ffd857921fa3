"""Functional images (section 4 of the paper): an image is a function (x, y) -> colour,
built from sources and combinators, rendered by `render_image` with supersampling."""

from .core import (
    ImageError,
    add,
    blend,
    compose,
    constant,
    displace,
    displacement,
    mask,
    multiply,
    quantize,
    quantize_warp,
    rgb,
    rotate,
    scale,
    translate,
    warp,
    where,
    whirl,
)
from .raster import default_window, load_raster, sample
from .render import BACKENDS, render_image
from .sources import checker, disc, linear_gradient, radial_gradient, stripes

__all__ = [
    "ImageError", "add", "blend", "compose", "constant", "displace", "displacement", "mask",
    "multiply", "quantize", "quantize_warp", "where", "rgb", "rotate", "scale", "translate",
    "warp", "whirl",
    "default_window", "load_raster", "sample", "BACKENDS", "render_image",
    "checker", "disc", "linear_gradient", "radial_gradient", "stripes",
]
