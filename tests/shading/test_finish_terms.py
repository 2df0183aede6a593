"""POV-Ray's finish terms beside Whitted's (shading/whitted.py finish_terms): the classic
path unchanged, each new term against its formula, and the filter / transmit semantics in
rendered images (analytic scenes)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import scanray
from scanray.scene import layout as L
from scanray.scene.model import Material
from scanray.scene.pack import _material_row
from scanray.shading.whitted import finish_terms, light_terms, metallic_tint

unit = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(
    lambda v: 0.1 < np.linalg.norm(v)).map(lambda v: tuple(np.asarray(v) / np.linalg.norm(v)))
col = st.tuples(*[st.floats(0, 1)] * 3)


def table(**kw) -> np.ndarray:
    return _material_row(Material(**kw), -1)[None, :]


@settings(max_examples=200, derandomize=True, deadline=None)
@given(unit, unit, unit, col, st.floats(0, 1), st.floats(0, 1), st.floats(1, 200), col)
def test_classic_materials_take_the_whitted_path_bit_for_bit(n, v, l, c, kd, ks, sh, il):
    M = table(kd=kd, ks=ks, shininess=sh)
    assert M[0, L.MAT_EXT] == 0.0
    assert finish_terms(n, v, l, c, M, 0, il) == light_terms(n, v, l, c, kd, ks, sh, il)


def _angle_vec(deg):
    a = math.radians(deg)
    return (math.sin(a), math.cos(a), 0.0)


def test_brilliance_and_opacity_scale_the_diffuse_term():
    n = (0.0, 1.0, 0.0)
    l = _angle_vec(60)  # N.L = 0.5
    M = table(kd=0.8, brilliance=3.0, filter=0.25, transmit=0.25)
    dif, spe = finish_terms(n, n, l, (1.0, 0.5, 0.0), M, 0, (1.0, 1.0, 1.0))
    k = 0.8 * 0.5 ** 3 * (1 - 0.25 - 0.25)
    assert dif == pytest.approx((k, 0.5 * k, 0.0))
    assert spe == (0.0, 0.0, 0.0)


def test_povray_specular_uses_the_half_vector():
    n = (0.0, 1.0, 0.0)
    l = _angle_vec(40)
    v = _angle_vec(-20)  # H is 10 degrees off the normal
    M = table(kd=0.0, specular=0.7, roughness=0.05, transmit=0.9)
    _, spe = finish_terms(n, v, l, (1.0, 1.0, 1.0), M, 0, (1.0, 0.5, 0.25))
    s = 0.7 * math.cos(math.radians(10)) ** (1 / 0.05)  # not scaled by the opacity
    assert spe == pytest.approx((s, 0.5 * s, 0.25 * s))


def test_metallic_tints_highlights_toward_the_colour():
    c = (1.0, 0.5, 0.2)
    # at normal incidence the curve is ~0: the tint is the colour itself
    assert metallic_tint(1.0, c, 1.0) == pytest.approx(c, abs=1e-6)
    assert metallic_tint(0.0, c, 0.3) == (1.0, 1.0, 1.0)
    n = (0.0, 1.0, 0.0)
    M = table(kd=0.0, ks=1.0, shininess=10.0, metallic=1.0)
    _, spe = finish_terms(n, n, n, c, M, 0, (1.0, 1.0, 1.0))
    assert spe == pytest.approx(c, abs=1e-6)


def _quad_scene(material: dict, background=(0.2, 0.6, 1.0), lights=()):
    """A camera looking down -z at a 4x4 quad at z = 0 that fills the view."""
    return {
        "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0], "fov": 20, "width": 16,
                   "height": 12},
        "render": {"background": list(background), "ambient": [1, 1, 1]},
        "lights": list(lights),
        "materials": {"q": material},
        "objects": [{"kind": "polygon", "material": "q",
                     "vertices": [[-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]]}],
    }


@pytest.mark.parametrize("filt, trans, expected", [
    (0.0, 0.5, (0.1, 0.3, 0.5)),  # transmit: the background, untinted
    (0.5, 0.0, (0.1, 0.15, 0.0)),  # filter: tinted by the colour (1, 0.5, 0)
    (0.5, 0.5, (0.2, 0.45, 0.5)),
])
def test_filter_tints_and_transmit_does_not(filt, trans, expected):
    mat = {"color": [1, 0.5, 0], "ka": 0, "kd": 0, "filter": filt, "transmit": trans}
    img = scanray.render(_quad_scene(mat)).image
    assert img[6, 8] == pytest.approx(expected, abs=1e-6)


def test_ambient_is_scaled_by_the_opacity():
    mat = {"color": [1, 1, 1], "ka": 0.4, "kd": 0, "transmit": 0.75}
    img = scanray.render(_quad_scene(mat, background=(0, 0, 0))).image
    assert img[6, 8] == pytest.approx((0.1, 0.1, 0.1), abs=1e-6)  # 0.4 * (1 - 0.75)


def test_shadows_through_filtering_and_no_shadow_surfaces():
    """A lit floor under a half-transparent square: the shadow lets through
    filter * C + transmit of the light; a no-shadow square casts none."""
    def floor_value(sq_material):
        sc = {
            "camera": {"position": [0, 10, 0.01], "look_at": [0, 0, 0], "fov": 30,
                       "width": 16, "height": 16},
            "render": {"background": [0, 0, 0], "ambient": [0, 0, 0]},
            "lights": [{"kind": "directional", "direction": [0, -1, 0]}],
            "materials": {"floor": {"color": [1, 1, 1], "ka": 0, "kd": 1},
                          "sq": sq_material},
            "objects": [
                {"kind": "plane", "point": [0, 0, 0], "normal": [0, 1, 0],
                 "material": "floor"},
                # a small square above the floor, off to the side of the view's centre
                {"kind": "polygon", "material": "sq",
                 "vertices": [[-20, 1, -20], [20, 1, -20], [20, 1, -0.5], [-20, 1, -0.5]]},
            ]}
        return scanray.render(sc).image
    open_ = floor_value({"color": [1, 0.5, 0], "ka": 0, "kd": 0, "filter": 0.4,
                         "transmit": 0.2})
    # rows near the bottom see the floor beyond the square's edge: fully lit
    assert open_[15, 8] == pytest.approx((1, 1, 1), abs=1e-6)
    # rows near the top look through the square onto its shadow: light * (f C + t) twice
    # over (once on the way down to the floor, once for the camera ray)
    through = np.array([0.4 * 1 + 0.2, 0.4 * 0.5 + 0.2, 0.2])
    assert open_[0, 8] == pytest.approx(through * through, abs=1e-6)
    none = floor_value({"color": [1, 1, 1], "ka": 0, "kd": 0, "transmit": 0.5,
                        "casts_shadow": False})
    assert none[0, 8] == pytest.approx((0.5, 0.5, 0.5), abs=1e-6)  # no shadow, seen at 0.5


def test_fill_lights_and_fade():
    base = {"kind": "point", "position": [0, 0, 3]}
    mat = {"color": [1, 1, 1], "ka": 0, "kd": 0.5, "ks": 1.0, "shininess": 5}
    lit = scanray.render(_quad_scene(mat, background=(0, 0, 0), lights=[base])).image
    fill = scanray.render(_quad_scene(mat, background=(0, 0, 0),
                                      lights=[{**base, "highlights": False}])).image
    assert lit[6, 8, 0] == pytest.approx(fill[6, 8, 0] + 1.0, abs=0.05)  # the highlight
    faded = scanray.render(_quad_scene(mat, background=(0, 0, 0), lights=[
        {**base, "highlights": False, "fade_distance": 1.5, "fade_power": 2}])).image
    # POV-Ray's 2 / (1 + (d / fade_distance)^power) at about d = 3
    assert faded[6, 8, 0] == pytest.approx(fill[6, 8, 0] * 2 / (1 + (3 / 1.5) ** 2), rel=0.02)


def test_raster_agrees_with_the_ray_tracer_on_povray_finishes():
    sc = {
        "camera": {"position": [0, 0, 4], "look_at": [0, 0, 0], "fov": 40, "width": 48,
                   "height": 36},
        "render": {"background": [0, 0, 0]},
        "lights": [{"kind": "point", "position": [3, 3, 5]}],
        "materials": {"s": {"color": [0.9, 0.4, 0.2], "kd": 0.7, "brilliance": 2,
                            "specular": 0.6, "roughness": 0.05, "metallic": 0.5,
                            "transmit": 0.2}},
        "objects": [{"kind": "sphere", "center": [0, 0, 0], "radius": 1, "material": "s"}],
    }
    rt = scanray.render(sc).image
    ra = scanray.render(sc, renderer="raster").image
    inner = rt.max(axis=2) > 0.02
    assert np.abs(rt - ra)[inner].mean() < 0.02
