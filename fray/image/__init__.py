"""Functional images (section 4 of the paper): an image is a function (x, y) -> colour,
built from sources and combinators, rendered by `render_image` with supersampling.

Image processing works on rasters, plain float arrays (H, W) or (H, W, C): filters,
morphology, colour spaces, segmentation, Heeger–Bergen synthesis and snakes (modules
filters, morphology, colour, segment, synthesis, snakes)."""

from .colour import SPACES, convert, linear_to_srgb, srgb_to_linear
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
from .filters import (
    BORDER_MODES,
    as_array,
    bilateral,
    binomial,
    binomial_kernel,
    box,
    box_kernel,
    convolve,
    gaussian,
    gaussian_kernel,
    gradient_magnitude,
    laplacian,
    load_image,
    median,
    scharr,
    separable,
    sobel,
    unsharp,
)
from .morphology import (
    blackhat,
    closing,
    cross_se,
    dilate,
    disc_se,
    erode,
    morph_gradient,
    opening,
    square_se,
    structuring_element,
    tophat,
)
from .raster import default_window, load_raster, sample
from .render import BACKENDS, render_image
from .segment import chroma_mask, clean, hue_mask, id_mask, iou, largest_component, threshold
from .snakes import circle_contour, edge_map, gvf, resample, snake
from .sources import checker, disc, linear_gradient, radial_gradient, stripes
from .synthesis import (
    band_distances,
    collapse,
    default_levels,
    laplacian_pyramid,
    match_histogram,
    synthesize,
)

__all__ = [
    "ImageError", "add", "blend", "compose", "constant", "displace", "displacement", "mask",
    "multiply", "quantize", "quantize_warp", "where", "rgb", "rotate", "scale", "translate",
    "warp", "whirl",
    "default_window", "load_raster", "sample", "BACKENDS", "render_image",
    "checker", "disc", "linear_gradient", "radial_gradient", "stripes",
    # image processing on rasters
    "SPACES", "convert", "linear_to_srgb", "srgb_to_linear",
    "BORDER_MODES", "as_array", "bilateral", "binomial", "binomial_kernel", "box",
    "box_kernel", "convolve", "gaussian", "gaussian_kernel", "gradient_magnitude",
    "laplacian", "load_image", "median", "scharr", "separable", "sobel", "unsharp",
    "blackhat", "closing", "cross_se", "dilate", "disc_se", "erode", "morph_gradient",
    "opening", "square_se", "structuring_element", "tophat",
    "chroma_mask", "clean", "hue_mask", "id_mask", "iou", "largest_component", "threshold",
    "circle_contour", "edge_map", "gvf", "resample", "snake",
    "band_distances", "collapse", "default_levels", "laplacian_pyramid", "match_histogram",
    "synthesize",
]
