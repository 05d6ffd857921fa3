"""The result of a render: linear beauty, alpha, AOVs and metadata, saved as EXR + PNG preview."""

from __future__ import annotations

import os
import re
import threading
from collections.abc import Iterator, Mapping
from contextlib import ExitStack
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..io.atomic import OutputError, atomic_write
from ..io.exr import ExrError, read_exr, write_exr
from ..io.png import check_exposure, write_png

__all__ = ["AOV_CHANNELS", "DEPTH_MISS", "Image"]

# EXR channel names of the standard AOVs, in component order (layer.channel, as Nuke and
# Blender name them). object.id is a single float32 channel holding integer ids.
AOV_CHANNELS: dict[str, tuple[str, ...]] = {
    "depth": ("depth.Z",),
    "normal": ("normal.X", "normal.Y", "normal.Z"),
    "albedo": ("albedo.R", "albedo.G", "albedo.B"),
    "object_id": ("object.id",),
    "noisy": ("noisy.R", "noisy.G", "noisy.B"),  # the beauty before denoising
}

# Depth written to EXR where a ray hit nothing. In memory a miss is +inf; on disk it is the
# largest float32, like the large finite value Blender writes, because compositing filters
# (defocus, fog) turn inf into NaN. Image.load maps it back to inf, so the round trip is exact.
DEPTH_MISS = np.finfo(np.float32).max

# Channels kept 32-bit in half files: ids must survive exactly (half is exact only up to
# 2048), and half tops out at 65504 and has 11-bit precision, too little for depth.
_FULL_FLOAT = ("object.id", "depth.Z")

class _Background(threading.Thread):
    """``fn(*args, **kwargs)`` on its own thread; `result` joins it and re-raises.

    The PNG preview is encoded while the EXR is written: both release the GIL (numpy,
    zlib, OpenEXR), so on a second core the save takes the longer of the two."""

    def __init__(self, fn, *args, **kwargs) -> None:
        super().__init__(name="fray-save", daemon=True)
        self._call = (fn, args, kwargs)
        self._error: BaseException | None = None
        self.start()

    def run(self) -> None:
        fn, args, kwargs = self._call
        try:
            fn(*args, **kwargs)
        except BaseException as exc:  # re-raised on the caller's thread
            self._error = exc

    def result(self) -> None:
        self.join()
        if self._error is not None:
            raise self._error


_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_INT_KEYS = ("spp", "seed", "width", "height", "rows_done", "step_limit_rays", "nan_rays")
_FLOAT_KEYS = ("render_time",)


def _extra_channels(name: str, components: int) -> tuple[str, ...]:
    """EXR channels of an AOV fray does not know: ``name`` or ``name.X/Y/Z``."""
    return (name,) if components == 1 else (f"{name}.X", f"{name}.Y", f"{name}.Z")


def _storable(metadata: Mapping[str, Any]) -> dict[str, Any]:
    """Metadata whose text EXR and PNG can hold: a file name that is not UTF-8 (its bytes
    kept by Python as surrogates) is written with those bytes escaped, not refused."""
    out = {}
    for key, value in metadata.items():
        if isinstance(value, str):
            value = value.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
        out[key] = value
    return out


def _parse_metadata(metadata: Mapping[str, Any]) -> dict[str, Any]:
    """EXR metadata is text; give the keys fray itself writes their numeric type back."""
    parsed = dict(metadata)
    for keys, kind in ((_INT_KEYS, int), (_FLOAT_KEYS, float)):
        for key in keys:
            value = parsed.get(key)
            if isinstance(value, str):
                try:
                    parsed[key] = kind(value)
                except ValueError:
                    pass  # not written by fray; keep the text as it is
    return parsed


