"""OpenEXR reading and writing: fray's lossless, linear, multi-channel output format."""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Collection, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import OpenEXR

from fray.io.atomic import atomic_write

__all__ = ["ExrError", "STRUCTURAL_ATTRIBUTES", "open_exr", "read_exr", "write_exr"]

# Header attributes that describe the file's layout rather than the image's content. They are
# set by OpenEXR itself, so metadata may not use these names and read_exr does not return them.
STRUCTURAL_ATTRIBUTES = frozenset(
    {
        "channels",
        "chunkCount",
        "compression",
        "dataWindow",
        "displayWindow",
        "lineOrder",
        "name",
        "pixelAspectRatio",
        "screenWindowCenter",
        "screenWindowWidth",
        "tiles",
        "type",
        "version",
        "view",
    }
)


class ExrError(ValueError):
    """An EXR file cannot be read (not an EXR, truncated) or the data cannot be stored as one."""


def _attribute_text(value: Any) -> str:
    """Metadata as text: EXR float attributes are 32-bit, text keeps every value exact."""
    if isinstance(value, np.generic):
        value = value.item()  # the exact value as a Python scalar; repr would add "np.float32(...)"
    return value if isinstance(value, str) else str(value)


def _compress_on_all_cores() -> None:
    """Let OpenEXR compress its blocks of lines on a thread pool, one per core (at most 8),
    unless the process chose a pool size itself. Its default is none: the ZIP
    compression of a 640x480 render then takes 0.08 s on one core, 0.06 s wall on two
    (measured). The bytes written are the same."""
    if OpenEXR.global_thread_count() == 0:
        cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") \
            else os.cpu_count() or 1
        OpenEXR.set_global_thread_count(min(8, cores))


def write_exr(
    path: str | os.PathLike[str],
    channels: Mapping[str, np.ndarray],
    metadata: Mapping[str, Any] | None = None,
    half: bool = False,
    full_float: Collection[str] = ("object.id",),
) -> Path:
    """Write a scanline, ZIP-compressed EXR atomically and return its path.

    Every channel is a 2-D array of the same shape, stored as 32-bit float, or as 16-bit
    half with ``half=True`` except the channels named in ``full_float`` (object ids must
    survive exactly: half holds integers exactly only up to 2048). Values that overflow
    half become inf. Metadata values are stored as string attributes under their keys.
    """
    if not channels:
        raise ExrError(f"cannot write {path}: no channels given")
    shape = None
    pixels: dict[str, np.ndarray] = {}
    for name, data in channels.items():
        if not isinstance(name, str) or not name:
            raise ExrError(f"cannot write {path}: channel names must be non-empty strings")
        array = np.asarray(data)
        if array.ndim != 2:
            raise ExrError(
                f"cannot write {path}: channel {name!r} has shape {array.shape}, expected (H, W)"
            )
        if shape is None:
            shape = array.shape
        elif array.shape != shape:
            raise ExrError(
                f"cannot write {path}: channel {name!r} has shape {array.shape}, the others {shape}"
            )
        if not (
            np.issubdtype(array.dtype, np.floating)
            or np.issubdtype(array.dtype, np.integer)
            or array.dtype == np.bool_
        ):
            raise ExrError(f"cannot write {path}: channel {name!r} has dtype {array.dtype}")
        dtype = np.float16 if half and name not in full_float else np.float32
        with np.errstate(over="ignore"):  # overflow to inf is the documented half behaviour
            pixels[name] = np.ascontiguousarray(array, dtype=dtype)
    if 0 in shape:
        raise ExrError(f"cannot write {path}: image of shape {shape} is empty")

    header: dict[str, Any] = {
        "compression": OpenEXR.ZIP_COMPRESSION,
        "type": OpenEXR.scanlineimage,
    }
    for key, value in (metadata or {}).items():
        if not isinstance(key, str) or not key:
            raise ExrError(f"cannot write {path}: metadata keys must be non-empty strings")
        if key in STRUCTURAL_ATTRIBUTES:
            raise ExrError(f"cannot write {path}: metadata key {key!r} is a reserved EXR attribute")
        header[key] = _attribute_text(value)

    _compress_on_all_cores()
    with atomic_write(path) as temp, OpenEXR.File(header, pixels) as exr:
        try:
            exr.write(os.fsencode(temp))  # bytes: file names need not be UTF-8
        except RuntimeError as exc:
            raise ExrError(f"cannot write {path}: {exc}") from exc
    return Path(path)


def open_exr(path: str | os.PathLike[str], header_only: bool = False) -> OpenEXR.File:
    """Open an EXR for reading (channels separate), with errors that say what is wrong.

    OpenEXR itself raises a bare RuntimeError ("Unable to open ... for read") for a
    missing, unreadable or damaged file alike, so the common cases are told apart first.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no such EXR file: {path}")
    if not path.is_file():
        raise ExrError(f"cannot read {path}: not a file")
    if not os.access(path, os.R_OK):
        raise ExrError(f"cannot read {path}: permission denied")
    if not _has_exr_magic(path):
        raise ExrError(f"cannot read {path}: not an OpenEXR file")
    with _stderr_captured() as said:
        try:
            exr = OpenEXR.File(os.fsencode(path), separate_channels=True, header_only=header_only)
        except RuntimeError as exc:
            said.append(str(exc))
            exr = None
    if exr is None or said or not exr.parts:
        reason = next((line for line in said if line), "no image part")
        raise ExrError(f"cannot read {path}: the file is corrupt or truncated ({reason})")
    return exr


_MAGIC = b"\x76\x2f\x31\x01"  # the first 4 bytes of every OpenEXR file


def _has_exr_magic(path: Path) -> bool:
    """OpenEXR.isOpenExrFile, for any file name (it takes only UTF-8 text)."""
    try:
        with open(path, "rb") as f:
            return f.read(4) == _MAGIC
    except OSError as exc:
        raise ExrError(f"cannot read {path}: {exc.strerror or exc}") from exc


@contextmanager
def _stderr_captured() -> Iterator[list[str]]:
    """Collect what C code writes to file descriptor 2 in the block, as lines.

    OpenEXR's C core and its Python binding report a damaged file by printing to stderr
    and returning what they could read; fray turns that into one error naming the file.
    """
    said: list[str] = []
    sys.stderr.flush()
    with tempfile.TemporaryFile() as sink:
        saved = os.dup(2)
        os.dup2(sink.fileno(), 2)
        try:
            yield said
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            text = sink.read().decode("utf-8", "replace")
            said[:0] = [" ".join(line.split()) for line in text.splitlines() if line.strip()]


def read_exr(path: str | os.PathLike[str]) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read every channel (H, W) of the first part and the non-structural header attributes.

    Channels keep their stored type (float32, float16 or uint32). Metadata written by
    :func:`write_exr` comes back as strings; attributes of other writers keep OpenEXR's types.
    """
    path = Path(path)
    with open_exr(path) as exr:
        channels = {name: channel.pixels for name, channel in exr.channels().items()}
        header = dict(exr.header())
    metadata = {k: v for k, v in header.items() if k not in STRUCTURAL_ATTRIBUTES}
    return channels, metadata
