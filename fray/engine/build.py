"""Scene -> render-ready data: world-space meshes in one Embree scene, traced implicit
surfaces, and per-object material and light tables for the numba shading kernels."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..expr import trace_scalar
from ..expr.node import substitute
from ..expr.trace import X, Y, Z
from ..geometry.mesh import Mesh
from ..scene.lights import DirectionalLight, PointLight, RectLight, SphereLight
from ..scene.objects import Group, Implicit, Object
from ..scene.transform import transform_box
from .embree import MeshAccelerator
from .implicit import ImplicitSurface

__all__ = ["BuiltScene", "build", "MATERIAL_FIELDS", "LIGHT_POINT", "LIGHT_DIRECTIONAL",
           "LIGHT_SPHERE", "LIGHT_RECT"]

# columns of the material table, in this order
MATERIAL_FIELDS = ("r", "g", "b", "diffuse", "specular", "shininess", "reflection", "metallic",
                   "transmission", "ior", "ambient", "er", "eg", "eb")
LIGHT_POINT, LIGHT_DIRECTIONAL, LIGHT_SPHERE, LIGHT_RECT = 0, 1, 2, 3


@dataclass
class BuiltScene:
    accelerator: MeshAccelerator
    mesh_objects: np.ndarray  # geomID -> object id
    implicits: list  # ImplicitSurface, one per implicit object
    implicit_objects: np.ndarray  # implicit index -> object id
    materials: np.ndarray  # (n_objects, len(MATERIAL_FIELDS))
    lights: np.ndarray  # (n_lights, 16): type, p(3), e1(3), e2(3), rgb*intensity(3), radius, n
    names: list
    scale: float  # size of the scene, for epsilons


def _flatten(items, parent_m, parent_mat, out):
    for it in items:
        m = parent_m @ it.transform
        if isinstance(it, Group):
            _flatten(it.children, m, it.material or parent_mat, out)
        else:
            out.append((it, m))


def _world_implicit(shape: Implicit, m, name):
    expr = trace_scalar(shape.field)
    bounds = shape.bounds or getattr(shape.field, "bounds", None)
    if not np.allclose(m, np.eye(4)):
        inv = np.linalg.inv(m)
        local = [inv[i, 0] * X + inv[i, 1] * Y + inv[i, 2] * Z + inv[i, 3] for i in range(3)]
        expr = substitute([expr], {"x": local[0], "y": local[1], "z": local[2]})[0]
        if bounds is not None:
            bounds = transform_box(m, *bounds)
    if bounds is None:
        from ..fields.bounds import derive_bounds

        bounds = derive_bounds(expr)
    lo, hi = (np.asarray(b, dtype=np.float64) for b in bounds)
    return ImplicitSurface(expr, lo, hi, name=name)


def _tessellate(o: Object):
    from ..geometry.tessellate import tessellate

    kw = {"resolution": o.resolution} if o.resolution is not None else {}
    return tessellate(o.shape, **kw)


def _light_row(li):
    row = np.zeros(16)
    if isinstance(li, PointLight):
        row[0] = LIGHT_POINT
        row[1:4] = li.position
        row[15] = 1
    elif isinstance(li, DirectionalLight):
        row[0] = LIGHT_DIRECTIONAL
        row[1:4] = li.direction
        row[15] = 1
    elif isinstance(li, SphereLight):
        row[0] = LIGHT_SPHERE
        row[1:4] = li.center
        row[13] = li.radius
        row[15] = li.samples
    elif isinstance(li, RectLight):
        row[0] = LIGHT_RECT
        row[1:4] = li.corner
        row[4:7] = li.edge1
        row[7:10] = li.edge2
        row[15] = li.samples
    row[10:13] = np.asarray(li.color) * li.intensity
    return row


def build(scene, threads=None) -> BuiltScene:
    flat = []
    _flatten(scene.objects, np.eye(4), None, flat)
    meshes, mesh_ids, implicits, imp_ids, mats, names = [], [], [], [], [], []
    for oid, (o, m) in enumerate(flat):
        name = o.name or f"object {oid}"
        names.append(name)
        mt = o.material
        mats.append([*mt.color, mt.diffuse, mt.specular, mt.shininess, mt.reflection,
                     float(mt.metallic), mt.transmission, mt.ior, mt.ambient, *mt.emission])
        shape = o.shape
        if isinstance(shape, Mesh):
            meshes.append(shape.transformed(m) if not np.allclose(m, np.eye(4)) else shape)
            mesh_ids.append(oid)
        elif hasattr(shape, "closed") and hasattr(shape, "s_range"):  # a parametric Surface
            mesh = _tessellate(o)
            meshes.append(mesh.transformed(m) if not np.allclose(m, np.eye(4)) else mesh)
            mesh_ids.append(oid)
        elif isinstance(shape, Implicit) or callable(shape):
            imp = shape if isinstance(shape, Implicit) else Implicit(shape)
            try:
                implicits.append(_world_implicit(imp, m, name))
            except (TypeError, ValueError) as e:
                raise type(e)(f"{name}: {e}") from None
            imp_ids.append(oid)
        else:
            raise TypeError(f"{name}: cannot render a {type(shape).__name__}; expected a Mesh, "
                            "a parametric Surface or an implicit field")
    acc = MeshAccelerator(meshes, threads=threads)
    boxes = [acc.bounds] if meshes else []
    boxes += [(s.lo, s.hi) for s in implicits]
    if boxes:
        lo = np.min([b[0] for b in boxes], axis=0)
        hi = np.max([b[1] for b in boxes], axis=0)
        scale = float(np.linalg.norm(hi - lo)) or 1.0
    else:
        scale = 1.0
    lights = np.array([_light_row(li) for li in scene.lights]).reshape(-1, 16)
    return BuiltScene(acc, np.array(mesh_ids, dtype=np.int32), implicits,
                      np.array(imp_ids, dtype=np.int32),
                      np.array(mats, dtype=np.float64).reshape(-1, len(MATERIAL_FIELDS)),
                      lights, names, scale)
