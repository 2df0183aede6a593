"""Analytic tests of the cylinder, cone and disc routines: axis hits, grazing, inside,
parallel to the axis, behind the origin, the mirror nappe, the linear case of the cone's
quadratic, holes; normals and uv at the hit. The jitted functions are called directly on
packed rows, so the packer's layout is part of what is tested."""

import math

import numpy as np
import pytest

from scanray.geometry.cone import intersect_cone
from scanray.geometry.cylinder import intersect_cylinder
from scanray.geometry.disc import intersect_disc
from scanray.raytrace.surface import surface_at
from scanray.scene import layout as L
from scanray.scene import model as m
from scanray.scene.pack import pack

INF = math.inf
SIDE, BASE, CAP = float(L.PART_SIDE), float(L.PART_BASE), float(L.PART_CAP)


def packed(*objs):
    return pack(m.Scene(materials={"default": m.Material()}, objects=list(objs))).arrays


def ray(o, d):
    return tuple(map(float, o)), tuple(map(float, d))


CYL = packed(m.Cylinder("cylinder", base=(0, 0, 0), cap=(0, 2, 0), radius=1.0))
OPEN_CYL = packed(m.Cylinder("cylinder", base=(0, 0, 0), cap=(0, 2, 0), radius=1.0,
                             open=True))


def cyl(o, d, S=CYL, tmin=0.0, tmax=INF):
    return intersect_cylinder(S[L.S_CYL], 0, *ray(o, d), tmin, tmax)


class TestCylinder:
    def test_side_hit_front(self):
        assert cyl((0, 1, -5), (0, 0, 1)) == (pytest.approx(4.0), SIDE)

    def test_down_the_axis_hits_the_cap(self):
        assert cyl((0, 5, 0), (0, -1, 0)) == (pytest.approx(3.0), CAP)
        assert cyl((0.3, -4, 0.2), (0, 1, 0)) == (pytest.approx(4.0), BASE)

    def test_open_cylinder_seen_down_its_axis_is_missed(self):
        assert cyl((0, 5, 0), (0, -1, 0), OPEN_CYL)[0] == INF
        assert cyl((0.5, 5, 0), (0, -1, 0), OPEN_CYL)[0] == INF

    def test_parallel_to_the_axis_outside_misses(self):
        assert cyl((1.5, 5, 0), (0, -1, 0))[0] == INF

    def test_inside_capped_exits_through_side_or_cap(self):
        assert cyl((0, 1, 0), (0, 0, 1)) == (pytest.approx(1.0), SIDE)
        assert cyl((0, 1, 0), (0, 1, 0)) == (pytest.approx(1.0), CAP)

    def test_inside_open_sees_the_far_wall(self):
        assert cyl((0, 1, 0), (1, 0, 0), OPEN_CYL) == (pytest.approx(1.0), SIDE)
        # looking out of the open end: nothing
        assert cyl((0, 1, 0), (0, 1, 0), OPEN_CYL)[0] == INF

    def test_through_an_open_end_hits_the_inner_wall(self):
        # from above, slanting in through the open top: the far wall's inside
        t, part = cyl((0, 3, 0), (1, -1, 0), OPEN_CYL)
        assert (t, part) == (pytest.approx(1.0), SIDE)

    def test_grazing_tangent_hits_once(self):
        assert cyl((1, 1, -5), (0, 0, 1))[0] == pytest.approx(5.0)
        assert cyl((1 + 1e-9, 1, -5), (0, 0, 1))[0] == INF

    def test_behind_origin_and_tmax(self):
        assert cyl((0, 1, 5), (0, 0, 1))[0] == INF
        assert cyl((0, 1, -5), (0, 0, 1), tmax=3.9)[0] == INF
        assert cyl((0, 1, -5), (0, 0, 1), tmin=4.5) == (pytest.approx(6.0), SIDE)

    def test_above_the_top_misses_the_side(self):
        assert cyl((0, 2.5, -5), (0, 0, 1))[0] == INF

    def test_unnormalised_direction_t_in_its_units(self):
        assert cyl((0, 1, -5), (0, 0, 2))[0] == pytest.approx(2.0)

    def test_far_away_precise(self):
        t, _ = cyl((0, 1, -1e7), (0, 0, 1))
        assert t == pytest.approx(1e7 - 1.0, rel=1e-14)

    def test_oblique_axis(self):
        # a cylinder along (1, 1, 1): a ray through its middle, perpendicular to the axis
        S = packed(m.Cylinder("cylinder", base=(0, 0, 0), cap=(2, 2, 2), radius=0.5))
        mid = np.array([1.0, 1.0, 1.0])
        perp = np.array([1.0, -1.0, 0.0]) / math.sqrt(2)
        t, part = intersect_cylinder(S[L.S_CYL], 0, *ray(mid - 3 * perp, perp), 0.0, INF)
        assert (t, part) == (pytest.approx(2.5), SIDE)

    def test_normals_and_uv(self):
        S = CYL
        for o, d, n, v in (((0, 1, -5), (0, 0, 1), (0, 0, -1), 0.5),
                           ((0, 5, 0.5), (0, -1, 0), (0, 1, 0), 0.5),
                           ((0, -5, 0), (0, 1, 0), (0, -1, 0), 1.0)):
            o, d = ray(o, d)
            t, part = intersect_cylinder(S[L.S_CYL], 0, o, d, 0.0, INF)
            p, ng, ns, uv = surface_at.py_func(S, 0, o, d, t, part, 0.0)
            np.testing.assert_allclose(ng, n, atol=1e-12)
            assert ns == ng
            assert uv[1] == pytest.approx(v)
            assert 0.0 <= uv[0] < 1.0


