"""Mesh: validation, derived quantities, transforms, concatenation."""

import functools
import operator

import numpy as np
import pytest

from fray.geometry.mesh import Mesh

TETRA_V = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
# Outward winding: counter-clockwise seen from outside.
TETRA_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def tetra(**kw) -> Mesh:
    return Mesh(TETRA_V, TETRA_F, **kw)


def cube8() -> Mesh:
    """A unit cube on 8 shared vertices (smooth-shaded by vertex_normals)."""
    v = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    f = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
         [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    return Mesh(v, f, name="cube8")


def random_rotation(rng) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    return q


def test_storage_dtypes_and_immutability():
    m = Mesh(TETRA_V.tolist(), TETRA_F.astype(np.int64), name="t")
    assert m.vertices.dtype == np.float64 and m.faces.dtype == np.int32
    assert m.faces.flags.c_contiguous and m.vertices.flags.c_contiguous
    assert m.n_vertices == 4 and m.n_faces == 4 and len(m) == 4
    assert m.normals is None and m.uv is None and m.name == "t"
    with pytest.raises(ValueError):
        m.vertices[0, 0] = 5.0
    with pytest.raises(AttributeError):
        m.name = "other"
    assert "4 vertices" in repr(m)


def test_input_arrays_are_copied():
    v = TETRA_V.copy()
    m = Mesh(v, TETRA_F)
    v[0, 0] = 99.0
    assert m.vertices[0, 0] == 0.0


@pytest.mark.parametrize(
    ("vertices", "faces", "kw", "words"),
    [
        (np.zeros((4, 2)), TETRA_F, {}, ["vertices", "(n, 3)"]),
        (TETRA_V, np.zeros((4, 4), int), {}, ["faces", "(m, 3)"]),
        (np.zeros((0, 3)), np.zeros((0, 3), int), {}, ["empty"]),
        (TETRA_V, np.zeros((0, 3), int), {}, ["empty", "no faces"]),
        (np.where(np.arange(12).reshape(4, 3) == 7, np.nan, TETRA_V), TETRA_F, {},
         ["vertex 2", "not finite"]),
        (np.where(np.arange(12).reshape(4, 3) == 9, np.inf, TETRA_V), TETRA_F, {},
         ["vertex 3", "not finite"]),
        (TETRA_V, np.where(TETRA_F == 3, 4, TETRA_F), {}, ["face 1", "out of range"]),
        (TETRA_V, np.where(TETRA_F == 2, -1, TETRA_F), {}, ["face 0", "out of range"]),
        (TETRA_V, TETRA_F.astype(float), {}, ["faces", "integers"]),
        (TETRA_V, TETRA_F, {"normals": np.ones((3, 3))}, ["normals", "shape"]),
        (TETRA_V, TETRA_F, {"normals": np.zeros((4, 3))}, ["normal 0", "zero length"]),
        (TETRA_V, TETRA_F, {"uv": np.ones((4, 3))}, ["uv", "shape"]),
        (TETRA_V, TETRA_F, {"uv": np.full((4, 2), np.nan)}, ["uv[0]", "not finite"]),
    ],
)
def test_bad_input_names_mesh_and_problem(vertices, faces, kw, words):
    with pytest.raises(ValueError) as err:
        Mesh(vertices, faces, name="bad-one", **kw)
    msg = str(err.value)
    assert "'bad-one'" in msg
    for w in words:
        assert w in msg


def test_unnamed_mesh_error_still_readable():
    with pytest.raises(ValueError, match=r"mesh \(unnamed\): face 0"):
        Mesh(TETRA_V, [[0, 1, 9]])


def test_bounds_area_volume_tetra():
    m = tetra()
    lo, hi = m.bounds()
    np.testing.assert_array_equal(lo, [0, 0, 0])
    np.testing.assert_array_equal(hi, [1, 1, 1])
    assert m.area() == pytest.approx(1.5 + np.sqrt(3) / 2)
    assert m.volume() == pytest.approx(1 / 6)
    inverted = Mesh(TETRA_V, TETRA_F[:, ::-1])
    assert inverted.volume() == pytest.approx(-1 / 6)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_transformed_rigid_scale_and_mirror(seed):
    rng = np.random.default_rng(seed)
    m = cube8()
    r = random_rotation(rng)
    s = rng.uniform(0.5, 2.0, size=3)
    lin = r @ np.diag(s)
    mat = np.eye(4)
    mat[:3, :3] = lin
    mat[:3, 3] = rng.normal(size=3) * 10
    t = m.transformed(mat)
    np.testing.assert_allclose(t.vertices, m.vertices @ lin.T + mat[:3, 3])
    assert t.volume() == pytest.approx(np.prod(s), rel=1e-12)
    mirror = np.diag([-1.0, 1.0, 1.0, 1.0]) @ mat
    tm = m.transformed(mirror)
    assert tm.volume() == pytest.approx(np.prod(s), rel=1e-12), "winding flipped back"
    assert t.name == "cube8"


@pytest.mark.parametrize("seed", [0, 1])
def test_transformed_normals_by_inverse_transpose(seed):
    rng = np.random.default_rng(seed)
    # A tilted flat triangle with its normal given explicitly.
    v = np.array([[0.0, 0, 0], [1, 1, 0], [0, 0, 1]])
    n = np.cross(v[1] - v[0], v[2] - v[0])
    m = Mesh(v, [[0, 1, 2]], normals=np.tile(n, (3, 1)))
    mat = np.eye(4)
    mat[:3, :3] = random_rotation(rng) @ np.diag(rng.uniform(0.2, 5.0, size=3))
    t = m.transformed(mat)
    tv = t.vertices
    geo = np.cross(tv[1] - tv[0], tv[2] - tv[0])
    geo /= np.linalg.norm(geo)
    np.testing.assert_allclose(np.linalg.norm(t.normals, axis=1), 1.0)
    np.testing.assert_allclose(t.normals, np.tile(geo, (3, 1)), atol=1e-12)


@pytest.mark.parametrize(
    ("mat", "words"),
    [
        (np.eye(3), "4x4"),
        (np.diag([1.0, 0.0, 1.0, 1.0]), "singular"),
        (np.vstack([np.eye(4)[:3], [1.0, 0, 0, 1]]), "affine"),
        (np.full((4, 4), np.nan), "non-finite"),
    ],
)
def test_transformed_rejects_bad_matrices(mat, words):
    with pytest.raises(ValueError, match=words):
        tetra(name="t").transformed(mat)


def test_vertex_normals_cube_corners_point_diagonally():
    m = cube8()
    n = m.vertex_normals()
    centred = m.vertices - 0.5
    expect = centred / np.linalg.norm(centred, axis=1, keepdims=True)
    # Corners 0 and 7 touch both triangles of each of their faces: equal areas, so the
    # area-weighted normal is exactly diagonal. The others lean but stay in their octant.
    np.testing.assert_allclose(n[[0, 7]], expect[[0, 7]], atol=1e-12)
    np.testing.assert_array_equal(np.sign(n), np.sign(expect))
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0)
    assert m.vertex_normals() is n, "cached"
    assert m.shading_normals() is n


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_vertex_normals_match_reference_loop(seed):
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(30, 3))
    f = rng.integers(0, 30, size=(60, 3))
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    m = Mesh(v, f)
    acc = np.zeros((30, 3))
    for a, b, c in f:
        fn = np.cross(v[b] - v[a], v[c] - v[a])
        acc[[a, b, c]] += fn
    used = np.linalg.norm(acc, axis=1) > 0
    np.testing.assert_allclose(
        m.vertex_normals()[used], acc[used] / np.linalg.norm(acc[used], axis=1)[:, None],
        atol=1e-12,
    )
    np.testing.assert_array_equal(m.vertex_normals()[~used], np.tile([0, 1, 0], ((~used).sum(), 1)))


