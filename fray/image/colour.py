"""Colour spaces of raster images, all reached through linear sRGB (what fray renders).

`convert(img, src, dst)` with spaces "linear" (linear sRGB, D65), "srgb" (encoded
R'G'B'), "xyz" (CIE 1931, D65, Y = 1 for white), "lab" (CIE L*a*b*, D65 white, L in
[0, 100]), "hsv" (of the encoded R'G'B', H in [0, 1)) and "ycbcr" (full-range BT.601
of the encoded R'G'B', as in JPEG; Cb, Cr centred on 0.5). Written here in NumPy
(short, exact formulas, and unclamped so HDR renders keep their values) rather than
scikit-image's, whose rgb2lab starts from encoded sRGB; bench/imageproc.py times both.
The arithmetic runs in the input's float type: float64 in, round trips to 1e-12.
"""

from __future__ import annotations

import numpy as np

from .core import ImageError
from .filters import as_array

__all__ = ["SPACES", "convert", "linear_to_srgb", "srgb_to_linear"]

# linear sRGB -> XYZ, the IEC 61966-2-1 matrix; its inverse computed, not rounded twice.
_RGB_TO_XYZ = np.array([[0.4124, 0.3576, 0.1805],
                        [0.2126, 0.7152, 0.0722],
                        [0.0193, 0.1192, 0.9505]])
_XYZ_TO_RGB = np.linalg.inv(_RGB_TO_XYZ)
_WHITE = _RGB_TO_XYZ.sum(axis=1)  # D65 as the matrix has it (Xn, 1, Zn)
_DELTA = 6.0 / 29.0
_YCC = np.array([[0.299, 0.587, 0.114],
                 [-0.168735892, -0.331264108, 0.5],
                 [0.5, -0.418687589, -0.081312411]])
_YCC_INV = np.linalg.inv(_YCC)


def _rgb(img) -> np.ndarray:
    a = as_array(img)
    if a.ndim != 3 or a.shape[2] != 3:
        raise ImageError(f"a colour conversion needs (H, W, 3) pixels, got {a.shape}")
    return a


def _matrix(a, m):
    return a @ m.T.astype(a.dtype)


def linear_to_srgb(a):
    """The sRGB OETF, unclamped and odd (negative values mirrored), unlike the clamped
    8-bit preview encoder of fray.io.png."""
    s, x = np.sign(a), np.abs(a)
    return s * np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)


def srgb_to_linear(a):
    """Inverse of `linear_to_srgb`."""
    s, x = np.sign(a), np.abs(a)
    return s * np.where(x <= 0.04045, x / 12.92, ((x + 0.055) / 1.055) ** 2.4)


def _lab_f(t):
    return np.where(t > _DELTA**3, np.cbrt(t), t / (3 * _DELTA**2) + 4.0 / 29.0)


def _lab_finv(f):
    return np.where(f > _DELTA, f**3, 3 * _DELTA**2 * (f - 4.0 / 29.0))


def _xyz_to_lab(xyz):
    f = _lab_f(xyz / _WHITE.astype(xyz.dtype))
    fx, fy, fz = f[..., 0], f[..., 1], f[..., 2]
    return np.stack([116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)], axis=-1)


def _lab_to_xyz(lab):
    fy = (lab[..., 0] + 16) / 116
    f = np.stack([fy + lab[..., 1] / 500, fy, fy - lab[..., 2] / 200], axis=-1)
    return _lab_finv(f) * _WHITE.astype(lab.dtype)


def _rgb_to_hsv(rgb):
    v = rgb.max(axis=-1)
    c = v - rgb.min(axis=-1)
    safe_c = np.where(c > 0, c, 1)
    r, g, b = (rgb[..., i] for i in range(3))
    h = np.where(v == r, ((g - b) / safe_c) % 6,
                 np.where(v == g, (b - r) / safe_c + 2, (r - g) / safe_c + 4))
    h = np.where(c > 0, h / 6, 0)
    s = np.where(v > 0, c / np.where(v > 0, v, 1), 0)
    return np.stack([h, s, v], axis=-1).astype(rgb.dtype)


def _hsv_to_rgb(hsv):
    h, s, v = hsv[..., 0], hsv[..., 1], hsv[..., 2]
    k = lambda n: (n + h * 6) % 6  # noqa: E731 - the textbook's k(n)
    f = lambda n: v - v * s * np.clip(np.minimum(k(n), 4 - k(n)), 0, 1)  # noqa: E731
    return np.stack([f(5), f(3), f(1)], axis=-1).astype(hsv.dtype)


def _ycc(a, inverse):
    off = np.array([0.0, 0.5, 0.5], a.dtype)
    return _matrix(a - off, _YCC_INV) if inverse else _matrix(a, _YCC) + off


# Each space as (from linear sRGB, to linear sRGB).
_SPACES = {
    "linear": (lambda a: a, lambda a: a),
    "srgb": (linear_to_srgb, srgb_to_linear),
    "xyz": (lambda a: _matrix(a, _RGB_TO_XYZ), lambda a: _matrix(a, _XYZ_TO_RGB)),
    "lab": (lambda a: _xyz_to_lab(_matrix(a, _RGB_TO_XYZ)),
            lambda a: _matrix(_lab_to_xyz(a), _XYZ_TO_RGB)),
    "hsv": (lambda a: _rgb_to_hsv(linear_to_srgb(a)), lambda a: srgb_to_linear(_hsv_to_rgb(a))),
    "ycbcr": (lambda a: _ycc(linear_to_srgb(a), False),
              lambda a: srgb_to_linear(_ycc(a, True))),
}
SPACES = tuple(_SPACES)


def convert(img, src: str = "linear", dst: str = "lab") -> np.ndarray:
    """Pixels (H, W, 3) from colour space `src` to `dst` (see the module docstring)."""
    for name in (src, dst):
        if name not in _SPACES:
            raise ImageError(f"colour space must be one of {', '.join(SPACES)}, got {name!r}")
    a = _rgb(img)
    if src == dst:
        return a.copy()
    linear = _SPACES[src][1](a)
    return np.asarray(_SPACES[dst][0](linear), dtype=a.dtype)
