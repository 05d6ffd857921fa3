"""8-bit sRGB PNG output: a quick-look preview of a linear render, not an archival format.

The file is written here (zlib and NumPy), not by Pillow: importing Pillow's PNG plugin
cost ~20 ms of CPU per `fray render` process, as much as fray's own start-up work it
was next to (measured; docs/architecture.md, "Process start-up").
"""

from __future__ import annotations

import os
import struct
import zlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from fray.io.atomic import atomic_write

__all__ = ["MAX_EXPOSURE", "check_exposure", "encode_png", "srgb_encode", "to_srgb8",
           "write_png"]

# Stops either way: 2**100 scales any float32 radiance past white or below one 8-bit step,
# so larger values mean nothing (and 2.0 ** 1e6 overflows).
MAX_EXPOSURE = 100.0


def check_exposure(exposure: float) -> float:
    """``exposure`` as a float, or ValueError unless it is a finite number of stops in range."""
    try:
        value = float(exposure)
    except (TypeError, ValueError):
        raise ValueError(f"exposure must be a number of stops, got {exposure!r}") from None
    if not (np.isfinite(value) and abs(value) <= MAX_EXPOSURE):
        raise ValueError(
            f"exposure must be a finite number of stops in [-{MAX_EXPOSURE:g}, {MAX_EXPOSURE:g}], "
            f"got {exposure}"
        )
    return value


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """Apply the exact piecewise sRGB OETF (IEC 61966-2-1) to linear values, clamped to [0, 1].

    Displays expect sRGB-encoded values; a plain gamma 2.2 would crush the darks. NaN maps
    to 0 and +inf to 1 so that a stray bad sample cannot poison the conversion. The result
    is float32 for float32 (or narrower) input, float64 otherwise.
    """
    x = np.asarray(linear)
    dtype = np.result_type(x.dtype, np.float32)
    x = x.astype(dtype)  # a copy: the passes below work in place (a 640x480 preview: 8 ms)
    np.fmax(x, dtype.type(0.0), out=x)  # NaN and -inf -> 0 (fmax ignores NaN)
    np.fmin(x, dtype.type(1.0), out=x)  # +inf -> 1
    one = dtype.type(1.0)
    # 1.055 * x**(1/2.4) - 0.055, arranged so that 1 maps to exactly 1
    out = np.power(x, dtype.type(1.0 / 2.4))
    out -= one
    out *= dtype.type(1.055)
    out += one
    low = x <= dtype.type(0.0031308)
    np.multiply(x, dtype.type(12.92), out=out, where=low)
    return out


def to_srgb8(rgb: np.ndarray, exposure: float = 0.0) -> np.ndarray:
    """Linear RGB to 8-bit sRGB: scale by 2**exposure, clamp, encode, round half up.

    float32 at exposure 0 (every render's preview) goes through a table of the float32
    values where the byte steps up (:func:`_float32_to_srgb8`): the same bytes, 3x less CPU.
    """
    scale = 2.0 ** check_exposure(exposure)
    array = np.asarray(rgb)
    if scale == 1.0 and array.dtype == np.float32:
        return _float32_to_srgb8(array)
    return _srgb8_exact(array, scale)


