"""Proxy lights (LIGHT_PROXY): emissive exact shapes other than plain spheres and emissive
implicit surfaces, sampled by area on a proxy mesh containing them (`proxies`) with the
shadow ray shot at the true surface (`emitter_kernels`). Checked against independent
estimates: the proxy's direction density integrates to 1 and is the one the sampler
returns; every point of the true surface is covered; an exact box lights the scene as
the same box made of 12 emissive triangles (a mesh light: per-point area sampling) and
as BSDF sampling alone does, with less noise; an emissive implicit blob's NEE + MIS image
has the BSDF-only image's mean; a furnace made of an emissive box or implicit sphere gives 1.
"""

import math

import numpy as np
import pytest

import fray
import fray.engine.build as build_module
from fray.engine import layout as L
from fray.engine.build import build
from fray.engine.emitter_kernels import proxy_pdf, sample_proxy
from fray.engine.integrators.path import light_power, light_table
from fray.engine.proxies import _box
from fray.engine.tracer import closest_hit
from fray.geometry.mesh import Mesh
from fray.geometry.primitives import plane

BLACK = fray.Sky.constant((0.0, 0.0, 0.0))
GLOW = fray.Material(color=(0, 0, 0), diffuse=0.0, emission=(6.0,) * 3)
BOX = ((-1.2, 2.4, -0.3), (-0.8, 2.6, 0.1))  # out of view, as every emitter here


def _blob():
    def blob(x, y, z):
        a = (x - 0.6) ** 2 + (y - 2.7) ** 2 + z * z
        b = (x - 0.85) ** 2 + (y - 2.8) ** 2 + z * z
        return 0.3 - fray.exp(-a * 60) - fray.exp(-b * 60)
    return fray.implicit(blob, bounds=((0.2, 2.3, -0.4), (1.3, 3.2, 0.4)))


SHAPES = {
    "box": lambda: fray.obj(fray.shapes.box(*BOX), GLOW),
    "cylinder": lambda: fray.obj(fray.shapes.cylinder((0, 2.4, 0), (0.3, 2.7, 0.2), 0.15),
                                 GLOW),
    "open cone": lambda: fray.obj(fray.shapes.cone((0, 2.4, 0), 0.2, (0, 2.8, 0), 0.05,
                                                   open=True), GLOW),
    "disc": lambda: fray.obj(fray.shapes.disc((0, 2.6, 0), (0.3, 1, 0.2), 0.3, hole=0.1), GLOW),
    "ellipsoid": lambda: fray.obj(fray.shapes.sphere((0, 0, 0), 0.2), GLOW)
    .scale((1.0, 0.5, 1.5)).translate((0, 2.6, 0)),
    "implicit": lambda: fray.obj(_blob(), GLOW),
}


def _scene(emitters):
    floor = fray.obj(plane(), fray.Material(color=(0.6, 0.6, 0.6)))
    ball = fray.obj(fray.shapes.sphere((0.4, 0.4, 0.0), 0.4), fray.Material(color=(0.7, 0.3, 0.2)))
    return fray.Scene(fray.look_at((0, 1.2, 3.5), (0, 0.6, 0), fov=45),
                      [floor, ball, *emitters], background=BLACK, max_depth=3)


def _proxy_light(shape):
    built = build(_scene([SHAPES[shape]()]))
    lights = light_table(built)
    (li,) = np.flatnonzero(lights[:, L.LIGHT_KIND] == L.LIGHT_PROXY)
    return built, lights, int(li)


@pytest.mark.parametrize("shape", list(SHAPES))
def test_proxy_density_and_coverage(shape):
    """From a point off the emitter: the direction density `proxy_pdf` (a sum over the
    ray's proxy crossings, through the BVH) integrates to 1 over the cone holding the
    proxy (uniform directions, within 4 standard errors), `sample_proxy` returns the
    density `proxy_pdf` gives its direction, and every visible point of the true
    surface (where rays aimed at its box hit it) lies in a direction of density > 0."""
    built, lights, li = _proxy_light(shape)
    tris = built.emitter_tris
    first, count = int(lights[li, L.LIGHT_FIRST]), int(lights[li, L.LIGHT_COUNT])
    v0 = tris[first:first + count, L.TRI_V0:L.TRI_V0 + 3]
    pts = np.concatenate([v0, v0 + tris[first:first + count, L.TRI_EDGE1:L.TRI_EDGE1 + 3],
                          v0 + tris[first:first + count, L.TRI_EDGE2:L.TRI_EDGE2 + 3]])
    c = pts.mean(axis=0)
    radius = np.linalg.norm(pts - c, axis=1).max()
    p = c + np.array([0.3, -1.0, 0.8]) / np.linalg.norm([0.3, -1.0, 0.8]) * 2.5 * radius
    axis = (c - p) / np.linalg.norm(c - p)
    cos_max = math.sqrt(1 - (radius / np.linalg.norm(c - p)) ** 2)
    rng = np.random.default_rng(3)
    n = 20000
    cos_t = 1 - rng.random(n) * (1 - cos_max)
    phi = 2 * np.pi * rng.random(n)
    t = np.cross(axis, (1.0, 0, 0) if abs(axis[0]) < 0.9 else (0, 1.0, 0))
    t /= np.linalg.norm(t)
    b = np.cross(axis, t)
    sin_t = np.sqrt(1 - cos_t ** 2)
    d = (sin_t * np.cos(phi))[:, None] * t + (sin_t * np.sin(phi))[:, None] * b \
        + cos_t[:, None] * axis
    pdf = np.array([proxy_pdf(lights, li, tris, tuple(p), tuple(x)) for x in d])
    omega = 2 * np.pi * (1 - cos_max)
    est, err = omega * pdf.mean(), omega * pdf.std() / math.sqrt(n)
    assert abs(est - 1.0) < 4 * err + 1e-3, (est, err)
    for u1, u2 in rng.random((200, 2)):
        wi, _, _, got = sample_proxy(lights, li, tris, tuple(p), u1, u2)
        assert got == pytest.approx(proxy_pdf(lights, li, tris, tuple(p), wi), rel=1e-9)
    h = closest_hit(built, np.broadcast_to(p, (n, 3)).copy(), d, np.inf)
    (oid,) = np.flatnonzero(built.emitter_of >= 0)
    on = h.obj == oid
    assert on.sum() > 100
    assert (pdf[on] > 0).all(), (~(pdf[on] > 0)).sum()


