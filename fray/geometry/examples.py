"""The paper's section-3 figures as ready meshes, written the way the paper writes them.

Each function returns a `Mesh` (normals and uv included) at a resolution that
renders smoothly at 1080p; scene modules wrap them with materials.
"""

from __future__ import annotations

import math

from fray.expr import AX, AY, AZ, Vec, exp
from fray.expr import rotate as vrotate

from .combine import sierpinski
from .curves import Curve, catrom, circle, crotate, on_surface, square, transl1, translate
from .mesh import Mesh
from .surfaces import coons, deform, intpol, seashell, sphere, torus, tube
from .tessellate import tessellate

__all__ = [
    "EXAMPLES", "torus_mesh", "seashell_mesh", "deformed_sphere_mesh", "knot_director",
    "knot_tube_mesh", "ruled_surface_mesh", "coons_patch_mesh", "sierpinski_mesh",
]


def torus_mesh(rr=2.0, r=0.7, resolution=(160, 80)) -> Mesh:
    """The canonically oriented torus (axis z) of section 3.3."""
    return tessellate(torus(rr, r), resolution=resolution)


def seashell_mesh(kappa=0.1, turns=6.0, resolution=(48, 600)) -> Mesh:
    """Fig. 7: an upright circle beside and below the apex, turned and shrunk by
    exp(kappa phi), so the whorls climb to the origin."""
    gen = translate(crotate(circle(0.6), AX, math.pi / 2), (1.0, 0.0, -1.5))
    return tessellate(seashell(gen, kappa, turns, AZ), resolution=resolution, name="seashell")


def deformed_sphere_mesh(f=0.8, alpha=3.0, beta=0.5, resolution=(128, 256)) -> Mesh:
    """Fig. 8: z stretched by 1 + f exp(-alpha (x^2 + y^2)), then turned about y by
    an angle growing with the transversal radius x^2 + z^2."""

    def df(p):
        x, y, z = p
        z = z * (1 + f * exp(-alpha * (x * x + y * y)))
        return vrotate(Vec(x, y, z), AY, beta * (x * x + z * z))

    return tessellate(deform(sphere(1.0), df), resolution=resolution, name="deformed sphere")


def knot_director(rr=2.0, r=0.8) -> Curve:
    """Fig. 9's director: the torus angles constrained by theta = 2/3 phi (a trefoil)."""
    return on_surface(torus(rr, r), lambda t: 2.0 / 3.0 * t, lambda t: t,
                      (0.0, 6.0 * math.pi), name="toroidal knot")


def knot_tube_mesh(frenet=False, side=0.35, resolution=(16, 720)) -> Mesh:
    """Fig. 9: a square swept along the knot.  frenet=True shows the paper's twist."""
    sf = tube(knot_director(), square(side), frenet=frenet)
    return tessellate(sf, resolution=resolution,
                      name="knot tube (Frenet)" if frenet else "knot tube")


def ruled_surface_mesh(resolution=(128, 16)) -> Mesh:
    """intpol between a circle and a smaller, raised circle turned by 2 radians."""
    top = transl1(crotate(circle(0.6), AZ, 2.0), AZ, 1.5)
    return tessellate(intpol(circle(1.0), top), resolution=resolution, name="ruled surface")


def coons_patch_mesh(resolution=(64, 64)) -> Mesh:
    """A bilinearly blended Coons patch spanned by four Catmull-Rom boundaries."""
    c0 = catrom([(0, 0, 0), (1, 0, 0.5), (2, 0, -0.3), (3, 0, 0)])
    c1 = catrom([(0, 3, 0), (1, 3, -0.5), (2, 3, 0.4), (3, 3, 0)])
    d0 = catrom([(0, 0, 0), (0, 1, 0.6), (0, 2, 0.6), (0, 3, 0)])
    d1 = catrom([(3, 0, 0), (3, 1.5, -0.7), (3, 3, 0)])
    return tessellate(coons(c0, c1, d0, d1), resolution=resolution, name="coons patch")


def sierpinski_mesh(n=5, size=2.0) -> Mesh:
    """Fig. 6: the Sierpinski pyramid, folded together with reduce."""
    return sierpinski(n, size)


EXAMPLES = {
    "torus": torus_mesh,
    "seashell": seashell_mesh,
    "deformed_sphere": deformed_sphere_mesh,
    "knot_tube": knot_tube_mesh,
    "knot_tube_frenet": lambda: knot_tube_mesh(frenet=True),
    "ruled_surface": ruled_surface_mesh,
    "coons_patch": coons_patch_mesh,
    "sierpinski": sierpinski_mesh,
}
