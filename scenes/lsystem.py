"""A plant from a bracketed L-system (the functional L-systems the paper mentions):
string rewriting, then a turtle that draws each F as an exact cylinder.

    axiom X;  X -> F[+X][-X]&[^X]F/X,  F -> FF;  angle 25 degrees
    F: draw forward   + -: turn (about z)   & ^: pitch (about x)   /: roll (about y)
    [ ]: push / pop the turtle

The rewriting is plain string work; the turtle keeps its frame as three Python tuples,
so a plant of thousands of branches costs no per-branch NumPy call.
"""

import math

import fray
from fray.shapes import cylinder, plane, sphere

RULES = {"X": "F[+X][-X]&[^X]F/X", "F": "FF"}
BARK = fray.plastic((0.45, 0.3, 0.18), specular=0.1)
LEAF = fray.matte((0.3, 0.65, 0.25))


def rewrite(axiom, rules, n):
    """The string after n parallel rewriting steps."""
    s = axiom
    for _ in range(n):
        s = "".join(rules.get(c, c) for c in s)
    return s


def _turn(a, b, degrees):
    """Rotate the pair of frame vectors (a, b) by `degrees` in their plane."""
    t = math.radians(degrees)
    c, s = math.cos(t), math.sin(t)
    return (tuple(c * x + s * y for x, y in zip(a, b, strict=True)),
            tuple(c * y - s * x for x, y in zip(a, b, strict=True)))


def turtle(commands, step=0.1, radius=0.025, angle=25.0, taper=0.7):
    """Objects drawn by the turtle: a cylinder per F (thinner inside each bracket), a
    leaf (small sphere) at the end of every X."""
    pos, h, l, u = (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)
    r = radius
    stack, out = [], []
    for c in commands:
        if c == "F":
            end = tuple(p + step * d for p, d in zip(pos, h, strict=True))
            out.append(fray.obj(cylinder(pos, end, r), BARK))
            pos = end
        elif c == "X":
            out.append(fray.obj(sphere(pos, 1.8 * r + 0.01), LEAF))
        elif c in "+-":
            h, l = _turn(h, l, angle if c == "+" else -angle)
        elif c in "&^":
            h, u = _turn(h, u, angle if c == "&" else -angle)
        elif c == "/":
            l, u = _turn(l, u, 2 * angle)
        elif c == "[":
            stack.append((pos, h, l, u, r))
            r *= taper
        elif c == "]":
            pos, h, l, u, r = stack.pop()
    return out


def scene(iterations=5):
    plant = fray.group(turtle(rewrite("X", RULES, int(iterations))), name="plant")
    ground = fray.obj(plane((0.0, 1.0, 0.0), 0.0), fray.matte((0.75, 0.72, 0.66)),
                      name="ground")
    return fray.Scene(
        camera=fray.look_at((0.0, 3.0, 9.5), (0.0, 2.7, 0.0), fov=40.0),
        objects=[ground, plant],
        lights=[fray.point_light((-4.0, 9.0, 7.0), intensity=140.0),
                fray.point_light((5.0, 4.0, 4.0), intensity=25.0)],
        background=fray.Sky((0.85, 0.87, 0.92), (0.4, 0.55, 0.85)),
        ambient=(0.15, 0.15, 0.17),
    )
