"""OBJ, binary PLY and glb files: round trips, other writers' layouts, and Blender reading ours."""

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fray.fields import torus
from fray.geometry.primitives import box
from fray.io.meshfiles import (
    MeshFileError,
    read_glb,
    read_mesh,
    read_obj,
    read_ply,
    write_glb,
    write_mesh,
    write_ply,
)
from fray.polygonize import polygonize


@pytest.fixture(scope="module")
def poly():
    return polygonize(torus(1.0, 0.4), depth=4)


@pytest.mark.parametrize("ext", [".obj", ".ply", ".glb"])
def test_round_trip_keeps_vertices_faces_normals(tmp_path, poly, ext):
    path = write_mesh(tmp_path / f"t{ext}", poly.vertices, poly.faces, poly.normals)
    m = read_mesh(path)
    tol = 1e-8 if ext == ".obj" else 1e-6  # 9 digits in OBJ, float32 in PLY and glb
    np.testing.assert_allclose(m.vertices, poly.vertices, atol=tol)
    np.testing.assert_array_equal(m.faces, poly.faces)
    np.testing.assert_allclose(m.normals, poly.normals, atol=1e-5)
    assert m.name == "t"


def test_obj_of_other_writers_quads_slashes_negative_indices(tmp_path):
    p = tmp_path / "q.obj"
    p.write_text("o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\n"
                 "f 1/1 2/1 3/1 4/1\nf -4 -2 -1\n")
    v, f, n = read_obj(p)
    assert v.shape == (4, 3) and n is None
    np.testing.assert_array_equal(f, [[0, 1, 2], [0, 2, 3], [0, 2, 3]])
    (tmp_path / "bad.obj").write_text("v 0 0 x\n")
    with pytest.raises(MeshFileError, match="bad.obj:1"):
        read_obj(tmp_path / "bad.obj")


def test_ascii_ply_with_double_vertices_and_a_quad(tmp_path):
    p = tmp_path / "a.ply"
    p.write_text("ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\n"
                 "property double y\nproperty double z\nelement face 1\n"
                 "property list uchar int vertex_indices\nend_header\n"
                 "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n")
    v, f, n = read_ply(p)
    np.testing.assert_array_equal(f, [[0, 1, 2], [0, 2, 3]])
    assert v[2].tolist() == [1, 1, 0] and n is None


def test_points_only_ply_and_bad_files(tmp_path):
    pts = np.random.default_rng(1).random((10, 3))
    write_ply(tmp_path / "p.ply", pts, None, pts / np.linalg.norm(pts, axis=1)[:, None])
    v, f, n = read_ply(tmp_path / "p.ply")
    np.testing.assert_allclose(v, pts, atol=1e-6)
    assert f.shape == (0, 3) and n.shape == (10, 3)
    with pytest.raises(MeshFileError, match="must end in .obj, .ply or .glb"):
        write_mesh(tmp_path / "x.stl", pts, [[0, 1, 2]])
    (tmp_path / "n.ply").write_bytes(b"not a ply")
    with pytest.raises(MeshFileError, match="not a PLY"):
        read_ply(tmp_path / "n.ply")


def test_glb_layout_empty_mesh_and_bad_files(tmp_path, poly):
    import json
    import struct

    raw = write_glb(tmp_path / "t.glb", poly.vertices, poly.faces, poly.normals).read_bytes()
    magic, version, length = struct.unpack_from("<III", raw)
    assert (magic, version, length) == (0x46546C67, 2, len(raw)) and length % 4 == 0
    n, kind = struct.unpack_from("<II", raw, 12)
    doc = json.loads(raw[20:20 + n])
    assert kind == 0x4E4F534A and doc["asset"]["version"] == "2.0"
    prim = doc["meshes"][0]["primitives"][0]
    pos = doc["accessors"][prim["attributes"]["POSITION"]]
    np.testing.assert_allclose(pos["min"], poly.vertices.min(axis=0), atol=1e-6)  # required
    assert doc["accessors"][prim["indices"]]["count"] == 3 * len(poly.faces)
    write_glb(tmp_path / "e.glb", np.zeros((0, 3)), np.zeros((0, 3), int))
    v, f, nrm = read_glb(tmp_path / "e.glb")
    assert len(v) == len(f) == 0
    (tmp_path / "n.glb").write_bytes(b"glTF but not really")
    with pytest.raises(MeshFileError, match="not a binary glTF"):
        read_glb(tmp_path / "n.glb")
    cut = tmp_path / "cut.glb"
    cut.write_bytes(raw[:len(raw) // 2])
    with pytest.raises(MeshFileError, match="runs past"):
        read_glb(cut)


def test_imported_mesh_goes_into_a_scene(tmp_path):
    import fray

    b = box((0, 0, 0), (1, 2, 3))
    path = write_mesh(tmp_path / "b.ply", b.vertices, b.faces)
    m = read_mesh(path)
    assert abs(m.volume() - 6.0) < 1e-9
    fray.Scene(camera=fray.look_at((5, 5, 5), (0, 0, 0)), objects=[fray.obj(m)])


# glTF's importer needs numpy, which Debian's Blender (system Python 3.11, no python3-numpy
# here) lacks: it gets the venv's, appended to its path (same CPython minor version).
_BLENDER_COUNT = (
    "import bpy, sys; sys.path.append(sys.argv[-2]); "
    "bpy.ops.wm.read_factory_settings(use_empty=True); p = sys.argv[-1]; "
    "imp = {'.obj': bpy.ops.wm.obj_import, '.ply': bpy.ops.import_mesh.ply, "
    "'.glb': bpy.ops.import_scene.gltf}[p[-4:]]; imp(filepath=p); "
    "o = bpy.context.selected_objects[0]; "
    "print('COUNTS', len(o.data.vertices), len(o.data.polygons))")


@pytest.mark.skipif(shutil.which("blender") is None,
                    reason="Blender is not installed (apt-get install blender to run this)")
@pytest.mark.parametrize("ext", [".obj", ".ply", ".glb"])
def test_blender_opens_our_mesh_with_the_same_counts(tmp_path, poly, ext):
    path = write_mesh(tmp_path / f"m{ext}", poly.vertices, poly.faces, poly.normals)
    site = str(Path(np.__file__).parents[1])
    run = subprocess.run(["blender", "-b", "--factory-startup", "--python-expr", _BLENDER_COUNT,
                          "--", site, str(path)], capture_output=True, text=True, timeout=120)
    if ext == ".glb" and "No module named 'numpy'" in run.stdout + run.stderr:
        pytest.skip("Blender's glTF importer needs numpy, and Blender's Python cannot import "
                    "this venv's (apt-get install python3-numpy)")
    line = [ln for ln in run.stdout.splitlines() if ln.startswith("COUNTS")]
    assert line, run.stdout[-2000:] + run.stderr[-2000:]
    assert line[0].split()[1:] == [str(len(poly.vertices)), str(len(poly.faces))]
