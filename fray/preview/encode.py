"""A pass as bytes for the page: JPEG for progressive passes (a noisy 640x480 PNG costs
~50 ms and ~800 KB, a JPEG ~2 ms and ~120 KB), PNG and EXR for the final one."""

from __future__ import annotations

import io
import tempfile
from pathlib import Path

from PIL import Image as PILImage

from ..io.png import to_srgb8

__all__ = ["exr_bytes", "jpeg_bytes", "png_bytes"]


def jpeg_bytes(rgb, quality: int = 90) -> bytes:
    """Linear RGB (H, W, 3) as an sRGB JPEG."""
    buf = io.BytesIO()
    PILImage.fromarray(to_srgb8(rgb)).save(buf, format="JPEG", quality=quality)
    return buf.getvalue()


def png_bytes(image) -> bytes:
    """A fray.Image's beauty as an sRGB PNG (its `_repr_png_`)."""
    return image._repr_png_()


def exr_bytes(image) -> bytes:
    """A fray.Image as the EXR `Image.save` writes (beauty, alpha, AOVs, metadata), read
    back into memory: the server hands out bytes it made, never a file from disk."""
    with tempfile.TemporaryDirectory(prefix="fray-preview-") as d:
        path = Path(d) / "image.exr"
        image.save(path, preview=False)
        return path.read_bytes()
