"""Camera moves of the viewer: orbit keeps the distance and the look-at point, pan moves both
ends alike, dolly scales the distance, and the [camera] block loads back."""

from __future__ import annotations

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from scanray.scene.load import camera_from_dict
from scanray.view.orbit import POLE_MARGIN, camera_toml, dolly, orbit, pan

CAM = {"position": [0.0, 1.2, -6.0], "look_at": [0.0, 1.0, 0.0], "up": [0.0, 1.0, 0.0],
       "fov": 45.0, "width": 64, "height": 48}
angle = st.floats(-3.0, 3.0)


def _dist(c):
    return float(np.linalg.norm(np.subtract(c["position"], c["look_at"])))


@given(angle, angle)
def test_orbit_keeps_distance_and_stays_off_the_pole(yaw, pitch):
    c = orbit(CAM, yaw, pitch)
    assert math.isclose(_dist(c), _dist(CAM), rel_tol=1e-9)
    assert c["look_at"] == CAM["look_at"]
    off = np.subtract(c["position"], c["look_at"]) / _dist(c)
    assert math.acos(min(1.0, abs(off[1]))) >= POLE_MARGIN * 0.999
    camera_from_dict(c)  # still a valid camera


def test_orbit_yaw_turns_about_up():
    c = orbit(CAM, math.pi / 2, 0.0)
    assert np.allclose(c["position"], [6.0, 1.2, 0.0], atol=1e-9) or \
        np.allclose(c["position"], [-6.0, 1.2, 0.0], atol=1e-9)


@given(st.floats(-2, 2), st.floats(-2, 2))
def test_pan_moves_both_ends(dx, dy):
    c = pan(CAM, dx, dy)
    d = np.subtract(c["position"], CAM["position"])
    assert np.allclose(d, np.subtract(c["look_at"], CAM["look_at"]))
    f = np.subtract(CAM["look_at"], CAM["position"])
    assert abs(float(d @ f)) < 1e-9 * (1 + np.linalg.norm(d) * np.linalg.norm(f))


def test_dolly_scales_and_is_bounded():
    assert math.isclose(_dist(dolly(CAM, 0.5)), 0.5 * _dist(CAM))
    c = CAM
    for _ in range(100):
        c = dolly(c, 0.1, _dist(CAM))
    assert _dist(c) >= 1e-3 * _dist(CAM) * 0.999


def test_camera_toml_round_trip():
    c = orbit(CAM, 0.3, 0.2)
    back = tomllib.loads(camera_toml(c))["camera"]
    assert np.allclose(back["position"], c["position"], rtol=1e-5)
    assert back["width"] == 64 and back["fov"] == 45.0
