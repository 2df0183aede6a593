"""The sky (shading/sky.py) against hand-computed values: POV-Ray's ramp wave, the colour
map's interpolation and clamping, and the layers' filter / transmit compositing over the
background; the packed table (scene/pack.py sky_table) in the order the kernel reads."""

import math

import numpy as np
import pytest

from scanray.scene import layout as L
from scanray.scene.model import SkyLayer
from scanray.scene.pack import sky_table
from scanray.shading.sky import color_map, ramp, sky_color

RED_BLUE = ((0.0, 1.0, 0.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 1.0, 0.0, 0.0))


@pytest.mark.parametrize("v,want", [
    (0.0, 0.0), (0.25, 0.25), (1.0, 1.0),  # 1 keeps the top of the map (fmod by 1.00001)
    (-0.25, 0.75), (-1.0, 0.0), (1.5, 1.5 - 1.00001), (-1.5, -1.5 + 1.00001 + 1),
])
def test_ramp_is_povray_s_ramp_wave(v, want):
    # -1.5: fmod gives -1.5 + 1.00001 = -0.49999, then minus floor(-0.49999) = + 1
    assert ramp(v) == pytest.approx(want, abs=1e-12)


def test_color_map_interpolates_and_holds_its_ends():
    t = sky_table([SkyLayer(colors=((0.2, 1.0, 0.0, 0.0, 0.0, 0.0),
                                    (0.6, 0.0, 1.0, 0.0, 0.5, 0.0),
                                    (0.6, 0.0, 0.0, 1.0, 0.0, 0.0),  # a step at 0.6
                                    (1.0, 1.0, 1.0, 1.0, 0.0, 1.0)))])
    assert t.shape == (5, L.SKY_N) and t[0, L.SKY_COUNT] == 4

    def at(v):
        return color_map(t, 1, 4, v)

    assert at(0.0) == (1.0, 0.0, 0.0, 0.0, 0.0)  # below the first entry: its colour
    assert at(0.2) == (1.0, 0.0, 0.0, 0.0, 0.0)
    assert at(0.3) == pytest.approx((0.75, 0.25, 0.0, 0.125, 0.0))  # a quarter of the way
    assert at(0.6) == (0.0, 1.0, 0.0, 0.5, 0.0)  # at the step: the lower side, as POV-Ray
    assert at(0.8) == pytest.approx((0.5, 0.5, 1.0, 0.0, 0.5))  # from the step's upper side
    assert at(1.2) == (1.0, 1.0, 1.0, 0.0, 1.0)  # above the last: its colour


def test_gradient_sky_by_direction():
    # gradient y, scale 2 translate -1 (POV-Ray's idiom): v = (y + 1) / 2, red below, blue
    # above; the direction need not be unit
    t = sky_table([SkyLayer(gradient=(0.0, 0.5, 0.0), offset=0.5, colors=RED_BLUE)])
    bg = (0.0, 1.0, 0.0)
    assert sky_color(t, (0.0, 3.0, 0.0), bg) == pytest.approx((0.0, 0.0, 1.0))
    assert sky_color(t, (0.0, -1.0, 0.0), bg) == pytest.approx((1.0, 0.0, 0.0))
    assert sky_color(t, (2.0, 0.0, 0.0), bg) == pytest.approx((0.5, 0.0, 0.5))
    y = math.sin(math.radians(30))  # 30 degrees up: v = 0.75
    assert sky_color(t, (math.cos(math.radians(30)), y, 0.0), bg) == \
        pytest.approx((0.25, 0.0, 0.75))


def test_plain_gradient_wraps_below_the_horizon():
    # gradient y unscaled: v = y above, 1 + y below (frac), so straight down is red again
    t = sky_table([SkyLayer(gradient=(0.0, 1.0, 0.0), colors=RED_BLUE)])
    bg = (0.0, 0.0, 0.0)
    assert sky_color(t, (0.0, 1.0, 0.0), bg) == pytest.approx((0.0, 0.0, 1.0))
    d = (math.sqrt(1 - 0.25 ** 2), -0.25, 0.0)  # v = 0.75
    assert sky_color(t, d, bg) == pytest.approx((0.25, 0.0, 0.75))
    assert sky_color(t, (0.0, -1.0, 0.0), bg) == pytest.approx((1.0, 0.0, 0.0))


def test_layers_composite_by_filter_and_transmit_over_the_background():
    bg = (0.2, 0.4, 0.6)
    grey = SkyLayer(colors=((0.0, 0.5, 0.5, 0.5, 0.0, 0.0),))  # opaque bottom layer
    # on top: rgb (1, 0.5, 0) with filter 0.4 and transmit 0.2: adds C (1 - 0.6) and lets
    # through C * 0.4 + 0.2 of the grey
    top = SkyLayer(colors=((0.0, 1.0, 0.5, 0.0, 0.4, 0.2),))
    t = sky_table([grey, top])
    assert t[0, L.SKY_COUNT] == 1 and t[1, L.SKY_COLOR] == 1.0  # the top layer comes first
    d = (0.0, 0.0, 1.0)
    want = tuple(c * 0.4 + 0.5 * (c * 0.4 + 0.2) for c in (1.0, 0.5, 0.0))
    assert sky_color(t, d, bg) == pytest.approx(want)
    # alone, the top layer lets the background through instead
    want = tuple(c * 0.4 + b * (c * 0.4 + 0.2) for c, b in zip((1.0, 0.5, 0.0), bg,
                                                                strict=True))
    assert sky_color(sky_table([top]), d, bg) == pytest.approx(want)
    # a clear layer (transmit 1) changes nothing
    clear = SkyLayer(colors=((0.0, 1.0, 1.0, 1.0, 0.0, 1.0),))
    assert sky_color(sky_table([clear]), d, bg) == pytest.approx(bg)


def test_no_layers_is_an_empty_table():
    t = sky_table([])
    assert t.shape == (0, L.SKY_N) and t.dtype == np.float64
