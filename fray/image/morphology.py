"""Mathematical morphology on grey and binary raster images, as functions.

A structuring element is a boolean (h, w) array with odd sides (its centre is the
origin): `disc`, `square`, `cross` build the usual ones, any such array is a custom
one. A bool image gets binary morphology, anything else grey (min/max over the
element); scipy.ndimage does the work (the C loops and border modes of `filters`).
Channels of an (H, W, C) image are treated apart.

Borders: by default the image simply ends there (outside counts as +inf to an erosion,
-inf to a dilation; binary: foreground, background), which keeps the algebra exact at
the edges (opening idempotent and below the image, erosion and dilation dual) for any
element, symmetric or not. A scipy.ndimage mode name ("reflect", ...) may be given
instead; reflecting an asymmetric element's neighbourhood breaks those laws at the edge.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from .core import ImageError
from .filters import _mode, as_array

__all__ = ["disc_se", "square_se", "cross_se", "structuring_element", "erode", "dilate",
           "opening", "closing", "morph_gradient", "tophat", "blackhat"]


def disc_se(radius: int) -> np.ndarray:
    """Pixels within `radius` of the centre: (2r+1)^2, the most isotropic element."""
    r = int(radius)
    if r != radius or r < 0:
        raise ImageError(f"disc radius must be a whole number >= 0, got {radius}")
    y, x = np.mgrid[-r:r + 1, -r:r + 1]
    return x * x + y * y <= r * r + r  # + r: the discrete disc of ImageJ/skimage style


def square_se(size: int) -> np.ndarray:
    """A full size x size square (size odd)."""
    if int(size) != size or size < 1 or size % 2 == 0:
        raise ImageError(f"square size must be an odd whole number >= 1, got {size}")
    return np.ones((int(size), int(size)), dtype=bool)


def cross_se(radius: int) -> np.ndarray:
    """The + of arm length `radius` (radius 1: the 4-neighbourhood)."""
    r = int(radius)
    if r != radius or r < 0:
        raise ImageError(f"cross radius must be a whole number >= 0, got {radius}")
    se = np.zeros((2 * r + 1, 2 * r + 1), dtype=bool)
    se[r, :] = se[:, r] = True
    return se


def structuring_element(se) -> np.ndarray:
    """A custom element checked: 2D, odd sides, not empty."""
    a = np.asarray(se, dtype=bool)
    if a.ndim != 2 or a.shape[0] % 2 == 0 or a.shape[1] % 2 == 0 or not a.any():
        raise ImageError(f"a structuring element is a 2D array with odd sides and at least "
                         f"one True, got shape {a.shape}")
    return a


def _prepare(img, se):
    a = np.asarray(img)
    a = a if a.dtype == bool else as_array(a)
    fp = structuring_element(se)
    if a.ndim == 3:
        fp = fp[..., None]
    return a, fp


def erode(img, se, mode: str | None = None):
    """Minimum of img(x + b) over b in the element (binary: all of it inside)."""
    a, fp = _prepare(img, se)
    if a.dtype == bool:
        return ndimage.binary_erosion(a, structure=fp, border_value=1)
    if mode is None:
        return ndimage.grey_erosion(a, footprint=fp, mode="constant", cval=np.inf)
    return ndimage.grey_erosion(a, footprint=fp, mode=_mode(mode))


def dilate(img, se, mode: str | None = None):
    """Maximum of img(x - b) over b in the element (binary: any of it inside); dual of
    erode: dilate(f, B) = -erode(-f, B reflected)."""
    a, fp = _prepare(img, se)
    if a.dtype == bool:
        return ndimage.binary_dilation(a, structure=fp, border_value=0)
    if mode is None:
        return ndimage.grey_dilation(a, footprint=fp, mode="constant", cval=-np.inf)
    return ndimage.grey_dilation(a, footprint=fp, mode=_mode(mode))


def opening(img, se, mode: str | None = None):
    """Dilation of the erosion: removes bright details smaller than the element."""
    return dilate(erode(img, se, mode), se, mode)


def closing(img, se, mode: str | None = None):
    """Erosion of the dilation: fills dark details smaller than the element."""
    return erode(dilate(img, se, mode), se, mode)


def morph_gradient(img, se, mode: str | None = None):
    """Dilation minus erosion: a thick outline of the edges."""
    d, e = dilate(img, se, mode), erode(img, se, mode)
    return d & ~e if d.dtype == bool else d - e


def tophat(img, se, mode: str | None = None):
    """White top-hat, img minus its opening: the bright details the element removes."""
    a = np.asarray(img)
    o = opening(a, se, mode)
    return a & ~o if o.dtype == bool else as_array(a) - o


def blackhat(img, se, mode: str | None = None):
    """Black top-hat, the closing minus img: the dark details the element fills."""
    a = np.asarray(img)
    c = closing(a, se, mode)
    return c & ~a if c.dtype == bool else c - as_array(a)
