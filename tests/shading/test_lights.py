"""shading/lights.py: the direction to a light and its falloff, the one rule both pipelines
use (the jitted function itself, against the formulas written out in NumPy)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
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
def test_point_light_direction_distance_and_falloff(pos, p, falloff):
    d = np.subtract(pos, p)
    dist = float(np.linalg.norm(d))
    ldir, got_dist, atten = light_at(light_row(L.LIGHT_POINT, pos, falloff=falloff), p)
    if dist == 0.0:
        assert ldir == (0.0, 0.0, 0.0) and got_dist == 0.0 and atten == 0.0
        return
    assert math.isclose(got_dist, dist, rel_tol=1e-12)
    np.testing.assert_allclose(ldir, d / dist, rtol=1e-12, atol=1e-15)
    assert math.isclose(np.linalg.norm(ldir), 1.0, rel_tol=1e-12)
    assert math.isclose(atten, 1.0 / dist**2 if falloff else 1.0, rel_tol=1e-12)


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
