"""numba kernels of light emission shared by the integrators: the spot light's profile.

Both integrators treat a spot light as a point light (one shadow ray, a delta light in
the path integrator) whose intensity is scaled by `spot_profile`; keeping the profile in
one place keeps their images of the same spot in agreement."""

import numba

from .layout import LIGHT_AXIS, LIGHT_COS_FALLOFF, LIGHT_COS_RADIUS, LIGHT_TIGHTNESS
from .vecmath import dot, load3

__all__ = ["spot_profile"]


@numba.njit(cache=True)
def spot_profile(lights, li, w):
    """Fraction of spot light li's intensity that reaches a point seen from the light
    along -w (w: unit direction from the point to the light): POV-Ray's spotlight,
    cos^tightness times the smoothstep in cos from 0 at cos(falloff) to 1 at cos(radius)
    (POV-Ray's cubic_spline, pbrt-v4's SmoothStep); 0 behind the light."""
    c = -dot(w, load3(lights, li, LIGHT_AXIS))
    lo = lights[li, LIGHT_COS_FALLOFF]
    hi = lights[li, LIGHT_COS_RADIUS]
    if c <= 0.0 or c < lo:
        return 0.0
    s = 1.0
    if c < hi:
        u = (c - lo) / (hi - lo)
        s = u * u * (3.0 - 2.0 * u)
    t = lights[li, LIGHT_TIGHTNESS]
    return s * c**t if t > 0.0 else s
