"""Section 2.3: Rvachev's R-union of a box and a sphere plus the bump term
a0 / (1 + (F1/a1)^2 + (F2/a2)^2), which fills the crease between them."""

import fray
from fray.fields import box, bump_union, sphere
from fray.scene.studio import studio


def scene(a0=0.35, a1=0.6, a2=0.6):
    cube = box((-1.0, 0.05, -1.0), (1.0, 1.2, 1.0))
    ball = sphere((0.6, 1.3, 0.5), 0.8)
    shape = bump_union(cube, ball, a0, a1, a2)
    return studio([fray.obj(shape, fray.plastic((0.85, 0.45, 0.3), 0.5, 90), name="bump union")],
                  eye=(3.5, 3.2, 5.5), target=(0.0, 0.8, 0.0), fov=38, ground=0.0)
