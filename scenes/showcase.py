"""Showcase: a mirror sphere, a glass sphere, a cone and an implicit torus on a checker-free
ground, lit by a soft sphere light and a point light."""

import fray
from fray.geometry.primitives import cone, plane, sphere


def torus(major, minor):
    """The implicit torus, written as a plain function of (x, y, z)."""
    def f(x, y, z):
        q = fray.sqrt(x * x + z * z) - major
        return fray.sqrt(q * q + y * y) - minor
    return f


def scene(torus_major=0.7, torus_minor=0.25, ior=1.5):
    ground = fray.obj(plane(size=400.0), fray.matte((0.75, 0.72, 0.68)), name="ground")
    chrome = fray.obj(sphere((-1.6, 0.9, 0.2), 0.9, segments=128, rings=64),
                      fray.mirror(0.85), name="mirror sphere")
    crystal = fray.obj(sphere((0.35, 0.75, 1.5), 0.75, segments=128, rings=64),
                       fray.glass(ior), name="glass sphere")
    spike = fray.obj(cone((1.9, 0.0, -0.6), 0.6, (1.9, 1.8, -0.6), 0.0, segments=96),
                     fray.plastic((0.85, 0.3, 0.15), specular=0.6), name="cone")
    ring = fray.obj(fray.implicit(torus(torus_major, torus_minor),
                                  bounds=((-1.0, -0.3, -1.0), (1.0, 0.3, 1.0))),
                    fray.plastic((0.2, 0.45, 0.85), specular=0.7, shininess=120),
                    name="implicit torus").rotate((1, 0, 0), 60).translate((0.3, 1.1, -1.4))
    return fray.Scene(
        camera=fray.look_at((0.5, 2.6, 7.0), (0.2, 0.8, 0.0), fov=38),
        objects=[ground, chrome, crystal, spike, ring],
        lights=[fray.sphere_light((-4.0, 7.0, 5.0), 0.8, intensity=60.0, samples=16),
                fray.point_light((5.0, 4.0, 3.0), intensity=12.0)],
        background=fray.Sky((0.85, 0.88, 0.95), (0.35, 0.5, 0.85)),
        ambient=(0.12, 0.12, 0.14),
    )
