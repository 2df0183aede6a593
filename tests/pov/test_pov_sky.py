"""``sky_sphere``: its pigments as scanray sky layers (render.sky), and the sky seen by both
pipelines: primary and reflected rays of the ray tracer, the rasteriser's empty pixels.
(POV-Ray's own render of a gradient sky is compared in test_references.py, skygrad.)"""

import math

import numpy as np
import pytest

import scanray
from scanray.cli import main
from scanray.scene import model as m
from scanray.scene.pov import load_pov

#: looking along POV-Ray's +z, 90 degrees wide, a square image of odd side (a centre pixel)
CAM = "camera { location 0 look_at z right x up y angle 90 }\n"
#: the usual sky idiom: y from -1 to 1 onto the map's 0 to 1 (red straight down, blue up)
SKY = ("sky_sphere { pigment { gradient y color_map { [0 rgb <1, 0, 0>] [1 rgb <0, 0, 1>] }"
       " scale 2 translate -1 } }\n")
N = 25


@pytest.fixture
def scene(load_scene_text):
    return lambda text, **kw: load_scene_text(CAM + text, width=N, height=N, **kw)


def _expected(rows: np.ndarray) -> np.ndarray:
    """The sky of SKY at the centres of image rows ``rows`` of the middle column: the ray
    (0, sy, 0.5) has v = (y + 1) / 2 for its unit y."""
    sy = 0.5 - (rows + 0.5) / N
    v = (sy / np.sqrt(sy * sy + 0.25) + 1) / 2
    return np.stack([1 - v, 0 * v, v], -1)


def test_gradient_sky_becomes_a_layer(scene):
    sc = scene(SKY)
    (lay,) = sc.render.sky
    # inverse of scale 2 then translate -1: v = y / 2 + 1 / 2 (z mirrored: no change in y)
    assert lay.gradient == pytest.approx((0.0, 0.5, 0.0)) and lay.offset == pytest.approx(0.5)
    assert lay.colors == ((0.0, 1.0, 0.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 1.0, 0.0, 0.0))
    assert sc.render.background == (0.0, 0.0, 0.0) and not sc.log


def test_sky_transforms_compose_with_the_pigment_s_and_mirror_z(scene):
    # the axis is normalised; the sky_sphere's rotation applies after the pigment's own
    # scale; POV-Ray's +z is scanray's -z
    sc = scene("sky_sphere { pigment { gradient 3*z scale 0.5 } rotate y * 90 }")
    (lay,) = sc.render.sky
    # rotate y 90 turns POV-Ray's +z into +x: v = 2 x
    assert lay.gradient == pytest.approx((2.0, 0.0, 0.0), abs=1e-12)
    assert lay.colors[0][:4] == (0.0, 0.0, 0.0, 0.0)  # no map: POV-Ray's black to white
    assert lay.colors[-1][:4] == (1.0, 1.0, 1.0, 1.0)
    (lay,) = scene("sky_sphere { pigment { gradient z } }").render.sky
    assert lay.gradient == pytest.approx((0.0, 0.0, -1.0))


def test_solid_skies_stay_a_plain_background(scene):
    sc = scene("background { rgb 0.5 } sky_sphere { pigment { rgb <0.1, 0.2, 0.3> } }")
    assert sc.render.sky == [] and sc.render.background == (0.1, 0.2, 0.3)
    # a clear layer over the background, and a filtering one: folded into one colour
    sc = scene("background { rgb <0, 0.5, 1> } sky_sphere { pigment { rgbf <1, 0.5, 0, 0.5> }"
               " pigment { rgbt 1 } }")
    assert sc.render.sky == []
    assert sc.render.background == pytest.approx((0.5, 0.375, 0.0))


def test_unread_patterns_are_left_out_with_a_warning(scene):
    sc = scene("sky_sphere { pigment { gradient y color_map { [0 rgb 0] [1 rgb 1] } }"
               " pigment { bozo color_map { [0 rgbt 1] [1 rgb 1] } } emission 2 }")
    assert len(sc.render.sky) == 1 and sc.render.sky[0].gradient == (0.0, 1.0, 0.0)
    assert any("sky_sphere pigment bozo (the layer is left out)" in ln for ln in sc.log)
    assert any("sky_sphere emission" in ln for ln in sc.log)
    # on an object a gradient pigment is still not read: it keeps its colour, with a warning
    sc = scene("sphere { z * 5, 1 pigment { gradient y color_map { [0 rgb 0] [1 rgb 1] } } }")
    assert any("pigment gradient" in ln for ln in sc.log)


