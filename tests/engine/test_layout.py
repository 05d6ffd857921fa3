"""The table layout (`engine.layout`) against what `build` and the accelerator write:
each named column holds the field it names, and the columns tile each row exactly."""

import numpy as np
import pytest

import fray
from fray.engine import layout as L
from fray.engine.build import build
from fray.engine.embree import MeshAccelerator
from fray.geometry.primitives import sphere

# (first column, width) of every field, restated here rather than read from the module
MATERIAL_SPANS = {"MAT_COLOR": 3, "MAT_DIFFUSE": 1, "MAT_SPECULAR": 1, "MAT_SHININESS": 1,
                  "MAT_REFLECTION": 1, "MAT_METALLIC": 1, "MAT_TRANSMISSION": 1,
                  "MAT_IOR": 1, "MAT_AMBIENT": 1, "MAT_EMISSION": 3, "MAT_ROUGHNESS": 1}
LIGHT_SPANS = {"LIGHT_KIND": 1, "LIGHT_POS": 3, "LIGHT_EDGE1": 3, "LIGHT_EDGE2": 3,
               "LIGHT_RGB": 3, "LIGHT_RADIUS": 1, "LIGHT_SAMPLES": 1, "LIGHT_AREA": 1,
               "LIGHT_FIRST": 1, "LIGHT_COUNT": 1, "LIGHT_AXIS": 3, "LIGHT_COS_RADIUS": 1,
               "LIGHT_COS_FALLOFF": 1, "LIGHT_TIGHTNESS": 1, "LIGHT_SOLID_ANGLE": 1,
               "LIGHT_OBJECT": 1}
VERTEX_SPANS = {"VTX_POS": 3, "VTX_NORMAL": 3, "VTX_UV": 2}
TRI_SPANS = {"TRI_V0": 3, "TRI_EDGE1": 3, "TRI_EDGE2": 3, "TRI_CDF": 1}


@pytest.mark.parametrize("spans, width", [(MATERIAL_SPANS, L.MATERIAL_WIDTH),
                                          (LIGHT_SPANS, L.LIGHT_WIDTH),
                                          (VERTEX_SPANS, L.VERTEX_WIDTH),
                                          (TRI_SPANS, L.TRI_WIDTH)])
def test_columns_tile_the_row(spans, width):
    prefix = next(iter(spans)).split("_")[0] + "_"
    declared = {k for k in vars(L) if k.startswith(prefix) and not k.endswith("WIDTH")}
    kinds = {"LIGHT_POINT", "LIGHT_DIRECTIONAL", "LIGHT_SPHERE", "LIGHT_RECT", "LIGHT_MESH",
             "LIGHT_ENV", "LIGHT_SPOT", "LIGHT_SHAPE_SPHERE", "LIGHT_PROXY"}
    assert declared - kinds == set(spans)
    cols = sorted(c for k, w in spans.items() for c in range(getattr(L, k), getattr(L, k) + w))
    assert cols == list(range(width))


def _scene():
    mt = fray.Material(color=(0.1, 0.2, 0.3), diffuse=0.4, specular=0.5, shininess=6.0,
                       reflection=0.7, metallic=True, transmission=0.8, ior=1.9,
                       ambient=0.25, emission=(1.1, 1.2, 1.3), roughness=0.35)
    lights = [fray.point_light((1, 2, 3), color=(1, 0.5, 0.25), intensity=2.0),
              fray.directional_light((0, -1, 0.5), intensity=3.0),
              fray.sphere_light((4, 5, 6), 0.75, samples=9),
              fray.rect_light((7, 8, 9), (1, 0, 0), (0, 0, 2), samples=4)]
    return fray.Scene(fray.look_at((0, 0, 5)), [fray.obj(sphere(), mt)], lights=lights), mt


def test_material_row_holds_each_field():
    scene, mt = _scene()
    row = build(scene).materials[0]
    assert row.shape == (L.MATERIAL_WIDTH,)
    np.testing.assert_array_equal(row[L.MAT_COLOR:L.MAT_COLOR + 3], mt.color)
    np.testing.assert_array_equal(row[L.MAT_EMISSION:L.MAT_EMISSION + 3], mt.emission)
    for col, value in ((L.MAT_DIFFUSE, mt.diffuse), (L.MAT_SPECULAR, mt.specular),
                       (L.MAT_SHININESS, mt.shininess), (L.MAT_REFLECTION, mt.reflection),
                       (L.MAT_METALLIC, 1.0), (L.MAT_TRANSMISSION, mt.transmission),
                       (L.MAT_IOR, mt.ior), (L.MAT_AMBIENT, mt.ambient),
                       (L.MAT_ROUGHNESS, mt.roughness)):
        assert row[col] == value


def test_light_rows_hold_each_field():
    scene, _ = _scene()
    lights = build(scene).lights
    assert lights.shape == (4, L.LIGHT_WIDTH)
    point, directional, sph, rect = lights
    pos = slice(L.LIGHT_POS, L.LIGHT_POS + 3)
    rgb = slice(L.LIGHT_RGB, L.LIGHT_RGB + 3)
    assert [r[L.LIGHT_KIND] for r in lights] == [L.LIGHT_POINT, L.LIGHT_DIRECTIONAL,
                                                 L.LIGHT_SPHERE, L.LIGHT_RECT]
    assert [r[L.LIGHT_SAMPLES] for r in lights] == [1, 1, 9, 4]
    np.testing.assert_array_equal(point[pos], [1, 2, 3])
    np.testing.assert_array_equal(point[rgb], [2.0, 1.0, 0.5])
    np.testing.assert_allclose(np.linalg.norm(directional[pos]), 1.0)  # stored unit
    np.testing.assert_array_equal(directional[rgb], [3.0, 3.0, 3.0])
    np.testing.assert_array_equal(sph[pos], [4, 5, 6])
    assert sph[L.LIGHT_RADIUS] == 0.75
    np.testing.assert_array_equal(rect[pos], [7, 8, 9])
    np.testing.assert_array_equal(rect[L.LIGHT_EDGE1:L.LIGHT_EDGE1 + 3], [1, 0, 0])
    np.testing.assert_array_equal(rect[L.LIGHT_EDGE2:L.LIGHT_EDGE2 + 3], [0, 0, 2])
    # columns a kind does not use stay zero
    assert not point[L.LIGHT_EDGE1:L.LIGHT_EDGE2 + 3].any() and point[L.LIGHT_RADIUS] == 0


def test_vertex_table_holds_positions_normals_uv():
    mesh = sphere(segments=8, rings=4)
    acc = MeshAccelerator([mesh], threads=1)
    v = acc._vdata
    assert v.shape == (mesh.n_vertices, L.VERTEX_WIDTH)
    np.testing.assert_array_equal(v[:, L.VTX_POS:L.VTX_POS + 3], mesh.vertices)
    np.testing.assert_array_equal(v[:, L.VTX_NORMAL:L.VTX_NORMAL + 3], mesh.shading_normals())
    np.testing.assert_array_equal(v[:, L.VTX_UV:L.VTX_UV + 2], mesh.uv)
