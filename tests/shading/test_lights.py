"""shading/lights.py: the direction to a light and its falloff, the one rule both pipelines
use (the jitted function itself, against the formulas written out in NumPy)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from scanray.scene import layout as L
from scanray.shading.lights import light_at, light_color


def light_row(kind, pos=(0.0, 0.0, 0.0), direction=(0.0, 0.0, -1.0), color=(1.0, 0.5, 0.25),
              falloff=False):
    row = np.zeros(L.LIGHT_N)
    row[L.LIGHT_KIND] = kind
    row[L.LIGHT_POS:L.LIGHT_POS + 3] = pos
    row[L.LIGHT_DIR:L.LIGHT_DIR + 3] = direction
    row[L.LIGHT_COLOR:L.LIGHT_COLOR + 3] = color
    row[L.LIGHT_FALLOFF] = 1.0 if falloff else 0.0
    return row


coord = st.floats(-1e3, 1e3, allow_nan=False)
point = st.tuples(coord, coord, coord)


@settings(max_examples=200, deadline=None)
@given(pos=point, p=point, falloff=st.booleans())
# a distance that is itself subnormal: the direction still has every bit
@example(pos=(0.0, 0.0, 0.0), p=(0.0, 2.2250738585e-313, 2.2250738585e-313), falloff=False)
def test_point_light_direction_distance_and_falloff(pos, p, falloff):
    d = np.subtract(pos, p)
    dist = math.dist(pos, p)  # scaled, so exact where the squares would be subnormal
    ldir, got_dist, atten = light_at(light_row(L.LIGHT_POINT, pos, falloff=falloff), p)
    if dist == 0.0:
        assert ldir == (0.0, 0.0, 0.0) and got_dist == 0.0 and atten == 0.0
        return
    assert math.isclose(got_dist, dist, rel_tol=1e-12)
    u = d / np.abs(d).max()  # the direction from the scaled way (dist may be subnormal)
    np.testing.assert_allclose(ldir, u / np.linalg.norm(u), rtol=1e-12, atol=1e-15)
    assert math.isclose(np.linalg.norm(ldir), 1.0, rel_tol=1e-12)
    square = dist * dist
    want = (1.0 / square if square > 0 else math.inf) if falloff else 1.0  # inf: underflow
    assert math.isclose(atten, want, rel_tol=1e-12)


def test_directional_light_points_against_its_travel_at_infinity():
    ldir, dist, atten = light_at(light_row(L.LIGHT_DIRECTIONAL, direction=(0.0, -0.6, 0.8)),
                                 (3.0, 4.0, 5.0))
    assert ldir == (-0.0, 0.6, -0.8) and dist == math.inf and atten == 1.0


def test_a_point_at_the_light_gets_no_direction_and_no_light():
    """The guard: dist == 0 would divide by zero; the light then adds nothing, because every
    caller's facing test N.L > 0 fails on the zero vector."""
    row = light_row(L.LIGHT_POINT, pos=(1.0, 2.0, 3.0), falloff=True)
    ldir, dist, atten = light_at(row, (1.0, 2.0, 3.0))
    assert ldir == (0.0, 0.0, 0.0) and dist == 0.0 and atten == 0.0
    assert light_color(row, atten) == (0.0, 0.0, 0.0)


def test_light_color_scales_the_light_colour():
    assert light_color(light_row(L.LIGHT_POINT, color=(1.0, 0.5, 0.25)), 2.0) == (2.0, 1.0, 0.5)


def spot_row(radius=30.0, falloff=45.0, tightness=0.0):
    row = light_row(L.LIGHT_POINT, pos=(0.0, 0.0, 0.0), direction=(0.0, 0.0, -1.0))
    row[L.LIGHT_SPOT] = 1.0
    row[L.LIGHT_SPOT_COS_RADIUS] = math.cos(math.radians(radius))
    row[L.LIGHT_SPOT_COS_FALLOFF] = math.cos(math.radians(falloff))
    row[L.LIGHT_SPOT_TIGHTNESS] = tightness
    return row


def at_angle(deg):
    """A point one unit from the spot light, ``deg`` degrees off its axis (-z)."""
    a = math.radians(deg)
    return (math.sin(a), 0.0, -math.cos(a))


def test_a_spot_light_is_full_inside_its_radius_dark_past_its_falloff():
    row = spot_row()
    assert light_at(row, at_angle(0.0))[2] == 1.0
    assert light_at(row, at_angle(29.0))[2] == 1.0
    assert light_at(row, at_angle(46.0))[2] == 0.0
    assert light_at(row, at_angle(120.0))[2] == 0.0
    # between: POV-Ray's cubic step in cos, rising monotonically
    vals = [light_at(row, at_angle(a))[2] for a in np.linspace(44.0, 31.0, 14)]
    assert all(0.0 < v < 1.0 for v in vals) and vals == sorted(vals)
    lo, hi = math.cos(math.radians(45)), math.cos(math.radians(30))
    t = (math.cos(math.radians(37.0)) - lo) / (hi - lo)
    assert math.isclose(light_at(row, at_angle(37.0))[2], 3 * t * t - 2 * t ** 3,
                        rel_tol=1e-12)


def test_spot_tightness_narrows_the_beam():
    row = spot_row(radius=90.0, falloff=90.0, tightness=10.0)
    assert math.isclose(light_at(row, at_angle(20.0))[2], math.cos(math.radians(20)) ** 10,
                        rel_tol=1e-12)


def test_an_area_light_spreads_its_lights_over_its_axes():
    from scanray.shading.lights import light_count, light_sample_at

    row = light_row(L.LIGHT_POINT, pos=(0.0, 4.0, 0.0))
    row[L.LIGHT_AREA_U:L.LIGHT_AREA_U + 3] = (2.0, 0.0, 0.0)
    row[L.LIGHT_AREA_V:L.LIGHT_AREA_V + 3] = (0.0, 0.0, 1.0)
    row[L.LIGHT_AREA_NU], row[L.LIGHT_AREA_NV] = 3, 2
    assert light_count(row) == 6
    p = (0.0, 0.0, 0.0)
    pos = []
    for k in range(6):
        ldir, dist, _ = light_sample_at(row, p, k)
        pos.append(np.multiply(ldir, dist))
    np.testing.assert_allclose(pos, [[x, 4.0, z] for z in (-0.5, 0.5) for x in (-1, 0, 1)],
                               atol=1e-12)
    # jittered: each light moves within its cell, the same way every time at one point
    row[L.LIGHT_AREA_JITTER] = 1.0
    a = [light_sample_at(row, p, k) for k in range(6)]
    assert a == [light_sample_at(row, p, k) for k in range(6)]
    for k, (ldir, dist, _) in enumerate(a):
        q = np.multiply(ldir, dist)
        assert abs(q[0] - pos[k][0]) <= 0.5 and abs(q[2] - pos[k][2]) <= 0.5
    # the rasteriser's rule: the centre
    ldir, dist, _ = light_at(row, p)
    np.testing.assert_allclose(np.multiply(ldir, dist), (0.0, 4.0, 0.0), atol=1e-12)
