"""Filters as functions of raster images: array in, array out, nothing changed in place.

The working type of image processing in fray is a plain float array, (H, W) grey or
(H, W, C) with channels last, float32 (float64 kept when given, so tests can ask for
1e-6 round trips). `as_array` turns a fray.Image (its beauty), a path (PNG/EXR via
fray.image.load_raster, linear) or any array into one. Functional images (x, y) -> colour
become rasters by `render_image`; rasters become functions again by `sample`.

Filtering goes through scipy.ndimage: its 1D correlations are exact, fast C loops with
the border modes every user of SciPy already knows ("reflect", "mirror", "nearest",
"wrap", "constant"); only the bilateral filter (edge-aware weights on unbounded float
values, which scikit-image's bins for [0, 1] intensities) is written here.
Every filter treats channels independently and never mixes them.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np
from scipy import ndimage

from .core import ImageError

if TYPE_CHECKING:
    from ..engine.image import Image

__all__ = [
    "BORDER_MODES", "as_array", "load_image", "convolve", "separable", "box_kernel",
    "gaussian_kernel",
    "binomial_kernel", "box", "gaussian", "binomial", "unsharp", "sobel", "scharr",
    "gradient_magnitude", "laplacian", "median", "bilateral",
]

BORDER_MODES = ("reflect", "mirror", "nearest", "wrap", "constant")

# 1D derivative and smoothing taps of the two gradient operators (correlation order).
_DERIVATIVE = np.array([-0.5, 0.0, 0.5])
_SMOOTH = {"sobel": np.array([1.0, 2.0, 1.0]) / 4.0,
           "scharr": np.array([3.0, 10.0, 3.0]) / 16.0}


def as_array(img) -> np.ndarray:
    """An image as a float array (H, W) or (H, W, C): fray.Image -> its beauty, a path ->
    its linear pixels, arrays as they are (integers -> float32, float64 kept)."""
    if hasattr(img, "beauty") and hasattr(img, "alpha"):
        img = img.beauty
    elif isinstance(img, str | os.PathLike):
        from .raster import load_raster

        img = load_raster(img).astype(np.float32)
        img = img[..., 0] if img.shape[2] == 1 else img
    a = np.asarray(img)
    if a.ndim not in (2, 3) or 0 in a.shape:
        raise ImageError(f"an image is an array of shape (H, W) or (H, W, C), got {a.shape}")
    if a.dtype == np.float64:
        return a
    return a.astype(np.float32)


def load_image(path) -> Image:
    """A file as a fray.Image: an EXR with its alpha and AOVs (any EXR with R, G, B, or
    a single channel), a PNG/JPEG/... linear-decoded, grey repeated to RGB."""
    from ..engine.image import Image
    from ..io.exr import ExrError
    from .raster import load_raster

    try:
        if str(path).lower().endswith(".exr"):
            try:
                return Image.load(path)
            except ExrError as e:
                if "no channel" not in str(e):
                    raise
        data = load_raster(path).astype(np.float32)
    except (OSError, ValueError) as e:
        raise ImageError(str(e)) from None
    return Image(np.repeat(data, 3, axis=2) if data.shape[2] == 1 else data[..., :3])


def _mode(mode: str) -> str:
    if mode not in BORDER_MODES:
        raise ImageError(f"border mode must be one of {', '.join(BORDER_MODES)}, got {mode!r}")
    return mode


def _size(img: np.ndarray, n: int) -> tuple[int, ...]:
    """A window of n x n pixels that leaves channels apart."""
    return (n, n) + (1,) * (img.ndim - 2)


def separable(img, kernel, mode: str = "reflect", cval: float = 0.0, kernel_y=None):
    """Correlate with `kernel` along x and `kernel_y` (default the same) along y: an
    outer-product 2D kernel at 2k instead of k^2 multiplies per pixel."""
    a = as_array(img)
    ky = kernel if kernel_y is None else kernel_y
    out = ndimage.correlate1d(a, np.asarray(ky, a.dtype), axis=0, mode=_mode(mode), cval=cval)
    return ndimage.correlate1d(out, np.asarray(kernel, a.dtype), axis=1, mode=mode, cval=cval)


def convolve(img, kernel2d, mode: str = "reflect", cval: float = 0.0):
    """Full 2D convolution with any (h, w) kernel, each channel alone."""
    a = as_array(img)
    k = np.asarray(kernel2d, dtype=a.dtype)
    if k.ndim != 2:
        raise ImageError(f"a 2D kernel has shape (h, w), got {k.shape}")
    k = k.reshape(k.shape + (1,) * (a.ndim - 2))
    return ndimage.convolve(a, k, mode=_mode(mode), cval=cval)


def box_kernel(size: int) -> np.ndarray:
    """`size` equal taps summing to 1."""
    if int(size) != size or size < 1:
        raise ImageError(f"box size must be a whole number >= 1, got {size}")
    return np.full(int(size), 1.0 / size)


def gaussian_kernel(sigma: float, truncate: float = 4.0) -> np.ndarray:
    """The Gaussian sampled at integers out to truncate*sigma, normalised to sum 1
    (the kernel scipy.ndimage.gaussian_filter uses)."""
    if not sigma > 0:
        raise ImageError(f"Gaussian sigma must be > 0, got {sigma}")
    r = int(truncate * sigma + 0.5)
    x = np.arange(-r, r + 1, dtype=np.float64)
    k = np.exp(-0.5 * (x / sigma) ** 2)
    return k / k.sum()


def binomial_kernel(order: int) -> np.ndarray:
    """Row `order` of Pascal's triangle / 2^order: the Gaussian of integers (variance order/4)."""
    if int(order) != order or order < 0:
        raise ImageError(f"binomial order must be a whole number >= 0, got {order}")
    k = np.array([1.0])
    for _ in range(int(order)):
        k = np.convolve(k, [0.5, 0.5])
    return k