def _srgb8_exact(rgb: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """:func:`to_srgb8` computed in float64 (so that the rounding is not off by one)."""
    linear = np.asarray(rgb, dtype=np.float64)
    if scale != 1.0:
        linear = linear * scale
    encoded = srgb_encode(linear)
    encoded *= 255.0
    encoded += 0.5
    return np.floor(encoded, out=encoded).astype(np.uint8)


_BUCKET_SHIFT = 16  # a float32's sign, exponent and top 7 mantissa bits pick its bucket
_STEPS: tuple[np.ndarray, np.ndarray] | None = None


def _srgb8_steps() -> tuple[np.ndarray, np.ndarray]:
    """Per bucket of float32 bit patterns: its byte at the bucket's start (uint8) and the
    bit pattern minus 1 where the byte steps up by 1 inside it (0xFFFFFFFF: none).

    The 255 steps are the first patterns where :func:`_srgb8_exact` itself gives k, found
    among the 16 patterns around the analytic inverse of (k - 0.5) / 255 (checked to
    bracket each step); a bucket spans at most 0.88 of a step, so it holds at most one
    (checked). Negative values, -0 and NaN fall in buckets of byte 0; values above 1 and
    +inf in buckets of 255, except that NaNs above +inf's pattern in its bucket step
    255 + 1, which wraps to 0 in uint8. Built on first use, ~1 ms."""
    global _STEPS
    if _STEPS is None:
        k = np.arange(1, 256)
        y = (k - 0.5) / 255.0
        x = np.where(y <= 0.04045, y / 12.92, ((y + 0.055) / 1.055) ** 2.4)
        near = x.astype(np.float32).view(np.uint32).astype(np.int64)[:, None] + np.arange(-8, 8)
        byte = _srgb8_exact(near.astype(np.uint32).view(np.float32))
        up = byte >= k[:, None]
        if up[:, 0].any() or not up[:, -1].all():
            raise AssertionError("an sRGB byte step outside the patterns searched")
        hi = near[k - 1, np.argmax(up, axis=1)]  # the first pattern of each byte k
        buckets = hi >> _BUCKET_SHIFT
        if np.any(np.diff(buckets) == 0):
            raise AssertionError("two sRGB byte steps in one float32 bucket")
        starts = np.arange(1 << (32 - _BUCKET_SHIFT), dtype=np.int64) << _BUCKET_SHIFT
        base = np.searchsorted(hi, starts, side="right").astype(np.uint8)  # steps <= start
        base[starts >= 0x7F800000] = 0  # NaN
        base[starts >= 0x80000000] = 0  # negative
        base[(starts >= 0x3F800000) & (starts <= 0x7F800000)] = 255  # 1 and above, +inf
        step = np.full(starts.size, 0xFFFFFFFF, np.uint32)
        inside = hi & ((1 << _BUCKET_SHIFT) - 1) != 0  # a step exactly at a start is in base
        step[buckets[inside]] = hi[inside] - 1
        step[0x7F800000 >> _BUCKET_SHIFT] = 0x7F800000  # NaN above +inf: 255 + 1 = 0
        _STEPS = base, step
    return _STEPS


def _float32_to_srgb8(rgb: np.ndarray) -> np.ndarray:
    """``_srgb8_exact(rgb)`` for float32 ``rgb``, by table: byte = base[bucket] + (bits >
    step[bucket]) (checked equal for all 2**32 float32 bit patterns)."""
    base, step = _srgb8_steps()
    bits = (rgb if rgb.flags.c_contiguous else rgb.copy()).view(np.uint32)  # 0-d stays 0-d
    bucket = np.right_shift(bits, _BUCKET_SHIFT, dtype=np.intp)  # take would convert uint32
    out = base.take(bucket)
    out += bits > step.take(bucket)
    return out


def write_png(
    path: str | os.PathLike[str],
    rgb: np.ndarray,
    exposure: float = 0.0,
    metadata: Mapping[str, Any] | None = None,
) -> Path:
    """Write linear RGB (H, W, 3) as an 8-bit sRGB PNG atomically and return its path.

    ``exposure`` is in stops (+1 doubles the linear values). ``metadata`` goes into PNG
    text chunks, so a preview still says how it was made.
    """
    array = np.asarray(rgb)
    if array.ndim != 3 or array.shape[2] != 3 or 0 in array.shape:
        raise ValueError(f"cannot write {path}: expected RGB of shape (H, W, 3), got {array.shape}")
    try:
        check_exposure(exposure)
    except ValueError as exc:
        raise ValueError(f"cannot write {path}: {exc}") from None
    texts = {str(key): str(value.item() if isinstance(value, np.generic) else value)
             for key, value in (metadata or {}).items()}
    data = encode_png(to_srgb8(array, exposure), texts)
    with atomic_write(path) as temp:
        Path(temp).write_bytes(data)
    return Path(path)


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def _text_chunk(key: str, value: str) -> bytes:
    """tEXt where the value is Latin-1 (as PNG's tEXt must be), else uncompressed UTF-8 iTXt;
    a keyword is Latin-1 either way (UnicodeEncodeError otherwise)."""
    keyword = key.encode("latin-1")
    try:
        return _chunk(b"tEXt", keyword + b"\0" + value.encode("latin-1"))
    except UnicodeEncodeError:
        return _chunk(b"iTXt", keyword + b"\0\0\0\0\0" + value.encode("utf-8"))


def _filtered(rows: np.ndarray) -> np.ndarray:
    """Scanlines (H, S) of 3-byte RGB pixels as PNG's Sub filter makes them: a 1 byte in
    front of each row, then each byte minus the one a pixel to its left, modulo 256.

    One filter for every row: on the 45 images under renders/ the files are 0.83-1.01 of
    Pillow's size (median 0.93) in less CPU time (640x480: 43 vs 66 ms, loaded machine);
    libpng's per-row choice among all five filters, as Pillow makes it, came out no
    smaller and cost twice the zlib time in NumPy (measured)."""
    out = np.empty((rows.shape[0], rows.shape[1] + 1), np.uint8)
    out[:, 0] = 1  # filter type Sub
    out[:, 1:4] = rows[:, :3]
    np.subtract(rows[:, 3:], rows[:, :-3], out=out[:, 4:])  # uint8 arithmetic wraps
    return out


# zlib level 4, not the default 6: on the 44 images under renders/ the files are 1.00-1.13
# of level 6's size (median 1.04, all together 1.07) for 0.42 of its zlib time (median);
# the screw at 640x480: 52 vs 46 KB, 6.0 vs 14.7 ms (measured; level 5: 1.04 in all, 0.59).
_ZLIB_LEVEL = 4


def encode_png(rgb8: np.ndarray, texts: Mapping[str, str] | None = None) -> bytes:
    """The bytes of an 8-bit RGB PNG of ``rgb8`` (H, W, 3 uint8), with ``texts`` as text
    chunks (before the image data, so that readers that stop early see them)."""
    height, width, _ = rgb8.shape
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)  # 8-bit RGB, no interlace
    scanlines = _filtered(np.ascontiguousarray(rgb8, np.uint8).reshape(height, width * 3))
    return b"".join([
        b"\x89PNG\r\n\x1a\n", _chunk(b"IHDR", header),
        *(_text_chunk(key, value) for key, value in (texts or {}).items()),
        _chunk(b"IDAT", zlib.compress(scanlines.tobytes(), _ZLIB_LEVEL)), _chunk(b"IEND", b"")])
