"""Denoising a rendered image with Intel Open Image Denoise (the PyPI package `pyoidn`),
guided by its albedo and normal AOVs.

pyoidn (an 84 MB wheel: the OIDN libraries) is imported on the first denoise only, so a
render that does not denoise does not pay its 0.3 s import. OIDN's RT filter runs in
HDR mode: without it the filter takes the colour as display-referred and clamps it to
1. The path integrator's albedo and normal are those of the first non-delta vertex of
each path (what a mirror or glass shows), Whitted's those of the first hit.
"""

from __future__ import annotations

import numpy as np

from .image import Image

__all__ = ["denoise", "denoise_image", "DenoiseError"]


class DenoiseError(RuntimeError):
    """OIDN is not installed or failed."""


def _oidn():
    try:
        import pyoidn
    except ImportError as e:  # pragma: no cover - a dependency; only a broken install
        raise DenoiseError("denoising needs the package pyoidn (pip install pyoidn)") from e
    return pyoidn


def _prefiltered(pyoidn, name, image):
    """The auxiliary image `name` (albedo or normal) denoised by OIDN's RT filter on its
    own, as OIDN's documentation recommends before `cleanAux`."""
    out = np.zeros_like(image)
    with pyoidn.Device() as device:
        device.commit()
        with pyoidn.Filter(device, "RT") as flt:
            flt.set_image(name, image, pyoidn.OIDN_FORMAT_FLOAT3)
            flt.set_image("output", out, pyoidn.OIDN_FORMAT_FLOAT3)
            flt.commit()
            flt.execute()
        error = device.get_error()
    if error:
        raise DenoiseError(f"prefiltering the {name} failed: {error}")
    return out


def denoise(color, albedo=None, normal=None, prefilter=False) -> np.ndarray:
    """The denoised (H, W, 3) float32 HDR colour; albedo is clipped to [0, 1] and normals
    to [-1, 1], the ranges OIDN expects. With `prefilter`, the albedo and normal are
    denoised first and the colour then with OIDN's `cleanAux` (its recommendation for
    noisy guides in final frames)."""
    pyoidn = _oidn()
    color = np.ascontiguousarray(np.maximum(np.nan_to_num(color), 0.0), dtype=np.float32)
    aux = {}
    if albedo is not None:
        aux["albedo"] = np.ascontiguousarray(np.clip(albedo, 0.0, 1.0), dtype=np.float32)
        if normal is not None:  # OIDN takes a normal only together with an albedo
            aux["normal"] = np.ascontiguousarray(np.clip(normal, -1.0, 1.0), dtype=np.float32)
    try:
        if prefilter and aux:
            aux = {k: _prefiltered(pyoidn, k, v) for k, v in aux.items()}
        return pyoidn.denoise(color, hdr=True, clean_aux=prefilter and bool(aux), **aux)
    except (RuntimeError, ValueError, TypeError) as e:
        raise DenoiseError(f"denoising failed: {e}") from e


def denoise_image(img: Image) -> Image:
    """`img` with its beauty denoised; the noisy beauty kept as the AOV (EXR layer)
    `noisy`, and the metadata saying so (denoiser)."""
    pyoidn = _oidn()
    aovs = img.aovs
    out = denoise(img.beauty, aovs.get("albedo"), aovs.get("normal"))
    version = getattr(pyoidn.version, "oidn_version", "")
    meta = {**img.metadata, "denoiser": f"oidn {version}".strip(),
            "denoiser_guides": "+".join(k for k in ("albedo", "normal") if k in aovs)}
    new = Image(out, img.alpha, {**aovs, "noisy": img.beauty}, meta)
    new.stats = getattr(img, "stats", None)
    return new
