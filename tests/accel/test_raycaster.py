"""RayCaster: the public ray-casting API against brute force, analytic hits, validation."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from scanray.accel import KINDS
from scanray.errors import SceneError
from scanray.raycaster import RayCaster


@pytest.fixture(scope="module")
def sphere():
    m = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    return np.asarray(m.vertices), np.asarray(m.faces)


@pytest.fixture(scope="module")
def rays():
    rng = np.random.default_rng(11)
    n = 400
    o = rng.normal(size=(n, 3)) * 2.5
    d = rng.normal(size=(n, 3)) * 0.3 - o * 10.0 ** rng.uniform(-2, 2, (n, 1))
    d[::7] = rng.normal(size=(len(d[::7]), 3))  # some rays that miss
    return o, d


@pytest.mark.parametrize("accel", list(KINDS))
def test_every_accelerator_matches_brute_force(sphere, rays, accel):
    v, f = sphere
    o, d = rays
    t_ref, p_ref = RayCaster(v, f, accel="none").closest(o, d)
    t, p = RayCaster(v, f, accel=accel).closest(o, d)
    np.testing.assert_array_equal(p, p_ref)
    np.testing.assert_array_equal(t, t_ref)
    b_ref = RayCaster(v, f, accel="none").occluded(o, d, 0.9 * np.where(p_ref >= 0, t_ref, 5))
    b = RayCaster(v, f, accel=accel).occluded(o, d, 0.9 * np.where(p_ref >= 0, t_ref, 5))
    np.testing.assert_array_equal(b, b_ref)


def test_hits_and_misses(sphere):
    v, f = sphere
    c = RayCaster(v, f)
    o = np.array([[0.0, 0.0, 5.0], [0.0, 0.0, 5.0], [0.0, 0.0, 0.0]])
    d = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    t, p, u, w = c.closest(o, d, return_uv=True)
    # icosphere vertices lie on the unit sphere, faces a little inside it
    assert 4.0 - 1e-12 < t[0] < 4.0 + 0.02 and p[0] >= 0
    assert t[1] == np.inf and p[1] == -1 and u[1] == 0 and w[1] == 0
    assert 0.98 < t[2] <= 1.0 + 1e-12 and p[2] >= 0
    tri = v[f[p[[0, 2]]]]
    bary = (1 - u[[0, 2]] - w[[0, 2]])[:, None] * tri[:, 0] + u[[0, 2], None] * tri[:, 1] \
        + w[[0, 2], None] * tri[:, 2]
    np.testing.assert_allclose(bary, o[[0, 2]] + t[[0, 2], None] * d[[0, 2]], atol=1e-12)


def test_t_in_units_of_the_direction(sphere, rays):
    v, f = sphere
    o, d = rays
    c = RayCaster(v, f)
    t1, p1 = c.closest(o, d)
    t2, p2 = c.closest(o, 2.0 * d)
    np.testing.assert_array_equal(p1, p2)
    np.testing.assert_array_equal(t2, t1 / 2.0)  # a power of two scales every step exactly


def test_occluded_respects_tmax(sphere):
    v, f = sphere
    c = RayCaster(v, f)
    o = np.array([0.0, 0.0, 5.0])
    d = np.array([0.0, 0.0, -1.0])
    t, _ = c.closest(o[None], d[None])
    assert c.occluded(o[None], d[None], t * 1.001).tolist() == [True]
    assert c.occluded(o[None], d[None], t * 0.999).tolist() == [False]
    assert c.occluded(o[None], d[None], np.inf, tmin=10.0).tolist() == [False]


def test_broadcasting(sphere):
    v, f = sphere
    c = RayCaster(v, f)
    d = np.zeros((4, 5, 3))
    d[..., 2] = -1.0
    d[..., 0] = np.linspace(-0.2, 0.2, 5)
    t, p = c.closest(np.array([0.0, 0.0, 3.0]), d)
    assert t.shape == p.shape == (4, 5)
    assert (p >= 0).all() and (t[0] == t[3]).all()
    assert c.occluded([0.0, 0.0, 3.0], d, 10.0).shape == (4, 5)
    t0, p0 = c.closest(np.zeros((0, 3)), np.zeros((0, 3)))
    assert t0.shape == p0.shape == (0,)


def test_empty_mesh():
    c = RayCaster(np.zeros((0, 3)), np.zeros((0, 3), np.int64))
    t, p = c.closest([[0.0, 0, 0]], [[1.0, 0, 0]])
    assert t[0] == np.inf and p[0] == -1


@pytest.mark.parametrize("shared_origin", [False, True])
def test_the_bvh_batch_walk_is_the_query_ray_by_ray(sphere, rays, shared_origin):
    """RayCaster's flat walk over a block's rays (closest_batch_bvh) gives every ray the
    hit, barycentrics and counts of closest_batch, which calls the BVH's query a ray."""
    from scanray.accel.traverse import specialised
    from scanray.raycaster import BLOCK, closest_batch

    v, f = sphere
    o, d = rays
    rng = np.random.default_rng(5)
    if shared_origin:  # a camera's rays: one origin, aimed around the sphere
        o = np.array([[0.0, 0.5, -4.0]])
        d = rng.normal(size=(700, 3)) * 0.4 - o
    else:
        o = np.concatenate([o, o[::-1], o[:BLOCK // 3]])
        d = np.concatenate([d, -d[::-1], d[:BLOCK // 3]])
    lo = rng.uniform(0, 0.5, len(d)) * (rng.random(len(d)) < 0.5)
    hi = np.where(rng.random(len(d)) < 0.3, lo + rng.uniform(0, 3, len(d)), np.inf)
    c = RayCaster(v, f)
    got = c.closest(o, d, lo, hi, return_uv=True)
    sh, n, oo, dd, l1, h1 = c._rays(o, d, lo, hi)
    want = [np.empty(n), np.empty(n, np.int64), np.empty(n), np.empty(n)]
    counts = np.zeros_like(c.counters)
    specialised(closest_batch, c.accelerator)(c.accelerator, c._packed.arrays, oo, dd, l1, h1,
                                              False, *want, counts)
    assert (want[1] >= 0).any() and (want[1] < 0).any()
    for x, y in zip(got, want, strict=True):
        np.testing.assert_array_equal(x, y)
    np.testing.assert_array_equal(c.counters, counts)


def test_counters(sphere, rays):
    v, f = sphere
    c = RayCaster(v, f)
    c.closest(*rays)
    s = c.stats()
    assert s["nodes_visited"] > 0 and 0 < s["intersection_tests"] < len(rays[0]) * len(f) / 10


@pytest.mark.parametrize("vertices, faces, match", [
    (np.zeros((3, 2)), [[0, 1, 2]], "vertices"),
    ([[0.0, 0, 0], [1, 0, 0], [np.nan, 1, 0]], [[0, 1, 2]], "NaN"),
    (np.eye(3), [[0, 1]], "faces"),
    (np.eye(3), [[0, 1, 3]], "out of range"),
    (np.eye(3), [[0, 1, -1]], "out of range"),
    (np.eye(3), [[0.0, 1.0, 2.0]], "integer"),
])
def test_bad_mesh(vertices, faces, match):
    with pytest.raises(ValueError, match=match):
        RayCaster(vertices, faces)


def test_bad_accel_and_options():
    with pytest.raises(SceneError, match="accel"):
        RayCaster(np.eye(3), [[0, 1, 2]], accel="kdtree")
    with pytest.raises(SceneError, match="leaf_size"):
        RayCaster(np.eye(3), [[0, 1, 2]], accel="bvh", leaf_size=0)


def test_bad_rays():
    c = RayCaster(np.eye(3), [[0, 1, 2]])
    with pytest.raises(ValueError, match="origins"):
        c.closest(np.zeros((2, 2)), np.ones((2, 3)))
    with pytest.raises(ValueError, match="broadcast"):
        c.closest(np.zeros((2, 3)), np.ones((3, 3)))
    with pytest.raises(ValueError, match="non-zero"):
        c.closest(np.zeros((2, 3)), np.array([[1.0, 0, 0], [0, 0, 0]]))
    with pytest.raises(ValueError, match="NaN or infinite"):
        c.closest(np.zeros((1, 3)), np.array([[np.inf, 0, 0]]))
    with pytest.raises(ValueError, match="tmax"):
        c.occluded(np.zeros((2, 3)), np.ones((2, 3)), np.array([1.0, np.nan]))
    with pytest.raises(ValueError, match="tmax"):
        c.occluded(np.zeros((2, 3)), np.ones((2, 3)), np.ones(3))
