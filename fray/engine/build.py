"""Scene -> render-ready data: world-space meshes in one Embree geometry, exact shapes in
one quadric BVH, traced implicit surfaces, and per-object material and light tables for
the numba shading kernels.

The group tree is walked once, iteratively (`flatten.walk`); each leaf costs a few list
appends. Errors name the leaf's path in the tree (``fern[2][0][1]: cone radius is NaN``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..expr import trace_scalar
from ..expr.node import substitute
from ..expr.trace import X, Y, Z
from ..geometry.mesh import Mesh
from ..scene.environment import Environment
from ..scene.lights import DirectionalLight, PointLight, RectLight, SphereLight, SpotLight
from ..scene.materials import Material
from ..scene.objects import Implicit, Object
from ..scene.transform import transform_box
from ..scene.values import MAX_COORDINATE
from ..shapes import ANALYTIC
from . import envmap, texturing
from . import layout as L
from . import quadric_layout as ql
from .embree import MeshAccelerator
from .flatten import Quadrics, leaf_path, path, walk
from .implicit import ImplicitSurface
from .proxies import area_table, implicit_proxy, proxy_table, quadric_proxy

__all__ = ["BuiltScene", "build"]


@dataclass
class BuiltScene:
    accelerator: MeshAccelerator
    mesh_objects: np.ndarray  # geomID -> object id
    implicits: list  # ImplicitSurface, one per implicit object
    implicit_objects: np.ndarray  # implicit index -> object id
    materials: np.ndarray  # (n_objects, MATERIAL_WIDTH): columns in layout.MAT_*
    lights: np.ndarray  # (n_lights, LIGHT_WIDTH): columns in layout.LIGHT_*
    names: object  # names[object id] -> str (its name, or "object <id>")
    scale: float  # size of the scene, for epsilons
    quadrics: QuadricAccelerator | None = None  # noqa: F821  (bvh.py, imported on use)
    quadric_objects: np.ndarray | None = None  # quadric row -> object id
    texturing: texturing.Texturing | None = None  # None: no textured material
    # lights only the path integrator samples (emissive meshes, the environment map), in
    # the light table's layout; emitter_of[object id] is its row there (-1: none), tris the
    # emissive meshes' triangles (layout.TRI_*), environment the map's tables (or None)
    emitters: np.ndarray | None = None
    emitter_of: np.ndarray | None = None
    emitter_tris: np.ndarray | None = None
    environment: envmap.EnvTables | None = None


class _Names:
    """Object names without a string per unnamed object."""

    def __init__(self, n: int, named: dict) -> None:
        self._n, self._named = n, named

    def __len__(self) -> int:
        return self._n

    def __getitem__(self, i: int) -> str:
        if not -self._n <= i < self._n:
            raise IndexError(i)
        i %= self._n
        return self._named.get(i, f"object {i}")


# Bytes per exact shape while building (rows, leaf-order copy, boxes, BVH nodes, the
# flattening lists and the per-object material row), measured on the galaxy; and the
# share of free memory a build may take.
_BYTES_PER_QUADRIC = 1100
# Emissive shapes beyond this many (a field of emissive boxes) are found by BSDF samples
# only: each proxy light is built in Python (1-13 ms) whatever the integrator
MAX_PROXIES = 256
_MEMORY_SHARE = 0.8


def _free_memory() -> int | None:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def _check_memory(n_quadrics: int) -> None:
    """Refuse a scene that would not fit, before the accelerators are built."""
    need = n_quadrics * _BYTES_PER_QUADRIC
    free = _free_memory()
    if free is not None and need > _MEMORY_SHARE * free:
        raise MemoryError(f"scene too large: {n_quadrics:,} shapes need about "
                          f"{need / 2**30:.1f} GiB to build, {free / 2**30:.1f} GiB is free")


def world_implicit(shape: Implicit, m, name):
    """The implicit object in world space: its field traced and composed with M^-1 (a
    substitution on the DAG), with its box; what the tracer and the polygonizer use."""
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
    row[L.MAT_ROUGHNESS] = mt.roughness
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
    elif isinstance(li, SpotLight):
        row[L.LIGHT_KIND] = L.LIGHT_SPOT
        row[pos] = li.position
        row[L.LIGHT_AXIS:L.LIGHT_AXIS + 3] = li.axis
        row[L.LIGHT_COS_RADIUS] = li.cos_radius
        row[L.LIGHT_COS_FALLOFF] = li.cos_falloff
        row[L.LIGHT_TIGHTNESS] = li.tightness
        row[L.LIGHT_SOLID_ANGLE] = li.solid_angle()
    else:
        raise TypeError(f"cannot render a {type(li).__name__} light")
    row[L.LIGHT_RGB:L.LIGHT_RGB + 3] = np.asarray(li.color) * li.intensity
    return row


def _emitters(meshes, mesh_ids, mats, n_obj, env, quadrics, quadric_ids, xforms, implicits,
              implicit_ids):
    """(emitters, emitter_of, triangles): a LIGHT_MESH row per mesh whose material emits
    (constant part), sampled by area over its triangles, a LIGHT_SHAPE_SPHERE row per
    emissive exact sphere without an affine map, sampled in its cone, a LIGHT_PROXY row
    per other emissive exact shape but planes and per emissive implicit surface, sampled
    by area on its proxy mesh (`proxies`; the first MAX_PROXIES of them, implicits first:
    each costs a mesh and a BVH built here in Python), and a LIGHT_ENV row for the map."""
    rows, tris, of = [], [np.zeros((0, L.TRI_WIDTH))], np.full(n_obj, -1, dtype=np.int64)
    first = 0

    def emission(oid):
        return mats[oid, L.MAT_EMISSION:L.MAT_EMISSION + 3]

    def area_light(oid, kind, v):
        nonlocal first
        if not len(v):
            return None
        if kind == L.LIGHT_PROXY:
            t, count, total = proxy_table(v, first)
        else:
            (t, total), count = area_table(v), len(v)
        if not total > 0:
            return None
        row = np.zeros(L.LIGHT_WIDTH)
        row[L.LIGHT_KIND] = kind
        row[L.LIGHT_RGB:L.LIGHT_RGB + 3] = emission(oid)
        row[L.LIGHT_SAMPLES] = 1
        row[L.LIGHT_AREA] = total
        row[L.LIGHT_FIRST], row[L.LIGHT_COUNT] = first, count
        of[oid] = len(rows)
        rows.append(row)
        tris.append(t)
        first += len(t)
        return row

    for mesh, oid in zip(meshes, mesh_ids, strict=True):
        if emission(oid).max() > 0 and mesh.n_faces:
            area_light(oid, L.LIGHT_MESH, np.asarray(mesh.vertices, dtype=np.float64)[
                np.asarray(mesh.faces)])
    proxies = []
    for surface, oid in zip(implicits, implicit_ids, strict=True):
        if emission(oid).max() > 0 and len(proxies) < MAX_PROXIES:
            v = implicit_proxy(surface)
            proxies.append((oid, None if v is None else (v, True)))
    for q in np.flatnonzero(quadrics[:, ql.KIND] != ql.PLANE):
        if len(proxies) < MAX_PROXIES and emission(quadric_ids[q]).max() > 0 and not (
                quadrics[q, ql.KIND] == ql.SPHERE and quadrics[q, ql.XF] < 0):
            proxies.append((quadric_ids[q], quadric_proxy(quadrics[q], xforms)))
    for oid, proxy in proxies:
        row = None if proxy is None else area_light(oid, L.LIGHT_PROXY, proxy[0])
        if row is not None:
            row[L.LIGHT_SOLID_ANGLE] = (1 if proxy[1] else 2) * np.pi * row[L.LIGHT_AREA]
            row[L.LIGHT_OBJECT] = oid
    for q in np.flatnonzero((quadrics[:, ql.KIND] == ql.SPHERE) & (quadrics[:, ql.XF] < 0)):
        oid = quadric_ids[q]
        le = emission(oid)
        if not le.max() > 0:
            continue
        row = np.zeros(L.LIGHT_WIDTH)
        row[L.LIGHT_KIND] = L.LIGHT_SHAPE_SPHERE
        row[L.LIGHT_POS:L.LIGHT_POS + 3] = quadrics[q, ql.SPHERE_C:ql.SPHERE_C + 3]
        row[L.LIGHT_RADIUS] = quadrics[q, ql.SPHERE_R]
        row[L.LIGHT_RGB:L.LIGHT_RGB + 3] = le
        row[L.LIGHT_SAMPLES] = 1
        of[oid] = len(rows)
        rows.append(row)
    if env is not None:
        row = np.zeros(L.LIGHT_WIDTH)
        row[L.LIGHT_KIND] = L.LIGHT_ENV
        row[L.LIGHT_RGB:L.LIGHT_RGB + 3] = envmap.mean_radiance(env)
        row[L.LIGHT_SAMPLES] = 1
        rows.append(row)
    return (np.array(rows).reshape(-1, L.LIGHT_WIDTH), of,
            np.ascontiguousarray(np.concatenate(tris)))


def _in_range(mesh, label):
    """The mesh, if Embree's float32 frame can hold it: beyond MAX_COORDINATE a vertex
    would shift every other object's precision (or, past float32's range, hide them)."""
    if mesh.n_vertices:
        far = float(np.abs(mesh.vertices).max())
        if not far <= MAX_COORDINATE:
            raise ValueError(f"{label}: mesh vertices reach {far:.3g}, beyond fray's range of "
                             f"{MAX_COORDINATE:.0e} from the origin (for an endless floor use "
                             "fray.shapes.plane, an exact half-space)")
    return mesh


def _world(mesh, m):
    return mesh if m is None or np.allclose(m, np.eye(4)) else mesh.transformed(m)


def build(scene, threads=None) -> BuiltScene:
    objects = tuple(scene.objects)
    meshes, mesh_ids, implicits, imp_ids = [], [], [], []
    mat_of, mat_list, mat_idx, named, world = {}, [], [], {}, []
    quads = Quadrics()
    add_quadric = quads.add
    oid = -1
    for oid, (o, m, stack) in enumerate(walk(objects)):  # noqa: B007 (oid counts leaves)
        if not isinstance(o, Object):
            raise TypeError(f"{path(objects, stack)}: a scene holds objects and groups, "
                            f"got {type(o).__name__}")
        mt = o.material
        k = mat_of.get(id(mt))
        if k is None:
            if not isinstance(mt, Material):
                raise TypeError(f"{o.name or path(objects, stack)}: material must be a "
                                f"fray.Material, got {type(mt).__name__}")
            k = mat_of[id(mt)] = len(mat_list)
            mat_list.append(mt)
        mat_idx.append(k)
        world.append(m)
        if o.name is not None:
            named[oid] = o.name
        shape = o.shape
        if isinstance(shape, ANALYTIC):
            add_quadric(shape, m, oid)
            continue
        label = o.name or path(objects, stack)
        if isinstance(shape, Mesh):
            meshes.append(_in_range(_world(shape, m), label))
            mesh_ids.append(oid)
        elif hasattr(shape, "closed") and hasattr(shape, "s_range"):  # a parametric Surface
            meshes.append(_in_range(_world(_tessellate(o), m), label))
            mesh_ids.append(oid)
        elif isinstance(shape, Implicit) or callable(shape):
            imp = shape if isinstance(shape, Implicit) else Implicit(shape)
            try:
                implicits.append(world_implicit(imp, np.eye(4) if m is None else m, label))
            except (TypeError, ValueError) as e:
                raise type(e)(f"{label}: {e}") from None
            imp_ids.append(oid)
        else:
            raise TypeError(f"{label}: cannot render a {type(shape).__name__}; expected a Mesh, "
                            "a parametric Surface, a fray.shapes shape or an implicit field")
    n_obj = oid + 1
    _check_memory(len(quads))
    try:
        rows, xforms, q_ids = quads.rows()
    except ValueError as e:
        msg = str(e)
        if msg.startswith("object "):
            head, _, rest = msg.partition(": ")
            msg = f"{leaf_path(objects, int(head.split()[1]))}: {rest}"
        raise ValueError(msg) from None
    acc = MeshAccelerator(meshes, threads=threads)
    qacc = None
    if len(rows):
        from .bvh import QuadricAccelerator  # its 25 kernels load only for scenes of shapes

        qacc = QuadricAccelerator(rows, xforms, map=acc.map)
    boxes = [acc.bounds] if meshes else []
    if qacc is not None and (rows[:, ql.KIND] != ql.PLANE).any():
        boxes.append(qacc.bounds)
    boxes += [(s.lo, s.hi) for s in implicits]
    if boxes:
        lo = np.min([b[0] for b in boxes], axis=0)
        hi = np.max([b[1] for b in boxes], axis=0)
        scale = float(np.linalg.norm(hi - lo)) or 1.0
    else:
        scale = 1.0
    lights = np.array([_light_row(li) for li in scene.lights]).reshape(-1, L.LIGHT_WIDTH)
    rows_of = np.array([_material_row(texturing.constant_part(mt)) for mt in mat_list])
    mats = np.take(rows_of.reshape(-1, L.MATERIAL_WIDTH), np.array(mat_idx, dtype=np.int64),
                   axis=0)
    names = _Names(n_obj, named)
    env = envmap.tables(scene.background) if isinstance(scene.background, Environment) \
        else None
    emitters, emitter_of, tris = _emitters(meshes, mesh_ids, mats, n_obj, env, rows, q_ids,
                                           xforms, implicits, imp_ids)
    textures = None
    if any(mt.textured for mt in mat_list):
        eye = np.eye(4)
        textures = texturing.prepare(
            [(mat_list[k], eye if w is None else w, names[i])
             for i, (k, w) in enumerate(zip(mat_idx, world, strict=True))])
    return BuiltScene(acc, np.array(mesh_ids, dtype=np.int32), implicits,
                      np.array(imp_ids, dtype=np.int32), mats, lights, names, scale, qacc,
                      q_ids, textures, emitters, emitter_of, tris, env)