def box(img, size: int = 3, mode: str = "reflect"):
    """Mean over a size x size square."""
    return separable(img, box_kernel(size), mode)


def gaussian(img, sigma: float = 1.0, mode: str = "reflect", truncate: float = 4.0):
    """Gaussian blur of standard deviation `sigma` pixels."""
    return separable(img, gaussian_kernel(sigma, truncate), mode)


def binomial(img, order: int = 4, mode: str = "reflect"):
    """Binomial blur (order 4: the 1-4-6-4-1 kernel of Burt and Adelson's pyramid)."""
    return separable(img, binomial_kernel(order), mode)


def unsharp(img, sigma: float = 1.0, amount: float = 0.5, mode: str = "reflect"):
    """Unsharp mask: img + amount * (img - gaussian(img, sigma))."""
    a = as_array(img)
    return a + a.dtype.type(amount) * (a - gaussian(a, sigma, mode))


def _gradient(img, kind: str, mode: str):
    a = as_array(img)
    smooth, d = _SMOOTH[kind], _DERIVATIVE
    gx = separable(a, d, mode, kernel_y=smooth)
    gy = separable(a, smooth, mode, kernel_y=d)
    return gx, gy


def sobel(img, mode: str = "reflect"):
    """(d/dx, d/dy) by Sobel's operator, per pixel (y grows down the rows)."""
    return _gradient(img, "sobel", mode)


def scharr(img, mode: str = "reflect"):
    """(d/dx, d/dy) by Scharr's operator: better rotation invariance than Sobel."""
    return _gradient(img, "scharr", mode)


def gradient_magnitude(img, kind: str = "sobel", mode: str = "reflect"):
    """|grad img| by Sobel or Scharr."""
    if kind not in _SMOOTH:
        raise ImageError(f"gradient kind must be one of {', '.join(_SMOOTH)}, got {kind!r}")
    gx, gy = _gradient(img, kind, mode)
    return np.hypot(gx, gy)


def laplacian(img, mode: str = "reflect"):
    """Discrete Laplacian (the 5-point stencil)."""
    a = as_array(img)
    k = np.array([1.0, -2.0, 1.0], a.dtype)
    return (ndimage.correlate1d(a, k, axis=0, mode=_mode(mode))
            + ndimage.correlate1d(a, k, axis=1, mode=mode))


def median(img, size: int = 3, mode: str = "reflect"):
    """Median over a size x size square (removes salt-and-pepper, keeps edges)."""
    if int(size) != size or size < 1:
        raise ImageError(f"median size must be a whole number >= 1, got {size}")
    a = as_array(img)
    return ndimage.median_filter(a, size=_size(a, int(size)), mode=_mode(mode))


def bilateral(img, sigma_space: float = 2.0, sigma_range: float = 0.1,
              mode: str = "reflect"):
    """Bilateral filter: a Gaussian in space times a Gaussian of the colour difference
    (Euclidean over channels), normalised. Exact (no range bins), on any float values."""
    if not (sigma_space > 0 and sigma_range > 0):
        raise ImageError(f"bilateral sigmas must be > 0, got {sigma_space}, {sigma_range}")
    a = as_array(img)
    r = int(2.0 * sigma_space + 0.5)
    pad_mode = {"reflect": "symmetric", "mirror": "reflect", "nearest": "edge",
                "wrap": "wrap", "constant": "constant"}[_mode(mode)]
    pads = ((r, r), (r, r)) + ((0, 0),) * (a.ndim - 2)
    p = np.pad(a, pads, mode=pad_mode)
    h, w = a.shape[:2]
    num = np.zeros_like(a)
    den = np.zeros(a.shape[:2], a.dtype)
    inv_r = -0.5 / sigma_range**2
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            ws = np.exp(-0.5 * (dx * dx + dy * dy) / sigma_space**2)
            q = p[r + dy:r + dy + h, r + dx:r + dx + w]
            d2 = (q - a) ** 2 if a.ndim == 2 else ((q - a) ** 2).sum(axis=2)
            wgt = (ws * np.exp(inv_r * d2)).astype(a.dtype)
            den += wgt
            num += q * (wgt if a.ndim == 2 else wgt[..., None])
    return num / (den if a.ndim == 2 else den[..., None])
