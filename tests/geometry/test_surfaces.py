"""Surfaces: the paper's constructors, their metadata, and the tube frames."""

import math

import numpy as np
import pytest

from fray.expr import AX, AY, AZ, Vec
from fray.expr import rotate as vrotate
from fray.geometry.curves import catrom, circle, crotate, on_surface, polyline, square
from fray.geometry.surfaces import (
    Surface,
    coons,
    deform,
    extrude,
    intpol,
    revol,
    sphere,
    torus,
    tube,
    tube_frame,
)
from fray.scene.loader import load_scene

S = np.linspace(0, 2 * math.pi, 7)[:, None]
T = np.linspace(0, 2 * math.pi, 5)[None, :]


def knot():
    return on_surface(torus(2.0, 0.8), lambda t: 2 / 3 * t, lambda t: t, (0.0, 6 * math.pi))


def test_torus_is_the_analytic_torus():
    sf = torus(2.0, 0.5)
    p = sf.points(S, T)
    w = 2.0 + 0.5 * np.cos(S)
    expect = np.stack(np.broadcast_arrays(w * np.cos(T), w * np.sin(T), 0.5 * np.sin(S)), -1)
    np.testing.assert_allclose(p, expect, atol=1e-12)
    assert sf.closed == (True, True) and not sf.poles
    assert sf.s_range == (0.0, 2 * math.pi)


def test_revol_rotates_the_generator():
    gen = catrom([(1, 0, 0), (1.5, 0, 1), (0.7, 0, 2)])
    sf = revol(gen, AY)
    s, phi = 0.7, 1.3
    expect = vrotate(gen(s), AY, radians=phi)
    np.testing.assert_allclose(tuple(sf(s, phi)), tuple(expect), atol=1e-12)
    assert sf.closed == (False, True)


def test_sphere_radius_and_poles():
    sf = sphere(radius=1.5)
    p = sf.points(np.linspace(*sf.s_range, 9)[:, None], T)
    np.testing.assert_allclose(np.linalg.norm(p, axis=-1), 1.5)
    assert sf.poles == {"s0", "s1"}


def test_extrude_intpol_deform():
    c = circle(1.0)
    ex = extrude(c, (0, 0, 2))
    np.testing.assert_allclose(ex.points(S, 0.5), c.points(S) + [0, 0, 1])
    top = crotate(circle(0.5), AZ, radians=1.0) + (0, 0, 1)
    ip = intpol(c, top)
    np.testing.assert_allclose(ip.points(S, 0.0), c.points(S))
    np.testing.assert_allclose(ip.points(S, 1.0), top.points(S))
    assert ip.closed == (True, False)
    df = deform(torus(2, 1), lambda p: p * Vec(1, 1, 2))
    np.testing.assert_allclose(df.points(S, T), torus(2, 1).points(S, T) * [1, 1, 2])
    assert df.closed == (True, True)


def test_surface_arithmetic():
    a, b = torus(2, 1), sphere(radius=1)
    s, t = np.linspace(0, 1, 5), np.linspace(0, 2, 5)
    np.testing.assert_allclose((a + b).points(s, t), a.points(s, t) + b.points(s, t))
    np.testing.assert_allclose((2 * a - (1, 0, 0)).points(s, t), 2 * a.points(s, t) - [1, 0, 0])
    assert (a + a).closed == (True, True) and (a + b).closed == (False, True)


def test_coons_interpolates_its_four_sides():
    c0 = catrom([(0, 0, 0), (1, 0, 0.5), (2, 0, 0)])
    c1 = catrom([(0, 2, 0), (1, 2, -0.5), (2, 2, 0)])
    d0 = catrom([(0, 0, 0), (0, 1, 0.3), (0, 2, 0)])
    d1 = polyline([(2, 0, 0), (2, 1, 0.2), (2, 2, 0)])
    sf = coons(c0, c1, d0, d1)
    u = np.linspace(0, 1, 9)
    np.testing.assert_allclose(sf.points(u, 0.0), c0.unit().points(u), atol=1e-12)
    np.testing.assert_allclose(sf.points(u, 1.0), c1.unit().points(u), atol=1e-12)
    np.testing.assert_allclose(sf.points(0.0, u), d0.unit().points(u), atol=1e-12)
    np.testing.assert_allclose(sf.points(1.0, u), d1.unit().points(u), atol=1e-12)
    with pytest.raises(ValueError, match="corner"):
        coons(c0, c1 + (0, 0, 1), d0, d1)


