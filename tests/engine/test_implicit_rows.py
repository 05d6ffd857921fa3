"""The implicit tracer's ways of taking rays in place (session 8): rows of a batch, one
origin broadcast to every ray, spawn offsets tried several sizes per call. Each must give
bit for bit what the plain gathered path gives."""

import numpy as np

import fray
from fray.engine.build import build
from fray.engine.implicit import ImplicitSurface, TraceStats
from fray.engine.tracer import closest_hit, shadow_transmittance
from fray.expr import trace_scalar


def _torus(x, y, z):
    return fray.sqrt((fray.sqrt(x * x + z * z) - 1.0) ** 2 + y * y) - 0.35


def _surface():
    return ImplicitSurface(trace_scalar(_torus), (-1.4, -0.4, -1.4), (1.4, 0.4, 1.4), "torus")


def _rays(rng, n, inside):
    """n unit rays, a share `inside` of them starting within the box (like shadow rays)."""
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o = rng.uniform(-3.0, 3.0, size=(n, 3))
    k = int(inside * n)
    o[:k] = rng.uniform(-1.3, 1.3, size=(k, 3)) * (1.0, 0.3, 1.0)
    o[k:] -= 2.0 * d[k:]  # most of the others cross the box
    return o, d


def test_rows_and_shared_origin_march_as_gathered():
    surf = _surface()
    rng = np.random.default_rng(3)
    o, d = _rays(rng, 3000, 0.4)
    tmax = rng.uniform(0.5, 6.0, size=len(o))
    tmax[::7] = np.inf
    rows = np.sort(rng.choice(len(o), 1700, replace=False))
    for any_hit in (False, True):
        s_rows, s_plain = TraceStats(), TraceStats()
        got = surf.intersect(o, d, tmax[rows], s_rows, any_hit=any_hit, rows=rows)
        want = surf.intersect(o[rows].copy(), d[rows].copy(), tmax[rows], s_plain,
                              any_hit=any_hit)
        assert np.isfinite(want).sum() > 200  # rays from inside and from outside hit
        assert np.array_equal(got, want)
        assert (s_rows.rays, s_rows.step_limit) == (s_plain.rays, s_plain.step_limit)
    eye = np.array([0.3, 2.5, 4.0])
    d_eye = rng.normal(size=(2000, 3)) * 0.3 - eye
    d_eye /= np.linalg.norm(d_eye, axis=1, keepdims=True)
    shared = np.broadcast_to(eye, d_eye.shape)  # read-only, stride 0, as camera rays come
    got = surf.intersect(shared, d_eye, np.inf)
    want = surf.intersect(np.array(shared), d_eye, np.inf)
    assert np.isfinite(want).sum() > 300
    assert np.array_equal(got, want)


def _spawn_reference(surf, points, normals, tries=6):
    """The offsets one try at a time, as `spawn_offsets` defines them."""
    off = np.full(len(points), surf.offset)
    todo = np.arange(len(points))
    for _ in range(tries):
        if len(todo) == 0:
            break
        p, n, o = points[todo], normals[todo], off[todo, None]
        good = (surf.value(p + o * n) > 0.0) & (surf.value(p - o * n) < 0.0)
        todo = todo[~good]
        off[todo] *= 2.0
    return off


def test_spawn_offsets_batched_tries_match_one_try_a_time():
    surf = _surface()
    rng = np.random.default_rng(5)
    o, d = _rays(rng, 4000, 0.0)
    t = surf.intersect(o, d, np.inf)
    hit = np.isfinite(t)
    p = o[hit] + t[hit, None] * d[hit]
    nrm = surf.normals(p, -d[hit])
    # some hits need a larger offset than the first, some never get one: points moved off
    # the surface by a few offsets, and normals turned away
    k = len(p) // 5
    p[:k] += (rng.uniform(-8.0, 8.0, size=k) * surf.offset)[:, None] * nrm[:k]
    nrm[k:k + 40] = -nrm[k:k + 40]
    for batch in (1, 7, ImplicitSurface.SPAWN_BATCH, 10**6):
        surf.SPAWN_BATCH = batch
        for tries in (0, 1, 3, 6):
            want = _spawn_reference(surf, p, nrm, tries)
            assert np.array_equal(surf.spawn_offsets(p, nrm, tries), want)
    sizes = np.unique(_spawn_reference(surf, p, nrm) / surf.offset)
    assert {1.0, 2.0, 64.0} <= set(sizes)  # first try, a later one, and none at all


def test_implicit_only_hits_and_shadows():
    scene = fray.Scene(
        camera=fray.look_at((0.0, 2.0, 4.0)),
        objects=[fray.obj(fray.implicit(_torus, bounds=((-1.4, -0.4, -1.4), (1.4, 0.4, 1.4))),
                          fray.plastic((0.8, 0.5, 0.3)))],
        lights=[fray.point_light((2.0, 4.0, 3.0))])
    built = build(scene)
    rng = np.random.default_rng(8)
    d = rng.normal(size=(1500, 3)) * 0.25 - np.array([0.0, 2.0, 4.0])
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    h = closest_hit(built, np.broadcast_to([0.0, 2.0, 4.0], d.shape), d)
    hit = h.obj >= 0
    assert 100 < hit.sum() < len(d)
    surf = built.implicits[0]
    p = np.array([0.0, 2.0, 4.0]) + h.t[hit, None] * d[hit]
    assert np.array_equal(h.position[hit], p)
    assert np.all(np.isnan(h.position[~hit])) and not np.any(h.normal[~hit])
    assert np.array_equal(h.normal[hit], surf.normals(p, -d[hit]))
    assert np.array_equal(h.geo_normal, h.normal) and not np.any(h.uv)
    assert np.array_equal(h.offset[hit], surf.spawn_offsets(p, h.normal[hit]))
    # shadow rays read in place against the same rays gathered first
    lp = np.array([2.0, 4.0, 3.0])
    so = p + (h.offset[hit, None] * h.normal[hit])
    sd = lp - so
    dist = np.linalg.norm(sd, axis=1)
    sd /= dist[:, None]
    dist[::5] = 0.0  # not traced: dark
    vis = shadow_transmittance(built, so, sd, dist)
    blocked = surf.intersect(so, sd, dist, any_hit=True) < dist
    want = np.where((blocked | (dist <= 0))[:, None], 0.0, 1.0) * np.ones(3)
    assert 0 < np.count_nonzero(blocked & (dist > 0)) < np.count_nonzero(dist > 0)
    assert np.array_equal(vis, want)
