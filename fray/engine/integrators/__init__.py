"""Integrators: how the radiance of a band's camera rays is computed.

An integrator is a function ``radiance(band, origins, dirs, first) -> (n, 3) array``:
the band (`engine.band.Band`: built scene, pixels, spp, seed, statistics, and the
accelerator's threads), its n camera rays and their closest hits (`tracer.Hits`), which
the driver traces once for the first-hit AOVs. It returns each sample's radiance; the
driver averages samples into pixels. A new integrator is a module here and an entry in
`INTEGRATORS`.
"""

from __future__ import annotations

from . import path, whitted

__all__ = ["INTEGRATORS", "get_integrator"]

INTEGRATORS = {
    "whitted": whitted.radiance,
    "path": path.radiance,
}


def get_integrator(name):
    """The integrator function registered as `name`; a ValueError naming the choices."""
    try:
        return INTEGRATORS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown integrator {name!r}; choose from "
                         f"{', '.join(sorted(INTEGRATORS))}") from None