def test_seashell_is_the_rotated_scaled_generator():
    """The sea-shell of scenes/seashell.py, built by its own five-line closure."""
    gen = crotate(circle(0.5), AX, 90) + (1, 0, -1)
    sf, _ = load_scene("seashell", {"gen": gen, "kappa": 0.15, "turns": 4}, entry="seashell")
    s, phi = 1.1, -3.7
    expect = vrotate(gen(s), AZ, radians=phi) * math.exp(0.15 * phi)
    np.testing.assert_allclose(tuple(sf(s, phi)), tuple(expect), atol=1e-12)
    assert sf.t_range == (-8 * math.pi, 0.0) and sf.poles == {"t0"}


def test_zero_length_axes_are_rejected():
    for make in (lambda: revol(circle(1), (0, 0, 0)), lambda: extrude(circle(1), (0, 0, 0))):
        with pytest.raises(ValueError, match="circle.*axis has zero length"):
            make()
    with pytest.raises(ValueError, match="s_range"):
        Surface(lambda s, t: Vec(s, t, 0), s_range=(2, 2))


def twist(frame, domain, n=8000):
    """Accumulated |rotation about the tangent| of a frame, and its net value."""
    t = np.linspace(*domain, n + 1)
    tg, u, v = frame(t)
    a = np.arctan2(np.einsum("ij,ij->i", u[1:], v[:-1]), np.einsum("ij,ij->i", u[1:], u[:-1]))
    return float(np.abs(a).sum()), float(a.sum())


@pytest.mark.parametrize("frenet", [False, True])
def test_frames_are_orthonormal_and_close(frenet):
    k = knot()
    t = np.linspace(*k.domain, 101)
    tg, u, v = tube_frame(k, frenet=frenet)(t)
    for a, b in ((tg, u), (u, v), (tg, v)):
        np.testing.assert_allclose(np.einsum("ij,ij->i", a, b), 0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(u, axis=1), 1)
    np.testing.assert_allclose(np.cross(tg, u), v, atol=1e-12)
    d = k.points(t[1:]) - k.points(t[:-1])
    assert np.all(np.einsum("ij,ij->i", d, tg[:-1]) > 0)  # tangent points forward
    np.testing.assert_allclose(u[0], u[-1], atol=1e-9)


def test_rmf_twist_is_minimal_and_frenet_is_not():
    k = knot()
    rmf, frenet = tube_frame(k), tube_frame(k, frenet=True)
    total_r, net_r = twist(rmf, k.domain)
    total_f, net_f = twist(frenet, k.domain)
    # a closed frame must turn by the holonomy angle (mod 2 pi); the RMF turns by just
    # that, evenly, and never back
    assert abs(net_r - rmf.closure) < 1e-6 and abs(rmf.closure) <= math.pi
    assert total_r == pytest.approx(abs(rmf.closure), abs=1e-6)
    assert math.remainder(net_f - net_r, 2 * math.pi) == pytest.approx(0, abs=1e-3)
    assert total_f > 4 * total_r and total_f > 2.0


def test_rmf_on_an_open_planar_curve_has_no_twist():
    c = catrom([(0, 0, 0), (1, 1, 0), (2, 0, 0), (3, 1, 0), (4, 0, 0)])
    total, _ = twist(tube_frame(c), c.domain, 2000)
    assert total < 1e-9


def test_tube_places_the_generator_in_the_frame():
    k, g = knot(), square(0.4)
    for frenet in (False, True):
        sf = tube(k, g, frenet=frenet)
        fr = tube_frame(k, frenet=frenet)
        s, t = np.array([0.3, 1.5, 3.2]), np.array([0.5, 7.0, 15.0])
        tg, u, v = fr(t)
        gp = g.points(s)
        expect = k.points(t) + u * gp[:, :1] + v * gp[:, 1:2] + tg * gp[:, 2:]
        np.testing.assert_allclose(sf.points(s, t), expect, atol=1e-7)
        assert sf.closed == (True, True) and sf.creases == (0.0, 1.0, 2.0, 3.0)


def test_sphere_takes_center_and_radius_like_the_other_spheres():
    s, t = np.linspace(-1.5, 1.5, 5), np.linspace(0, 6, 5)
    base = sphere(radius=2.0).points(s, t)
    np.testing.assert_allclose(sphere((1, 2, 3), 2.0).points(s, t), base + [1, 2, 3])
    with pytest.warns(DeprecationWarning, match="sphere"):
        old = sphere(2.0)
    np.testing.assert_array_equal(old.points(s, t), base)