def test_given_normals_are_normalised():
    m = tetra(normals=np.tile([0.0, 0.0, 2.0], (4, 1)))
    np.testing.assert_allclose(m.normals, np.tile([0.0, 0.0, 1.0], (4, 1)))
    assert m.shading_normals() is m.normals


def test_concat_add_reduce_and_sum():
    a = tetra(name="a")
    shift = np.eye(4)
    shift[:3, 3] = [5.0, 0.0, 0.0]
    b = a.transformed(shift, name="b")
    c = cube8()
    whole = Mesh.concat(a, b, c)
    assert whole.n_vertices == 4 + 4 + 8 and whole.n_faces == 4 + 4 + 12
    np.testing.assert_array_equal(whole.faces[4:8], a.faces + 4)
    np.testing.assert_array_equal(whole.faces[8:], c.faces + 8)
    assert whole.volume() == pytest.approx(2 / 6 + 1)
    assert whole.area() == pytest.approx(2 * a.area() + c.area())
    reduced = functools.reduce(operator.add, [a, b, c])
    np.testing.assert_array_equal(reduced.vertices, whole.vertices)
    np.testing.assert_array_equal(reduced.faces, whole.faces)
    summed = sum([a, b, c])
    np.testing.assert_array_equal(summed.faces, whole.faces)
    assert Mesh.concat([a, b]).n_faces == 8
    assert whole.name == "a+b+cube8"
    assert Mesh.concat(a, b, name="ab").name == "ab"


def test_concat_mixes_normals_and_uv():
    a = tetra(normals=np.tile([1.0, 0.0, 0.0], (4, 1)), uv=np.full((4, 2), 0.5))
    c = cube8()
    m = a + c
    np.testing.assert_array_equal(m.normals[:4], a.normals)
    np.testing.assert_allclose(m.normals[4:], c.vertex_normals())
    np.testing.assert_array_equal(m.uv[:4], 0.5)
    np.testing.assert_array_equal(m.uv[4:], 0.0)
    plain = cube8() + cube8()
    assert plain.normals is None and plain.uv is None


def test_concat_errors():
    with pytest.raises(ValueError, match="no meshes"):
        Mesh.concat()
    with pytest.raises(TypeError):
        Mesh.concat(tetra(), "not a mesh")
    with pytest.raises(TypeError):
        tetra() + 1


def test_sum_of_many_meshes_is_lazy_and_linear():
    import time

    from fray.geometry import primitives

    boxes = [primitives.box((i, 0, 0), (i + 0.5, 0.5, 0.5)) for i in range(3000)]
    start = time.perf_counter()
    total = sum(boxes)
    assert total.n_faces == 12 * len(boxes)
    assert time.perf_counter() - start < 3.0  # quadratic copying took minutes
    np.testing.assert_array_equal(total.vertices, Mesh.concat(boxes).vertices)
    a = boxes[0] + boxes[1]
    b, c = a + boxes[2], a + boxes[3]  # two sums sharing a parent stay apart
    np.testing.assert_array_equal(c.vertices, Mesh.concat(boxes[0], boxes[1], boxes[3]).vertices)
    assert (b.n_faces, c.n_faces, a.n_faces) == (36, 36, 24)
