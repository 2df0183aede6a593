"""Analytic tests of every intersection routine: hit, miss, tangent, inside, parallel,
behind the origin, degenerate input. The jitted functions are called directly."""

import math

import numpy as np
import pytest

from scanray.geometry.aabb import box_normal, intersect_box
from scanray.geometry.plane import intersect_plane
from scanray.geometry.polygon import intersect_polygon
from scanray.geometry.sphere import intersect_sphere
from scanray.geometry.triangle import intersect_triangle

INF = math.inf


def sphere(o, d, c=(0.0, 0.0, 0.0), r=1.0, tmin=0.0, tmax=INF):
    return intersect_sphere(c[0], c[1], c[2], r, tuple(map(float, o)), tuple(map(float, d)),
                            tmin, tmax)


class TestSphere:
    def test_hit_front(self):
        assert sphere((0, 0, -5), (0, 0, 1)) == pytest.approx(4.0)

    def test_miss(self):
        assert sphere((0, 2, -5), (0, 0, 1)) == INF

    def test_tangent_hits_once(self):
        assert sphere((0, 1, -5), (0, 0, 1)) == pytest.approx(5.0)

    def test_from_inside_gives_far_root(self):
        assert sphere((0, 0, 0), (1, 0, 0)) == pytest.approx(1.0)

    def test_behind_origin(self):
        assert sphere((0, 0, 5), (0, 0, 1)) == INF

    def test_unnormalised_direction_t_in_its_units(self):
        assert sphere((0, 0, -5), (0, 0, 2)) == pytest.approx(2.0)

    def test_tmax_clips(self):
        assert sphere((0, 0, -5), (0, 0, 1), tmax=3.9) == INF

    def test_far_away_sphere_precise(self):
        t = sphere((0, 0, -1e7), (0, 0, 1), r=1.0)
        assert t == pytest.approx(1e7 - 1.0, rel=1e-14)

    def test_origin_just_outside(self):
        t = sphere((0, 0, -(1 + 1e-6)), (0, 0, 1))
        assert t == pytest.approx(1e-6, rel=1e-6)

    def test_zero_direction(self):
        assert sphere((0, 0, -5), (0, 0, 0)) == INF


TRI = np.array([[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]])


def tri(o, d, tmin=0.0, tmax=INF, t=TRI):
    return intersect_triangle(np.ascontiguousarray(t.reshape(3, 3)), np.array([[0, 1, 2]]), 0,
                              tuple(map(float, o)), tuple(map(float, d)), tmin, tmax)


class TestTriangle:
    def test_hit_with_barycentrics(self):
        t, u, v = tri((0.25, 0.5, -1), (0, 0, 1))
        assert (t, u, v) == pytest.approx((1.0, 0.25, 0.5))

    def test_hit_from_behind_two_sided(self):
        t, _, _ = tri((0.25, 0.25, 1), (0, 0, -1))
        assert t == pytest.approx(1.0)

    def test_miss_outside(self):
        assert tri((0.8, 0.8, -1), (0, 0, 1))[0] == INF

    def test_edge_and_vertex_inclusive(self):
        assert tri((0.5, 0.5, -1), (0, 0, 1))[0] == pytest.approx(1.0)  # hypotenuse
        assert tri((0.0, 0.0, -1), (0, 0, 1))[0] == pytest.approx(1.0)  # vertex

    def test_parallel(self):
        assert tri((0.2, 0.2, -1), (1, 0, 0))[0] == INF

    def test_behind_origin(self):
        assert tri((0.2, 0.2, 1), (0, 0, 1))[0] == INF

    def test_degenerate_never_hits(self):
        flat = np.array([[0.0, 0, 0, 1, 1, 1, 2, 2, 2]])
        assert tri((0.5, 0.5, -1), (0, 0, 1), t=flat)[0] == INF

    def test_origin_on_surface_excluded(self):
        assert tri((0.2, 0.2, 0), (0, 0, 1))[0] == INF


