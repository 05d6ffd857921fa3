"""Segmentation by colour: threshold in a perceptual space, clean with morphology,
score against a render's own object.id AOV.

Colour is a poor cue in RGB (a shadow changes all three values) and a good one in HSV
or Lab, where hue/chroma separate from brightness; morphology then removes the specks
and fills the holes that highlights and reflections leave. A render knows the truth
(object.id per pixel), so `iou` measures how well the colour alone did.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from .colour import SPACES, convert
from .core import ImageError
from .morphology import closing, disc_se, opening

__all__ = ["threshold", "hue_mask", "chroma_mask", "clean", "largest_component", "iou",
           "id_mask"]


def threshold(img, space: str, channel: int, lo: float = -np.inf, hi: float = np.inf,
              src: str = "linear") -> np.ndarray:
    """Pixels whose `channel` of colour space `space` lies in [lo, hi]."""
    if space not in SPACES:
        raise ImageError(f"colour space must be one of {', '.join(SPACES)}, got {space!r}")
    c = convert(img, src, space)[..., int(channel)]
    return (c >= lo) & (c <= hi)


def hue_mask(img, hue: float, width: float = 0.08, min_saturation: float = 0.3,
             min_value: float = 0.05) -> np.ndarray:
    """Pixels of hue within `width` of `hue` (HSV turns, 0..1, wrapping at red), saturated
    and bright enough for the hue to mean something."""
    hsv = convert(img, "linear", "hsv")
    d = np.abs((hsv[..., 0] - hue + 0.5) % 1.0 - 0.5)
    return (d <= width) & (hsv[..., 1] >= min_saturation) & (hsv[..., 2] >= min_value)


def chroma_mask(img, min_chroma: float = 15.0) -> np.ndarray:
    """Pixels of Lab chroma sqrt(a^2 + b^2) at least `min_chroma`: colour against greys."""
    lab = convert(img, "linear", "lab")
    return np.hypot(lab[..., 1], lab[..., 2]) >= min_chroma


def largest_component(mask) -> np.ndarray:
    """The largest 8-connected region of a binary mask (empty stays empty)."""
    labels, n = ndimage.label(mask, structure=np.ones((3, 3), bool))
    if n == 0:
        return np.zeros_like(mask, dtype=bool)
    sizes = np.bincount(labels.ravel())[1:]
    return labels == 1 + int(np.argmax(sizes))


def clean(mask, radius: int = 2, keep_largest: bool = False) -> np.ndarray:
    """Opening (drops specks thinner than the disc) then closing (fills gaps and
    highlights), then holes filled; optionally only the largest region kept."""
    se = disc_se(radius)
    m = closing(opening(np.asarray(mask, bool), se), se)
    m = ndimage.binary_fill_holes(m)
    return largest_component(m) if keep_largest else m


def id_mask(image, ids) -> np.ndarray:
    """The pixels where a render's object.id AOV is one of `ids` (scene object indices)."""
    oid = np.rint(image["object_id"]).astype(int)
    return np.isin(oid, np.atleast_1d(ids))


def iou(a, b) -> float:
    """Intersection over union of two binary masks (1 for two empty masks)."""
    a, b = np.asarray(a, bool), np.asarray(b, bool)
    union = np.count_nonzero(a | b)
    return 1.0 if union == 0 else np.count_nonzero(a & b) / union
