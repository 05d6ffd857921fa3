"""Integrators: how the radiance of a band's camera rays is computed.

An integrator is a function ``radiance(band, origins, dirs, first) -> (n, 3) array``:
the band (`engine.band.Band`: built scene, pixels, spp, seed, statistics, and the
accelerator's threads), its n camera rays and their closest hits (`tracer.Hits`), which
the driver traces once for the first-hit AOVs. It returns each sample's radiance; the
driver averages samples into pixels. An integrator function may carry a `with_hits(band,
origins, dirs)` attribute, which the driver calls first: (radiance, `Hits`) where it
traces the camera rays itself (the path integrator's fused route), None where it does
not. A new integrator is a module here and an entry in `INTEGRATORS`.
"""

from __future__ import annotations

from importlib import import_module

from ...scene.values import check_choice

__all__ = ["INTEGRATORS", "get_integrator"]


class _Registry(dict):
    """name -> integrator function, where a value may be ``".module:function"`` imported on
    first lookup: a render imports (and loads the cached kernels of) only its integrator
    (the path integrator alone defines some 19 numba kernels)."""

    def __getitem__(self, name):
        value = super().__getitem__(name)
        if isinstance(value, str):
            module, _, attr = value.partition(":")
            value = getattr(import_module(module, __name__), attr)
            self[name] = value
        return value


INTEGRATORS = _Registry(whitted=".whitted:radiance", path=".path:radiance")


def get_integrator(name):
    """The integrator function registered as `name`; a ValueError naming the choices."""
    return check_choice(INTEGRATORS, name, "integrator")
