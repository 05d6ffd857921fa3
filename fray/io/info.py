"""A readable summary of an EXR file, for ``fray info FILE.exr``."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import OpenEXR

from fray.io.exr import STRUCTURAL_ATTRIBUTES, open_exr

__all__ = ["describe_exr"]

_PIXEL_TYPES = {
    OpenEXR.HALF: "half (16-bit float)",
    OpenEXR.FLOAT: "float (32-bit)",
    OpenEXR.UINT: "uint (32-bit)",
}


_FLOAT32_MAX = np.finfo(np.float32).max


def _value_range(pixels: np.ndarray) -> str:
    """Min/max of ordinary values and counts of the special ones: what one checks an AOV for.

    float32 max is counted apart because depth channels use it for "nothing hit"
    (fray's DEPTH_MISS), which would otherwise hide the real depth range.
    """
    ordinary = np.isfinite(pixels) & (np.abs(pixels) != _FLOAT32_MAX)
    parts = []
    if np.any(ordinary):
        values = pixels[ordinary]
        parts.append(f"min {float(values.min()):.6g}, max {float(values.max()):.6g}")
    for label, mask in (
        ("float32 max", pixels == _FLOAT32_MAX),
        ("+inf", np.isposinf(pixels)),
        ("-inf", np.isneginf(pixels)),
        ("NaN", np.isnan(pixels)),
    ):
        count = int(np.count_nonzero(mask))
        if count:
            parts.append(f"{count} {label}")
    return "; ".join(parts)


def describe_exr(path: str | os.PathLike[str]) -> str:
    """Size, layout, every channel with its pixel type and value range, and all metadata."""
    path = Path(path)
    with open_exr(path) as exr:
        header = dict(exr.header())
        channels = {name: channel for name, channel in exr.channels().items()}
        part = exr.parts[0]
        n_parts = len(exr.parts)
        lines = [
            f"{path}",
            f"  size: {part.width()} x {part.height()}",
            f"  storage: {part.type().name.removesuffix('image')}, "
            f"{part.compression().name.removesuffix('_COMPRESSION')} compression"
            + (f", {n_parts} parts (only the first is described)" if n_parts > 1 else ""),
            f"  channels ({len(channels)}):",
        ]
        width = max((len(name) for name in channels), default=0)
        for name in sorted(channels):
            channel = channels[name]
            kind = _PIXEL_TYPES.get(channel.type(), str(channel.type()))
            sampling = (
                f", sampling {channel.xSampling}x{channel.ySampling}"
                if (channel.xSampling, channel.ySampling) != (1, 1)
                else ""
            )
            lines.append(
                f"    {name:<{width}}  {kind}{sampling}  {_value_range(channel.pixels)}".rstrip()
            )
    metadata = {k: v for k, v in header.items() if k not in STRUCTURAL_ATTRIBUTES}
    lines.append(f"  metadata ({len(metadata)}):")
    key_width = max((len(key) for key in metadata), default=0)
    for key in sorted(metadata):
        value = metadata[key]
        text = value if isinstance(value, str) else repr(value)
        lines.append(f"    {key:<{key_width}}  {text}")
    return "\n".join(lines)