CONE = packed(m.Cone("cone", base=(0, 0, 0), base_radius=1.0, cap=(0, 2, 0), cap_radius=0.0))
OPEN_CONE = packed(m.Cone("cone", base=(0, 0, 0), base_radius=1.0, cap=(0, 2, 0),
                          cap_radius=0.0, open=True))


def cone(o, d, S=CONE, tmin=0.0, tmax=INF):
    return intersect_cone(S[L.S_CONE], 0, *ray(o, d), tmin, tmax)


class TestCone:
    def test_side_hit_at_half_height(self):
        # radius 0.5 at y = 1
        assert cone((0, 1, -5), (0, 0, 1)) == (pytest.approx(4.5), SIDE)

    def test_apex_down_the_axis(self):
        assert cone((0, 5, 0), (0, -1, 0)) == (pytest.approx(3.0), SIDE)

    def test_base_cap_from_below(self):
        assert cone((0.2, -1, 0), (0, 1, 0)) == (pytest.approx(1.0), BASE)
        assert cone((0.2, -1, 0), (0, 1, 0), OPEN_CONE) == (pytest.approx(1.0 + 1.6), SIDE)

    def test_mirror_nappe_beyond_the_apex_is_not_there(self):
        # the double cone would be hit at radius 0.5, y = 3
        assert cone((0, 3, -5), (0, 0, 1))[0] == INF

    def test_inside(self):
        assert cone((0, 0.5, 0), (1, 0, 0)) == (pytest.approx(0.75), SIDE)
        assert cone((0, 0.5, 0), (0, -1, 0)) == (pytest.approx(0.5), BASE)

    def test_parallel_to_a_generator_the_linear_case(self):
        # a 45-degree cone: direction (-1, 1, 0) makes the quadratic's a exactly 0
        S = packed(m.Cone("cone", base=(0, 0, 0), base_radius=1.0, cap=(0, 1, 0),
                          cap_radius=0.0, open=True))
        t, part = intersect_cone(S[L.S_CONE], 0, *ray((0.5, -1, 0), (-1, 1, 0)), 0.0, INF)
        assert (t, part) == (pytest.approx(1.25), SIDE)

    def test_frustum_caps_both_ends(self):
        S = packed(m.Cone("cone", base=(0, 0, 0), base_radius=0.5, cap=(0, 1, 0),
                          cap_radius=1.0))
        assert intersect_cone(S[L.S_CONE], 0, *ray((0.8, 3, 0), (0, -1, 0)), 0.0, INF) == \
            (pytest.approx(2.0), CAP)
        # outside the base cap's radius but inside the top's: the side, from below
        t, part = intersect_cone(S[L.S_CONE], 0, *ray((0.8, -3, 0), (0, 1, 0)), 0.0, INF)
        assert (t, part) == (pytest.approx(3.6), SIDE)

    def test_grazing_and_behind(self):
        # tangent to the cone at y = 1 (radius 0.5)
        assert cone((0.5, 1, -5), (0, 0, 1))[0] == pytest.approx(5.0)
        assert cone((0, 1, 5), (0, 0, 1))[0] == INF

    def test_normal_is_the_gradient(self):
        o, d = ray((0, 1, -5), (0, 0, 1))
        t, part = intersect_cone(CONE[L.S_CONE], 0, o, d, 0.0, INF)
        _, ng, _, uv = surface_at.py_func(CONE, 0, o, d, t, part, 0.0)
        np.testing.assert_allclose(ng, np.array([0, 0.5, -1.0]) / math.sqrt(1.25), atol=1e-12)
        assert uv[1] == pytest.approx(0.5)


