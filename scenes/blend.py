"""The paper's Fig. 5: two cylinders in a Ricci blend, Blend(cylx, cyly, 1.7)."""

import fray
from fray import max, pow


def axcyl(a, b):
    return a * a + b * b - 1


def cylx(x, y, z):
    return axcyl(y, z)


def cyly(x, y, z):
    return axcyl(x, z)


def blend(f1, f2, k):
    """Ricci's blend of fields whose surface is at 0: g = f + 1 has its surface at 1, and
    (g1^-k + g2^-k)^(-1/k) is the blended g.  The paper prints the final shift as "+1";
    with a surface at 0 it must be -1 (as the POV-Ray render of Fig. 5 shows)."""
    def f(x, y, z):
        g1 = f1(x, y, z) + 1
        g2 = f2(x, y, z) + 1
        return pow(pow(g1, -k) + pow(g2, -k), -1 / k) - 1
    return f


def scene(k=1.7, extent=2.5):
    shape = blend(cylx, cyly, k)
    capped = lambda x, y, z: max(shape(x, y, z), abs(x) - extent, abs(y) - extent)  # noqa: E731
    return fray.Scene(
        camera=fray.look_at((5.0, 4.0, 7.0), (0.0, 0.0, 0.0), fov=40),
        objects=[fray.obj(fray.implicit(capped), fray.plastic((0.3, 0.55, 0.9), specular=0.5),
                          name="blend")],
        lights=[fray.point_light((6.0, 8.0, 6.0), intensity=120.0),
                fray.point_light((-6.0, 3.0, 2.0), intensity=30.0)],
        background=fray.Sky((0.35, 0.35, 0.4), (0.12, 0.12, 0.2)),
        ambient=(0.1, 0.1, 0.1),
    )