def _renders(objects, seeds, spp):
    return [np.asarray(fray.render(_scene(objects), 16, 12, spp=spp, seed=s,
                                   integrator="path").beauty, dtype=np.float64)
            for s in seeds]


def _agree(a, b):
    """Image means of two estimators within 4 standard errors (from their seeds' means)."""
    ma, mb = (np.array([x.mean() for x in imgs]) for imgs in (a, b))
    se = math.hypot(ma.std(ddof=1) / math.sqrt(len(ma)), mb.std(ddof=1) / math.sqrt(len(mb)))
    assert abs(ma.mean() - mb.mean()) < 4 * se, (ma.mean(), mb.mean(), se)


def _noise(x):
    return float(np.mean((x[0] - x[1]) ** 2))


@pytest.fixture
def bsdf_only(monkeypatch):
    """Build without proxy lights: emitters found by BSDF samples alone (weight 1)."""
    def off():
        monkeypatch.setattr(build_module, "quadric_proxy", lambda *a: None)
        monkeypatch.setattr(build_module, "implicit_proxy", lambda *a: None)
    return off


@pytest.mark.parametrize("shape", ["box", "implicit"])
def test_proxy_light_equals_bsdf_only(shape, bsdf_only):
    """An emissive exact box (a proxy light: its own 12 triangles) and an emissive
    implicit blob (its padded marching-cubes mesh), out of view, light the scene as
    BSDF sampling alone does (means within 4 standard errors: 4 seeds at 32 spp against
    8 at 128), and their noise at a quarter of the samples is < 5 % of BSDF sampling's
    (measured 0.19 % and 2.6 %). The box also as the same box made of 12 emissive
    triangles does (a mesh light: one point each, occluded by the box's other faces)."""
    nee = _renders([SHAPES[shape]()], range(1, 5), 32)
    if shape == "box":
        tri = _box(np.array(BOX[0]), np.array(BOX[1])).reshape(-1, 3)
        mesh = fray.obj(Mesh(tri, np.arange(len(tri)).reshape(-1, 3)), GLOW)
        _agree(nee, _renders([mesh], range(1, 5), 32))
    bsdf_only()
    alone = _renders([SHAPES[shape]()], range(1, 9), 128)
    _agree(nee, alone)
    assert _noise(nee) < 0.05 * _noise(alone), (_noise(nee), _noise(alone))


def _unit_ball(x, y, z):
    return fray.sqrt(x * x + y * y + z * z) - 1.0


@pytest.mark.parametrize("shape", [
    fray.shapes.box((-1, -1.5, -2), (1.5, 1, 1)),
    fray.implicit(_unit_ball, bounds=((-1.1,) * 3, (1.1,) * 3))], ids=["box", "implicit"])
def test_furnace_emissive(shape):
    """Inside an emissive box or implicit sphere (emission 0.5, albedo 0.5), sampled by
    its proxy from within: 0.5 / (1 - 0.5) = 1 within 0.005 (measured 1.0001 both)."""
    mt = fray.Material(color=(0.5, 0.5, 0.5), emission=(0.5, 0.5, 0.5))
    scene = fray.Scene(fray.look_at((0.1, 0.2, 0), (0, 0, -1), fov=90),
                       [fray.obj(shape, mt)], background=BLACK, max_depth=64)
    img = fray.render(scene, 32, 32, spp=64, seed=1, integrator="path")
    assert abs(np.asarray(img.beauty, dtype=np.float64).mean() - 1.0) < 0.005


def test_proxy_light_power():
    """pi L A for a closed emitter (a box of area A), 2 pi L A for an open one (a disc)."""
    for shape, factor, area in (("box", math.pi, 2 * (0.4 * 0.2 + 0.2 * 0.4 + 0.4 * 0.4)),
                                ("disc", 2 * math.pi, None)):
        built, lights, li = _proxy_light(shape)
        a = lights[li, L.LIGHT_AREA] if area is None else area
        assert lights[li, L.LIGHT_AREA] == pytest.approx(a)
        assert light_power(built)[li] == pytest.approx(factor * 6.0 * a)