class TestPlane:
    def test_hit(self):
        assert intersect_plane(0, 0, 0, 0, 1, 0, (0.0, 2.0, 0.0), (0.0, -1.0, 0.0), 0.0,
                               INF) == pytest.approx(2.0)

    def test_parallel(self):
        assert intersect_plane(0, 0, 0, 0, 1, 0, (0.0, 2.0, 0.0), (1.0, 0.0, 0.0), 0.0,
                               INF) == INF

    def test_behind(self):
        assert intersect_plane(0, 0, 0, 0, 1, 0, (0.0, 2.0, 0.0), (0.0, 1.0, 0.0), 0.0,
                               INF) == INF

    def test_from_below(self):
        assert intersect_plane(0, 0, 0, 0, 1, 0, (0.0, -3.0, 0.0), (0.0, 1.0, 0.0), 0.0,
                               INF) == pytest.approx(3.0)


def poly_arrays(verts):
    v = np.asarray(verts, dtype=float)
    from scanray.scene.pack import newell_normal

    n = newell_normal(v)
    n /= np.linalg.norm(n)
    return v, np.array([[0, len(v)]], np.int64), np.array([[*n, n @ v[0]]])


# an L-shaped (concave) polygon in the z = 0 plane
L_SHAPE = [(0, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 0), (1, 2, 0), (0, 2, 0)]


class TestPolygon:
    @pytest.mark.parametrize("x,y,hit", [(0.5, 0.5, True), (1.5, 0.5, True), (0.5, 1.5, True),
                                         (1.5, 1.5, False), (2.5, 0.5, False), (-0.1, 1, False)])
    def test_concave_even_odd(self, x, y, hit):
        v, info, plane = poly_arrays(L_SHAPE)
        t = intersect_polygon(v, info, plane, 0, (x, y, -1.0), (0.0, 0.0, 1.0), 0.0, INF)
        assert (t == pytest.approx(1.0)) if hit else t == INF

    def test_every_projection_axis(self):
        # the same square in each of the three axis planes: each drops another axis
        for axis in range(3):
            sq = np.zeros((4, 3))
            others = [a for a in range(3) if a != axis]
            for k, (a, b) in enumerate([(0, 0), (1, 0), (1, 1), (0, 1)]):
                sq[k, others[0]], sq[k, others[1]] = a, b
            v, info, plane = poly_arrays(sq)
            o = [0.5, 0.5, 0.5]
            o[axis] = -2.0
            d = [0.0, 0.0, 0.0]
            d[axis] = 1.0
            t = intersect_polygon(v, info, plane, 0, tuple(o), tuple(d), 0.0, INF)
            assert t == pytest.approx(2.0)

    def test_parallel_and_behind(self):
        v, info, plane = poly_arrays(L_SHAPE)
        assert intersect_polygon(v, info, plane, 0, (0.5, 0.5, -1.0), (1.0, 0.0, 0.0), 0.0,
                                 INF) == INF
        assert intersect_polygon(v, info, plane, 0, (0.5, 0.5, 1.0), (0.0, 0.0, 1.0), 0.0,
                                 INF) == INF


BOX = np.array([[-1.0, -1.0, -1.0, 1.0, 1.0, 1.0]])


class TestBox:
    def test_hit(self):
        assert intersect_box(BOX, 0, (0.0, 0.0, -5.0), (0.0, 0.0, 1.0), 0.0, INF) == \
            pytest.approx(4.0)

    def test_inside_exits(self):
        assert intersect_box(BOX, 0, (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 0.0, INF) == \
            pytest.approx(1.0)

    def test_miss_parallel_outside_slab(self):
        assert intersect_box(BOX, 0, (0.0, 2.0, -5.0), (0.0, 0.0, 1.0), 0.0, INF) == INF

    def test_behind(self):
        assert intersect_box(BOX, 0, (0.0, 0.0, 5.0), (0.0, 0.0, 1.0), 0.0, INF) == INF

    def test_diagonal_grazing_edge(self):
        t = intersect_box(BOX, 0, (-3.0, 1.0, 0.0), (1.0, 0.0, 0.0), 0.0, INF)
        assert t == pytest.approx(2.0)  # along the top face's plane: counted as touching

    def test_normals(self):
        assert box_normal(BOX, 0, (1.0, 0.2, 0.3)) == (1.0, 0.0, 0.0)
        assert box_normal(BOX, 0, (0.2, -1.0, 0.3)) == (0.0, -1.0, 0.0)