DISC = packed(m.Disc("disc", center=(0, 0, 0), normal=(0, 0, 1), radius=2.0,
                     hole_radius=0.5))


def disc(o, d, tmin=0.0, tmax=INF):
    return intersect_disc(DISC[L.S_DISC], 0, *ray(o, d), tmin, tmax)


class TestDisc:
    def test_hit_from_both_sides(self):
        assert disc((1, 0, -3), (0, 0, 1)) == pytest.approx(3.0)
        assert disc((1, 0, 3), (0, 0, -1)) == pytest.approx(3.0)

    def test_hole_and_outside(self):
        assert disc((0.2, 0.2, -3), (0, 0, 1)) == INF
        assert disc((2.1, 0, -3), (0, 0, 1)) == INF

    def test_rims_are_inclusive(self):
        assert disc((2, 0, -3), (0, 0, 1)) == pytest.approx(3.0)
        assert disc((0, 0.5, -3), (0, 0, 1)) == pytest.approx(3.0)

    def test_parallel_and_behind(self):
        assert disc((1, 0, 0), (1, 0, 0)) == INF
        assert disc((1, 0, 1), (0, 0, 1)) == INF

    def test_uv_runs_from_rim_to_hole(self):
        for x, v in ((2.0, 0.0), (0.5, 1.0), (1.25, 0.5)):
            o, d = ray((x, 0, -3), (0, 0, 1))
            t = disc(o, d)
            _, ng, _, uv = surface_at.py_func(DISC, 0, o, d, t, 0.0, 0.0)
            assert ng == (0.0, 0.0, 1.0)
            assert uv[1] == pytest.approx(v)


def test_capped_surface_is_watertight():
    """Rays from random origins aimed at points on capped cylinders and cones (rims and
    points a hair beside them included) all hit, no later than the aimed point (pbrt's
    re-intersection test, seeded). An apex is left out: a ray through it from outside the
    cone's angle touches the surface at one point, which rounding may miss like a tangent."""
    rng = np.random.default_rng(15)
    for _ in range(30):
        scale = 10.0 ** rng.uniform(-2, 2)
        b = rng.normal(size=3) * scale
        c = b + rng.normal(size=3) * scale
        r0, r1 = rng.uniform(0.05, 1.0, 2) * scale
        u = rng.random()
        if u < 0.3:
            r1 = 0.0
        elif u < 0.6:
            r1 = r0  # a cylinder: the same routine with k = 0
        S = packed(m.Cone("cone", base=tuple(b), base_radius=float(r0), cap=tuple(c),
                          cap_radius=float(r1)))
        row = S[L.S_CONE][0]
        a, h, ref = row[3:6], row[6], row[9:12]
        e2 = np.cross(a, ref)
        phi = rng.uniform(0, 2 * np.pi, 200)
        # the rims (z = 0, 1) and just beside them, or anywhere
        z = rng.choice([0.0, 1.0, 1e-9, 1 - 1e-9], 200)
        z = np.where(rng.random(200) < 0.5, rng.uniform(0, 1, 200), z)
        rad = (r0 + (r1 - r0) * z)[:, None] * (np.cos(phi)[:, None] * ref +
                                               np.sin(phi)[:, None] * e2)
        targets = b + (z * h)[:, None] * a + rad
        for p in targets[r0 + (r1 - r0) * z > 1e-3 * max(r0, r1)]:
            o = p + rng.normal(size=3) * 10 * scale
            d = p - o
            t, _ = intersect_cone(S[L.S_CONE], 0, *ray(o, d), 0.0, INF)
            assert t <= 1.0 + 1e-9, (o, d, t)
