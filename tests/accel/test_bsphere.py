"""Tight bounding spheres (minimal enclosing), the conservative ray test, the counters."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from accel_cast import cast
from hypothesis import given, settings
from hypothesis import strategies as st

from scanray import stats
from scanray.accel import BSPHERE, bsphere
from scanray.geometry.bsphere import (
    box_spheres,
    min_circle,
    polygon_spheres,
    ray_hits_bsphere,
    triangle_spheres,
)
from scanray.geometry.sphere import intersect_sphere
from scanray.scene import model as m
from scanray.scene.pack import newell_normal, pack


def test_acute_triangle_gets_its_circumsphere():
    tri = np.array([[0.0, 0, 0, 2, 0, 0, 1, 1.5, 0]])
    c, r = triangle_spheres(tri)[0, :3], triangle_spheres(tri)[0, 3]
    d = np.linalg.norm(tri.reshape(3, 3) - c, axis=1)
    np.testing.assert_allclose(d, r, rtol=1e-12)  # all three on the sphere
    assert c[2] == 0.0  # centre in the triangle's plane
    assert r < np.linalg.norm([1, 1.5]) + 1e-12


def test_obtuse_triangle_gets_the_sphere_on_its_longest_edge():
    tri = np.array([[0.0, 0, 0, 4, 0, 0, 1, 0.5, 0]])
    s = triangle_spheres(tri)[0]
    np.testing.assert_allclose(s, [2, 0, 0, 2], atol=1e-12)


def test_degenerate_triangles():
    tri = np.array([[0.0, 0, 0, 1, 1, 1, 3, 3, 3], [1.0, 2, 3, 1, 2, 3, 1, 2, 3]])
    s = triangle_spheres(tri)
    np.testing.assert_allclose(s[0], [1.5, 1.5, 1.5, 1.5 * np.sqrt(3)], atol=1e-12)
    np.testing.assert_allclose(s[1], [1, 2, 3, 0], atol=1e-12)


def test_box_circumsphere():
    s = box_spheres(np.array([[0.0, 0, 0, 2, 4, 4]]))[0]
    np.testing.assert_allclose(s, [1, 2, 2, 3])


def _brute_min_circle(p):
    """Smallest of the circles on every pair as diameter and through every triple that
    contain all points (the minimal circle is one of them)."""
    best = np.inf
    for i, j in itertools.combinations(range(len(p)), 2):
        c = (p[i] + p[j]) / 2
        r = np.linalg.norm(p[i] - c)
        if np.all(np.linalg.norm(p - c, axis=1) <= r * (1 + 1e-9)):
            best = min(best, r)
    for i, j, k in itertools.combinations(range(len(p)), 3):
        a, b, q = p[i], p[j], p[k]
        den = 2 * ((b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]))
        if abs(den) < 1e-14:
            continue
        bb = np.dot(b - a, b - a)
        qq = np.dot(q - a, q - a)
        ux = ((q[1] - a[1]) * bb - (b[1] - a[1]) * qq) / den
        uy = ((b[0] - a[0]) * qq - (q[0] - a[0]) * bb) / den
        c = a + [ux, uy]
        r = np.hypot(ux, uy)
        if np.all(np.linalg.norm(p - c, axis=1) <= r * (1 + 1e-9)):
            best = min(best, r)
    return best


@settings(max_examples=60, derandomize=True, deadline=None, database=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 9))
def test_min_circle_is_minimal(seed, n):
    p = np.random.default_rng(seed).normal(size=(n, 2)) * 10.0 ** (seed % 7 - 3)
    if n > 2 and seed % 5 == 0:
        p[:, 1] = 2.0 * p[:, 0]  # collinear
    cx, cy, r2 = min_circle(p)
    r = np.sqrt(r2)
    assert np.all(np.hypot(p[:, 0] - cx, p[:, 1] - cy) <= r * (1 + 1e-9) + 1e-300)
    if n >= 2:
        assert r == pytest.approx(_brute_min_circle(p), rel=1e-7)


def test_polygon_sphere_is_the_planar_minimal_circle():
    rng = np.random.default_rng(4)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    ang = np.sort(rng.uniform(0, 2 * np.pi, 7))
    rad = rng.uniform(0.3, 1.0, 7)
    p2 = np.stack([rad * np.cos(ang), rad * np.sin(ang)], axis=1)
    v = np.array([5.0, -2.0, 1.0]) + p2[:, :1] * q[:, 0] + p2[:, 1:] * q[:, 1]
    n = newell_normal(v)
    n /= np.linalg.norm(n)
    s = polygon_spheres(v, np.array([[0, 7]]), np.array([[*n, n @ v[0]]]))[0]
    assert s[3] == pytest.approx(_brute_min_circle(p2), rel=1e-9)
    assert np.all(np.linalg.norm(v - s[:3], axis=1) <= s[3] * (1 + 1e-12))
    assert abs(n @ s[:3] - n @ v[0]) < 1e-12  # centre in the polygon's plane


@settings(max_examples=200, derandomize=True, deadline=None, database=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_ray_test_never_rejects_a_sphere_hit(seed):
    rng = np.random.default_rng(seed)
    s = 10.0 ** rng.uniform(-3, 3)
    c = rng.normal(size=3) * s * 10.0 ** rng.uniform(0, 3)
    r = s * 10.0 ** rng.uniform(-3, 0)
    o = tuple(c + rng.normal(size=3) * s * 10.0 ** rng.uniform(-1, 3))
    # aimed at a point of the sphere, grazing ones included
    u = rng.normal(size=3)
    target = c + r * u / np.linalg.norm(u) * rng.choice([1.0, 0.999999, 1.0 - 1e-12])
    d = tuple(target - o)
    tmin = 0.0
    t = intersect_sphere(c[0], c[1], c[2], r, o, d, tmin, np.inf)
    if t < np.inf:
        assert ray_hits_bsphere(c[0], c[1], c[2], r, o, d, tmin, t)


def test_ray_test_cases():
    o = (0.0, 0.0, 0.0)
    assert ray_hits_bsphere(5.0, 0.0, 0.0, 1.0, o, (1.0, 0.0, 0.0), 0.0, np.inf)
    assert not ray_hits_bsphere(5.0, 0.0, 0.0, 1.0, o, (-1.0, 0.0, 0.0), 0.0, np.inf)  # behind
    assert not ray_hits_bsphere(5.0, 3.0, 0.0, 1.0, o, (1.0, 0.0, 0.0), 0.0, np.inf)  # beside
    assert not ray_hits_bsphere(5.0, 0.0, 0.0, 1.0, o, (1.0, 0.0, 0.0), 0.0, 3.9)  # too short
    assert ray_hits_bsphere(5.0, 0.0, 0.0, 1.0, o, (1.0, 0.0, 0.0), 0.0, 4.0)  # ties kept
    assert ray_hits_bsphere(0.0, 0.0, 0.0, 1.0, o, (0.0, 1.0, 0.0), 0.0, np.inf)  # inside
    assert not ray_hits_bsphere(5.0, 0.0, 0.0, 1.0, o, (0.0, 0.0, 0.0), 0.0, np.inf)


def _scene(objs):
    return pack(m.Scene(materials={"default": m.Material()}, objects=objs))


def test_counters_bound_tests_and_hits():
    objs = [m.Box("box", min=(i, 0, 0), max=(i + 0.5, 0.5, 0.5)) for i in range(4)] + \
           [m.Sphere("sphere", center=(0.25, 3.0, 0.25), radius=0.2)]
    packed = _scene(objs)
    A = bsphere.build(packed, grid_lambda=3.0, max_prims=2)  # others' options are ignored
    assert A[0] == BSPHERE and list(A[2][:, 0]) == [0, 0, 0, 0, 1]
    cnt = stats.new(1)[0]
    # along y through box 0 only, then the sphere
    t, pid, blk = cast(A, packed.arrays, np.array([[0.25, -1.0, 0.25]]),
                       np.array([[0.0, 1.0, 0.0]]), np.zeros(1), np.full(1, np.inf), False,
                       False, cnt)
    assert pid[0] == 0 and t[0] == 1.0 and blk[0] == 0
    # closest: 4 bound tests, 1 passes (box 0); the sphere is tested directly.
    # any-hit: box 0's bound comes first and blocks.
    assert cnt[stats.BOUND_TESTS] == 4 + 1 and cnt[stats.BOUND_HITS] == 1 + 1
    assert cnt[stats.TESTS] == 2 + 1


def test_bounds_contain_their_primitives_and_are_tight():
    rng = np.random.default_rng(0)
    v = rng.normal(size=(30, 3))
    objs = [m.Mesh("mesh", vertices=v, faces=np.arange(30).reshape(-1, 3)),
            m.Box("box", min=(0, 0, 0), max=(1, 2, 3)),
            m.Polygon("polygon", vertices=np.array([[0, 0, 1.0], [2, 0, 1], [2, 1, 1], [0, 1, 1]])),
            m.Sphere("sphere", center=(1, 2, 3), radius=0.5)]
    packed = _scene(objs)
    s = bsphere.bounding_spheres(packed.arrays)
    tri = v.reshape(-1, 3, 3)
    for k in range(10):
        d = np.linalg.norm(tri[k] - s[k, :3], axis=1)
        assert np.all(d <= s[k, 3] * (1 + 1e-12))
        assert d.max() == pytest.approx(s[k, 3])  # a vertex on the sphere
        # never larger than the sphere on the longest edge or the box's circumsphere
        lo, hi = tri[k].min(0), tri[k].max(0)
        assert s[k, 3] <= np.linalg.norm(hi - lo) / 2 * (1 + 1e-12)
    np.testing.assert_allclose(s[10], [0.5, 1, 1.5, np.sqrt(14) / 2])
    np.testing.assert_allclose(s[11], [1, 0.5, 1, np.sqrt(1.25)], atol=1e-12)
    np.testing.assert_allclose(s[12], [1, 2, 3, 0.5])
    assert bsphere.describe(A := bsphere.build(packed))["bounding_spheres"] == 12
    assert bsphere.describe(A)["spheres_tested_directly"] == 1