class Image:
    """A rendered image: what every renderer returns and what ``fray render`` saves.

    ``beauty`` is (H, W, 3) float32 linear RGB, ``alpha`` (H, W) float32 coverage
    (1 where the camera saw geometry). ``aovs`` maps names to float32 arrays; the
    standard ones are ``depth`` (H, W) ray distance, +inf where nothing was hit (written
    to EXR as :data:`DEPTH_MISS`), ``normal`` (H, W, 3) unit shading normals (0 for
    misses), ``albedo`` (H, W, 3) and ``object_id`` (H, W) integer-valued, -1 for the
    background. Other AOVs of shape (H, W) or (H, W, 3) are allowed too. ``metadata``
    always has ``renderer``, ``width`` and ``height``; renderers add ``spp``, ``seed``,
    ``render_time``, ``scene`` and anything else worth keeping with the pixels.
    """

    def __init__(
        self,
        beauty: np.ndarray,
        alpha: np.ndarray | None = None,
        aovs: Mapping[str, np.ndarray] | None = None,
        metadata: Mapping[str, Any] | None = None,
    ) -> None:
        beauty = np.asarray(beauty, dtype=np.float32)
        if beauty.ndim != 3 or beauty.shape[2] != 3 or 0 in beauty.shape:
            raise ValueError(f"beauty must have shape (H, W, 3), got {beauty.shape}")
        shape = beauty.shape[:2]
        if alpha is None:
            alpha = np.ones(shape, dtype=np.float32)
        alpha = np.asarray(alpha, dtype=np.float32)
        if alpha.shape != shape:
            raise ValueError(f"alpha must have shape {shape}, got {alpha.shape}")
        self.beauty = beauty
        self.alpha = alpha
        self.aovs: dict[str, np.ndarray] = {}
        for name, data in (aovs or {}).items():
            array = np.asarray(data, dtype=np.float32)
            if name in AOV_CHANNELS:
                components = len(AOV_CHANNELS[name])
            elif (
                not isinstance(name, str)
                or not _NAME.match(name)
                or name in ("beauty", "alpha", "R", "G", "B", "A")
            ):
                raise ValueError(f"AOV name {name!r} is not a plain identifier or is taken")
            else:
                components = 1 if array.ndim == 2 else array.shape[-1]
            expected = shape if components == 1 else (*shape, components)
            if array.shape != expected or components not in (1, 3):
                raise ValueError(f"AOV {name!r} must have shape {expected}, got {array.shape}")
            self.aovs[name] = array
        self.metadata: dict[str, Any] = {"renderer": f"fray {__version__}", **(metadata or {})}
        self.metadata["width"], self.metadata["height"] = self.width, self.height

    @property
    def width(self) -> int:
        """Pixels across."""
        return int(self.beauty.shape[1])

    @property
    def height(self) -> int:
        """Pixels down."""
        return int(self.beauty.shape[0])

    @property
    def names(self) -> list[str]:
        """Everything ``image[name]`` accepts."""
        return ["beauty", "alpha", *self.aovs]

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "beauty":
            return self.beauty
        if name == "alpha":
            return self.alpha
        try:
            return self.aovs[name]
        except KeyError:
            raise KeyError(f"no AOV {name!r} in this image; it has {self.names}") from None

    def __contains__(self, name: object) -> bool:
        return name in ("beauty", "alpha") or name in self.aovs

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __repr__(self) -> str:
        return f"Image({self.width}x{self.height}, aovs={list(self.aovs)})"

    def _repr_png_(self) -> bytes:
        """The beauty as sRGB PNG bytes, so that Jupyter shows a rendered image itself."""
        from ..io.png import encode_png, to_srgb8

        return encode_png(to_srgb8(self.beauty))

    def exr_channels(self) -> dict[str, np.ndarray]:
        """The (H, W) channels :meth:`save` writes, keyed by EXR channel name."""
        channels = {
            "R": self.beauty[..., 0],
            "G": self.beauty[..., 1],
            "B": self.beauty[..., 2],
            "A": self.alpha,
        }
        for name, data in self.aovs.items():
            if name == "depth":
                data = np.where(np.isposinf(data), DEPTH_MISS, data)
            names = AOV_CHANNELS.get(name) or _extra_channels(name, 1 if data.ndim == 2 else 3)
            if data.ndim == 2:
                channels[names[0]] = data
            else:
                channels.update((n, data[..., i]) for i, n in enumerate(names))
        return channels

    def save(
        self,
        path: str | os.PathLike[str],
        half: bool = False,
        exposure: float = 0.0,
        preview: bool = True,
    ) -> list[Path]:
        """Write the EXR and, unless ``preview=False``, an sRGB PNG with the same stem.

        ``half`` stores colour and normals as 16-bit floats (depth and ids stay 32-bit);
        ``exposure`` (stops) affects the preview only, the EXR keeps the linear values.
        Both files are replaced together only after both were written, so a failure
        leaves neither half-written. Returns the paths written, EXR first.
        """
        path = Path(path)
        if path.suffix.lower() != ".exr":
            raise OutputError(
                f"cannot save {path}: an image is saved as .exr (got {path.suffix!r})"
            )
        targets = [path] + ([path.with_suffix(".png")] if preview else [])
        metadata = _storable(self.metadata)
        if preview:
            check_exposure(exposure)  # before any file is touched
        with ExitStack() as stack:
            temps = [stack.enter_context(atomic_write(target)) for target in targets]
            png = _Background(write_png, temps[1], self.beauty, exposure=exposure,
                              metadata=metadata) if preview else None
            try:
                write_exr(temps[0], self.exr_channels(), metadata, half=half,
                          full_float=_FULL_FLOAT)
            except BaseException:
                if png is not None:
                    png.join()  # before the temporary files are removed
                raise
            if png is not None:
                png.result()
        return targets

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Image:
        """Read an EXR written by :meth:`save` (or any EXR with R, G, B) back into an Image."""
        channels, metadata = read_exr(path)
        channels = {k: np.asarray(v, dtype=np.float32) for k, v in channels.items()}
        missing = [c for c in "RGB" if c not in channels]
        if missing:
            raise ExrError(f"cannot load {path} as an image: no channel {', '.join(missing)}")
        beauty = np.stack([channels.pop(c) for c in "RGB"], axis=-1)
        alpha = channels.pop("A", None)
        aovs: dict[str, np.ndarray] = {}
        for name, names in AOV_CHANNELS.items():
            if all(n in channels for n in names):
                data = [channels.pop(n) for n in names]
                aovs[name] = data[0] if len(data) == 1 else np.stack(data, axis=-1)
        if "depth" in aovs:
            aovs["depth"] = np.where(aovs["depth"] >= DEPTH_MISS, np.inf, aovs["depth"]).astype(
                np.float32
            )
        for name in sorted({n.rsplit(".", 1)[0] for n in channels}):
            if not _NAME.match(name) or name in aovs or name in ("beauty", "alpha"):
                continue
            names = _extra_channels(name, 3)
            if name in channels:
                aovs[name] = channels.pop(name)
            elif all(n in channels for n in names):
                aovs[name] = np.stack([channels.pop(n) for n in names], axis=-1)
        return cls(beauty, alpha, aovs, _parse_metadata(metadata))
