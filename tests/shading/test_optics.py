"""Reflection and refraction identities (property tests) and the TIR threshold."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from scanray.shading.optics import reflect, refract

unit = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(
    lambda v: 0.1 < np.linalg.norm(v))


def _n(v):
    v = np.asarray(v, dtype=float)
    return tuple(v / np.linalg.norm(v))


@settings(max_examples=200, derandomize=True, deadline=None)
@given(unit, unit)
def test_reflection_keeps_length_and_angle(d, n):
    d, n = _n(d), _n(n)
    r = reflect(d, n)
    assert math.isclose(np.linalg.norm(r), 1.0, rel_tol=1e-12)
    assert math.isclose(np.dot(r, n), -np.dot(d, n), abs_tol=1e-12)


@settings(max_examples=200, derandomize=True, deadline=None)
@given(unit, unit, st.floats(0.3, 3.0))
def test_refraction_obeys_snell(d, n, eta):
    d, n = _n(d), _n(n)
    if np.dot(d, n) > 0:
        n = tuple(-x for x in n)
    cosi = -np.dot(d, n)
    sin_i = np.linalg.norm(np.cross(d, n))  # better than sqrt(1 - cos^2) near normal
    assert cosi >= 0
    ok, t = refract(d, n, eta)
    if eta * sin_i > 1.0 + 1e-9:
        assert not ok  # total internal reflection
        return
    if eta * sin_i > 1.0 - 1e-9:
        return  # at the critical angle either answer is right
    assert ok
    cost = -np.dot(t, n)
    assert cost >= 0  # through the surface
    sin_t = np.linalg.norm(np.cross(t, n))
    assert math.isclose(sin_t, eta * sin_i, abs_tol=1e-9)
    # t lies in the plane of d and n
    assert abs(np.dot(np.cross(d, n), t)) < 1e-9


def test_tir_threshold_glass_to_air():
    critical = math.asin(1 / 1.5)
    n = (0.0, 1.0, 0.0)
    for angle, expect in ((critical - 1e-6, True), (critical + 1e-6, False)):
        d = (math.sin(angle), -math.cos(angle), 0.0)
        ok, _ = refract(d, n, 1.5)
        assert ok == expect


def test_normal_incidence_passes_straight():
    ok, t = refract((0.0, -1.0, 0.0), (0.0, 1.0, 0.0), 1 / 1.5)
    assert ok and np.allclose(t, (0.0, -1.0, 0.0))
