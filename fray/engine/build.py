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
from . import layout as L
from . import texturing
from .embree import MeshAccelerator
from .implicit import ImplicitSurface

__all__ = ["BuiltScene", "build"]


@dataclass
class BuiltScene:
    accelerator: MeshAccelerator
    mesh_objects: np.ndarray  # geomID -> object id
    implicits: list  # ImplicitSurface, one per implicit object
    implicit_objects: np.ndarray  # implicit index -> object id
    materials: np.ndarray  # (n_objects, MATERIAL_WIDTH): columns in layout.MAT_*
    lights: np.ndarray  # (n_lights, LIGHT_WIDTH): columns in layout.LIGHT_*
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


def _material_row(mt):
    row = np.empty(L.MATERIAL_WIDTH)
    row[L.MAT_COLOR:L.MAT_COLOR + 3] = mt.color
    row[L.MAT_DIFFUSE] = mt.diffuse
    row[L.MAT_SPECULAR] = mt.specular
    row[L.MAT_SHININESS] = mt.shininess
    row[L.MAT_REFLECTION] = mt.reflection
    row[L.MAT_METALLIC] = float(mt.metallic)
    row[L.MAT_TRANSMISSION] = mt.transmission
    row[L.MAT_IOR] = mt.ior
    row[L.MAT_AMBIENT] = mt.ambient
    row[L.MAT_EMISSION:L.MAT_EMISSION + 3] = mt.emission
    return row


def _light_row(li):
    """Columns a light's kind does not use stay 0."""
    row = np.zeros(L.LIGHT_WIDTH)
    pos = slice(L.LIGHT_POS, L.LIGHT_POS + 3)
    row[L.LIGHT_SAMPLES] = 1
    if isinstance(li, PointLight):
        row[L.LIGHT_KIND] = L.LIGHT_POINT
        row[pos] = li.position
    elif isinstance(li, DirectionalLight):
        row[L.LIGHT_KIND] = L.LIGHT_DIRECTIONAL
        row[pos] = li.direction
    elif isinstance(li, SphereLight):
        row[L.LIGHT_KIND] = L.LIGHT_SPHERE
        row[pos] = li.center
        row[L.LIGHT_RADIUS] = li.radius
        row[L.LIGHT_SAMPLES] = li.samples
    elif isinstance(li, RectLight):
        row[L.LIGHT_KIND] = L.LIGHT_RECT
        row[pos] = li.corner
        row[L.LIGHT_EDGE1:L.LIGHT_EDGE1 + 3] = li.edge1
        row[L.LIGHT_EDGE2:L.LIGHT_EDGE2 + 3] = li.edge2
        row[L.LIGHT_SAMPLES] = li.samples
    else:
        raise TypeError(f"cannot render a {type(li).__name__} light")
    row[L.LIGHT_RGB:L.LIGHT_RGB + 3] = np.asarray(li.color) * li.intensity
    return row


def build(scene, threads=None) -> BuiltScene:
    flat = []
    _flatten(scene.objects, np.eye(4), None, flat)
    meshes, mesh_ids, implicits, imp_ids, mats, names = [], [], [], [], [], []
    for oid, (o, m) in enumerate(flat):
        name = o.name or f"object {oid}"
        names.append(name)
        mats.append(_material_row(texturing.constant_part(o.material)))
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
    lights = np.array([_light_row(li) for li in scene.lights]).reshape(-1, L.LIGHT_WIDTH)
    built = BuiltScene(acc, np.array(mesh_ids, dtype=np.int32), implicits,
                       np.array(imp_ids, dtype=np.int32),
                       np.array(mats, dtype=np.float64).reshape(-1, L.MATERIAL_WIDTH),
                       lights, names, scale)
    built.texturing = texturing.prepare(
        [(o.material, m, nm) for (o, m), nm in zip(flat, names, strict=True)])
    return built