def test_declared_sky_and_colour_map(scene):
    sc = scene("#declare CM = color_map { [0 rgb <1, 0, 0>] [1 rgb <0, 0, 1>] }"
               "#declare P = pigment { gradient y color_map { CM } scale 2 translate -1 }"
               "#declare S = sky_sphere { pigment { P } }"
               "sky_sphere { S }")
    assert sc.render.sky == scene(SKY).render.sky


@pytest.mark.parametrize("renderer", ["raytrace", "raster"])
def test_top_and_bottom_rows_see_the_gradient(scene, renderer):
    img = scanray.render(scene(SKY), width=N, height=N, renderer=renderer).image
    rows = np.arange(N)
    np.testing.assert_allclose(img[:, N // 2], _expected(rows), atol=2e-6)
    assert img[0, N // 2, 2] > 0.8 and img[-1, N // 2, 0] > 0.8  # blue above, red below


def test_mirrors_show_the_sky_behind_the_camera(scene):
    # a mirror ball straight ahead: its centre pixel reflects the horizontal ray back,
    # where v = 1/2; the rasteriser (local model only) draws no reflections
    sc = scene(SKY + "sphere { z * 4, 1 finish { ambient 0 diffuse 0 reflection 1 } }")
    img = scanray.render(sc, width=N, height=N).image
    np.testing.assert_allclose(img[N // 2, N // 2], (0.5, 0.0, 0.5), atol=1e-6)


def test_raster_and_ray_tracer_agree_on_the_background(scene):
    sc = scene(SKY + "sky_sphere { pigment { gradient x color_map { [0 rgbt 1] [1 rgbf "
               "<1, 1, 0, 0.5>] } rotate z * 30 } }"
               "sphere { <0.5, 0.3, 4>, 1.2 pigment { rgb 1 } } light_source { -z * 5 rgb 1 }")
    assert len(sc.render.sky) == 1  # a second sky_sphere replaces the first
    rt = scanray.render(sc, width=N, height=N, aov="id")
    ra = scanray.render(sc, width=N, height=N, renderer="raster")
    empty = (rt.aovs["id"] < 0) & (ra.aovs["id"] < 0)
    assert 0.3 * N * N < empty.sum() < 0.95 * N * N
    np.testing.assert_allclose(ra.image[empty], rt.image[empty], atol=2e-6)
    assert np.ptp(rt.image[empty], axis=0).max() > 0.3  # a sky, not one colour


def test_sky_round_trips_through_convert(tmp_path):
    p = tmp_path / "s.pov"
    p.write_text(CAM + SKY.replace("} }\n", "} pigment { gradient x color_map { [0 rgbt 1] "
                                   "[1 rgbft <1, 1, 0, 0.2, 0.3>] } } rotate y * 20 }\n", 1)
                 + "sphere { z * 4, 1 finish { reflection 0.5 } }")
    out = tmp_path / "s.toml"
    assert main(["convert", str(p), "-o", str(out)]) == 0
    assert "[[render.sky]]" in out.read_text()
    a, b = load_pov(p, warn=None), scanray.load_scene(out)
    assert len(a.render.sky) == 2 and b.render.sky == a.render.sky
    ia = scanray.render(a, width=9, height=9).image
    assert np.array_equal(ia, scanray.render(b, width=9, height=9).image)


@pytest.mark.filterwarnings("ignore:.*the scene has no objects")
def test_sky_in_scanray_s_own_format():
    d = {"render": {"background": [0, 0, 0], "sky": {
        "gradient": [0, 0.5, 0], "offset": 0.5, "colors": [[0, 1, 0, 0], [1, 0, 0, 1]]}},
        "camera": {"position": [0, 0, 0], "look_at": [0, 0, 1], "fov": 90, "width": N,
                   "height": N}, "objects": []}
    sc = scanray.load_scene(d)
    assert sc.render.sky == [m.SkyLayer(gradient=(0.0, 0.5, 0.0), offset=0.5,
                                        colors=((0.0, 1.0, 0.0, 0.0, 0.0, 0.0),
                                                (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)))]
    img = scanray.render(sc).image
    # scanray's camera: +x on the left, y up: the middle column is the same
    np.testing.assert_allclose(img[:, N // 2], _expected(np.arange(N)), atol=2e-6)
    assert math.isclose(img[0, 0].sum(), img[0, -1].sum(), rel_tol=1e-6)
