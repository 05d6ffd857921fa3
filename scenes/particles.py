"""The screw of Fig. 4 covered in Witkin-Heckbert particles (or, mode=mesh, polygonized)."""

import dataclasses

import numpy as np

import fray
from fray.geometry.primitives import sphere
from fray.polygonize import polygonize
from fray.polygonize.particles import particles
from fray.scene.loader import load_scene


def _spheres(points, radius, segments=12, rings=6):
    """One mesh of small spheres at `points` (a unit sphere tiled with NumPy)."""
    unit = sphere((0.0, 0.0, 0.0), 1.0, segments, rings)
    k, nv = len(points), len(unit.vertices)
    verts = (unit.vertices[None] * radius + points[:, None]).reshape(-1, 3)
    faces = (unit.faces[None] + nv * np.arange(k)[:, None, None]).reshape(-1, 3)
    normals = np.broadcast_to(unit.normals, (k, nv, 3)).reshape(-1, 3)
    return fray.Mesh(verts, faces, normals, name="particles")


def scene(mode="particles", count=1000, depth=7, iterations=100):
    """mode=particles: the ray-traced screw under `count` particles; mode=mesh: the screw
    as the polygonizer's mesh at `depth` (compare with `fray render screw`)."""
    base = load_scene("screw")[0]
    screw = base.objects[0]
    field, bounds = screw.shape.field, screw.shape.bounds
    if mode == "mesh":
        mesh = polygonize(field, depth=int(depth), bounds=bounds).mesh("screw mesh")
        objects = [dataclasses.replace(screw, shape=mesh, name="screw mesh")]
    elif mode == "particles":
        p = particles(field, int(count), int(iterations), bounds=bounds)
        dots = _spheres(p.points, 0.45 * float(np.median(p.radii)))
        objects = [dataclasses.replace(screw, material=fray.plastic((0.35, 0.3, 0.25))),
                   fray.obj(dots, fray.plastic((0.9, 0.2, 0.15), specular=0.6),
                            name="particles")]
    else:
        raise ValueError(f"mode must be 'particles' or 'mesh', got {mode!r}")
    return dataclasses.replace(base, objects=objects)
