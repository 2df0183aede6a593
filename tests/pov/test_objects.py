"""Objects, modifiers and the mapping to scanray's scene (POV-Ray's left-handed space is
mirrored in z: a POV-Ray point (x, y, z) is scanray's (x, y, -z))."""

import math

import numpy as np
import pytest

from scanray.scene import model as m
from scanray.scene.pov import load_pov

CAM = "camera { location <0, 0, -10> look_at <0, 0, 0> }\n"


@pytest.fixture
def scene(load_scene_text):
    return lambda text, **kw: load_scene_text(CAM + text, **kw)


def test_sphere_with_transforms(scene):
    sc = scene("sphere { <1, 0, 0>, 0.5 scale 2 rotate <0, 0, 90> translate <0, 0, 3> }")
    (s,) = sc.objects
    assert isinstance(s, m.Sphere) and s.radius == pytest.approx(1.0)
    # scale: (2, 0, 0); rotate 90 about z: (0, 2, 0); translate z 3; mirror z
    assert s.center == pytest.approx((0.0, 2.0, -3.0), abs=1e-12)


def test_nonuniform_sphere_becomes_an_ellipsoid_mesh(scene):
    (o,) = scene("sphere { 0, 1 scale <2, 1, 1> }").objects
    assert isinstance(o, m.Mesh) and o.closed
    assert o.vertices[:, 0].max() == pytest.approx(2.0) and o.vertices[:, 1].max() <= 1.0


def test_box_plane_polygon(scene):
    sc = scene("box { <1, 1, 1>, <-1, 0, 2> } box { 0, 1 rotate y * 45 } plane { y, -1 } "
               "polygon { 5, <0, 0>, <1, 0>, <1, 1>, <0, 1>, <0, 0> }")
    b, rb, pl, pg = sc.objects
    assert isinstance(b, m.Box) and b.min == (-1.0, 0.0, -2.0) and b.max == (1.0, 1.0, -1.0)
    assert isinstance(rb, m.Mesh) and len(rb.faces) == 12  # a rotated box: triangles
    assert isinstance(pl, m.Plane) and pl.point == pytest.approx((0, -1, 0))
    assert pl.normal == pytest.approx((0, 1, 0))
    assert isinstance(pg, m.Polygon) and len(pg.vertices) == 5


def test_polygon_with_a_hole_renders_by_the_even_odd_rule(scene):
    import scanray

    # an outer square and an inner one in one point list (POV-Ray's polygon.pov form)
    sc = scene("background { rgb 0 } light_source { <0, 0, -10> rgb 1 }"
               "polygon { 10, <-3, -3>, <3, -3>, <3, 3>, <-3, 3>, <-3, -3>,"
               "<-1, -1>, <1, -1>, <1, 1>, <-1, 1>, <-1, -1> pigment { rgb 1 } }",
               width=48, height=36)
    img = scanray.render(sc, width=48, height=36).image
    assert img[18, 24].max() == 0.0  # the hole shows the black background
    assert img[18, 16].min() > 0.1  # the ring (x about -2) is lit


def test_mesh_and_mesh2(scene):
    sc = scene("""
    mesh { triangle { <0, 0, 0>, <1, 0, 0>, <0, 1, 0> }
           smooth_triangle { <0, 0, 0>, <0, 0, -1>, <1, 0, 0>, <0, 0, -1>, <1, 1, 0>, <0, 0, -1> }
           inside_vector y }
    mesh2 { vertex_vectors { 4, <0, 0, 0>, <1, 0, 0>, <1, 1, 0>, <0, 1, 0> }
            face_indices { 2, <0, 1, 2>, <0, 2, 3> } translate x }
    """)
    a, b = sc.objects
    assert isinstance(a, m.Mesh) and len(a.faces) == 2 and a.smooth
    assert a.normals[3:] == pytest.approx(np.tile([0, 0, 1.0], (3, 1)))  # -z mirrored
    assert isinstance(b, m.Mesh) and len(b.faces) == 2 and b.vertices[0, 0] == 1.0


def test_union_textures_inner_wins_and_object_copies(scene):
    sc = scene("""
    #declare U = union { sphere { 0, 1 pigment { rgb <0, 1, 0> } } sphere { x * 3, 1 }
                         pigment { rgb <1, 0, 0> } }
    object { U translate y }
    object { U }
    """)
    mats = [sc.materials[o.material].color for o in sc.objects]
    assert mats == [(0.0, 1.0, 0.0), (1.0, 0.0, 0.0)] * 2
    assert sc.objects[0].center[1] == 1.0 and sc.objects[2].center[1] == 0.0  # U unchanged


def test_default_texture_and_finish(scene):
    sc = scene("#default { finish { ambient 0.3 } } sphere { 0, 1 }"
               "sphere { 0, 1 pigment { rgb 1 } finish { phong 1 phong_size 20 } }")
    a, b = (sc.materials[o.material] for o in sc.objects)
    assert a.color == (0.0, 0.0, 0.0) and a.ka == 0.3 and a.kd == 0.6  # POV-Ray's default
    assert b.ks == 1.0 and b.shininess == 20.0 and b.ka == 0.3


def test_finish_interior_and_colours_map_to_the_material(scene):
    sc = scene("""
    #declare F = finish { specular 0.7 roughness 0.02 brilliance 2 metallic reflection 0.3 }
    sphere { 0, 1 pigment { rgbft <1, 0.5, 0, 0.25, 0.5> } finish { F ambient 0 diffuse 0.8 }
             interior { ior 1.5 fade_distance 2 fade_power 1 } no_shadow }
    """)
    mt = sc.materials[sc.objects[0].material]
    assert (mt.filter, mt.transmit, mt.specular, mt.roughness, mt.brilliance) == \
        (0.25, 0.5, 0.7, 0.02, 2.0)
    assert (mt.metallic, mt.kr, mt.ka, mt.kd, mt.ior) == (1.0, 0.3, 0.0, 0.8, 1.5)
    assert (mt.fade_distance, mt.fade_power, mt.casts_shadow) == (2.0, 1.0, False)


def test_checker_with_its_own_transform(scene):
    sc = scene("plane { y, 0 pigment { checker rgb 1, rgb 0 scale 2 translate x } }")
    mt = sc.materials[sc.objects[0].material]
    assert mt.pattern == "checker" and mt.color == (1, 1, 1) and mt.color2 == (0, 0, 0)
    pm = np.reshape(mt.pattern_matrix, (3, 4))
    # a scanray world point (x, y, z) is POV-Ray's (x, y, -z), then (p - x) / 2
    assert pm @ [3.0, 0.0, 4.0, 1.0] == pytest.approx([1.0, 0.0, -2.0])


def test_camera_mapping():
    from scanray.scene.pov.objects import angle_to_fov

    # POV-Ray's angle is horizontal: right 4/3, up 1, angle 90 -> vertical 2 atan(3/4)
    assert angle_to_fov(4 / 3, 1.0, 90.0) == pytest.approx(math.degrees(2 * math.atan(0.75)))


def test_camera_look_at_angle_and_orthographic(tmp_path):
    p = tmp_path / "c.pov"
    p.write_text("camera { location <0, 2, -5> look_at <0, 2, 0> "
                 "right x * image_width / image_height angle 60 }")
    c = load_pov(p, width=64, height=48).camera
    assert c.position == (0.0, 2.0, 5.0) and c.look_at[2] < 5.0 and c.look_at[1] == 2.0
    assert c.fov == pytest.approx(math.degrees(2 * math.atan(math.tan(math.radians(30)) * 0.75)))
    assert (c.width, c.height) == (64, 48)
    p.write_text("camera { orthographic location <0, 0, -100> right 80 * 4/3 * x up 80 * y "
                 "look_at 0 }")
    c = load_pov(p).camera
    assert c.projection == "orthographic" and c.view_height == pytest.approx(80.0)


def _camera(tmp_path, text, w=160, h=120):
    p = tmp_path / "c.pov"
    p.write_text(text)
    log = []
    return load_pov(p, warn=log.append, width=w, height=h).camera, log


def test_orthographic_camera_is_sized_as_povray_does(tmp_path):
    # given an angle (or neither up nor right), POV-Ray sizes an orthographic view to
    # the distance to look_at: up = 2 d tan(angle / 2) |up| / |right|
    d = math.sqrt(50 ** 2 + 40 ** 2 + 30 ** 2)
    c, log = _camera(tmp_path, "camera { orthographic location <50, 50, 30> "
                     "right x * 4/3 look_at <0, 10, 0> angle 35 }")
    assert not log and c.projection == "orthographic"
    assert c.view_height == pytest.approx(2 * d * math.tan(math.radians(17.5)) * 0.75)
    # neither up nor right: the default 1.33 x 1 scaled by distance / |direction|
    c, log = _camera(tmp_path, "camera { orthographic location <0, 0, -7> look_at 0 }")
    assert c.view_height == pytest.approx(7.0)


def test_camera_povray_would_stretch_shear_or_mirror_warns(tmp_path):
    cases = {
        "right x up y": "aspect",                          # square right/up, 4:3 picture
        "right x * 4/3 scale <4/3, 1, 1>": "aspect",        # stretched by a transform
        "right -x * 4/3": "handedness",                     # a mirrored picture
        "right x * 4/3 matrix <1, 0, 0, 0, 1, -0.4, 0, 0, 1, 0, 0, 0>": "perpendicular",
    }
    for mods, word in cases.items():
        _, log = _camera(tmp_path, f"camera {{ location <0, 1, -5> look_at 0 {mods} }}")
        assert any("unsupported" in n and word in n for n in log), (mods, log)
    # a uniform scale and a rotation keep the picture
    c, log = _camera(tmp_path, "camera { location <0, 0, -5> look_at 0 right x * 4/3 "
                     "angle 60 scale 2 rotate y * 30 }")
    assert not log
    assert c.fov == pytest.approx(math.degrees(2 * math.atan(math.tan(math.radians(30)) * 0.75)))


def test_lights(scene):
    sc = scene("light_source { <1, 2, 3> rgb <1, 0.5, 0.25> shadowless fade_distance 4 "
               "fade_power 2 } light_source { <0, 10, 0> rgb 1 parallel point_at <0, 0, 1> }")
    a, b = sc.lights
    assert a.position == (1.0, 2.0, -3.0) and a.color == (1.0, 0.5, 0.25)
    assert (a.shadows, a.highlights, a.fade_distance, a.fade_power) == (False, False, 4.0, 2.0)
    assert b.kind == "directional"
    assert np.asarray(b.direction) / np.linalg.norm(b.direction) == \
        pytest.approx(np.array([0, -10, -1]) / math.sqrt(101))


def test_settings(scene):
    sc = scene("global_settings { ambient_light rgb 0.5 max_trace_level 9 adc_bailout 0.01 }"
               "background { color rgb <0.1, 0.2, 0.3> }")
    assert sc.render.ambient == (0.5, 0.5, 0.5) and sc.render.max_depth == 9
    assert sc.render.weight_cutoff == 0.01 and sc.render.background == (0.1, 0.2, 0.3)
    # hf_gray_16's on/off may be left out (POV-Ray's crater_dat.pov)
    sc = scene("global_settings { hf_gray_16 } "
               "global_settings { hf_gray_16 off max_trace_level 3 }")
    assert sc.render.max_depth == 3


def test_cylinder_cone_disc(scene):
    sc = scene("cylinder { 0, y, 0.5 open } cone { 0, 1, y, 0 } disc { 0, y, 2, 1 }")
    assert len(sc.objects) == 3
    kinds = [o.kind for o in sc.objects]
    if not hasattr(m, "Cylinder"):  # this build has no round primitives: fine meshes
        assert kinds == ["mesh"] * 3
    else:
        assert kinds == ["cylinder", "cone", "disc"]
        assert sc.objects[0].open and sc.objects[2].hole_radius == 1.0


def test_round_shapes_stay_primitives_while_their_sections_stay_circles(scene):
    sc = scene("cylinder { 0, y, 0.5 scale <1, 3, 1> rotate x * 90 }"
               "cone { 0, 1, y, 0.5 scale 2 } disc { 0, z, 1 scale <2, 2, 5> }", strict=True)
    cyl, cone, disc = sc.objects
    if not hasattr(m, "Cylinder"):
        pytest.skip("this build has no round primitives")
    # stretched along its axis only: a longer cylinder of the same radius
    assert isinstance(cyl, m.Cylinder) and cyl.radius == pytest.approx(0.5)
    assert np.subtract(cyl.cap, cyl.base) == pytest.approx((0, 0, -3), abs=1e-12)
    assert isinstance(cone, m.Cone) and cone.cap_radius == pytest.approx(1.0)
    assert isinstance(disc, m.Disc) and disc.radius == pytest.approx(2.0) and not sc.log


def test_elliptic_cylinders_and_cones_become_capped_smooth_meshes(scene):
    sc = scene("cylinder { 0, y, 1 scale <2, 1, 1> } cylinder { 0, y, 1 open scale <1, 1, 3> }"
               "cone { 0, 1, y, 0 matrix <1, 0, 0, 0.5, 1, 0, 0, 0, 1, 0, 0, 0> }", strict=True)
    capped, open_, cone = sc.objects
    assert all(isinstance(o, m.Mesh) and o.smooth for o in sc.objects)
    assert capped.closed and not open_.closed and cone.closed
    assert capped.vertices[:, 0].max() == pytest.approx(2.0)
    assert open_.vertices[:, 2].min() == pytest.approx(-3.0)  # POV-Ray's +z is scanray's -z
    # one line per kind, however many there are, and never an error under --strict
    notes = [ln for ln in sc.log if "approximated" in ln]
    assert len(notes) == 2 and "cylinder made elliptic" in notes[0] and "48 segments" in notes[0]


@pytest.mark.parametrize("renderer", ["raytrace", "raster"])
def test_elliptic_cylinder_silhouette_is_the_analytic_ellipse(tmp_path, renderer):
    import scanray

    # seen along its axis from z = -10, the capped cylinder's outline is its near cap at
    # z = -1: the ellipse of semi-axes 1.6 and 0.9 turned 30 degrees, 9 units away
    n, a, b, turn = 96, 1.6, 0.9, math.radians(30)
    p = tmp_path / "e.pov"
    p.write_text("camera { location <0, 0, -10> look_at 0 angle 30 right x up y }"
                 "cylinder { <0, 0, -1>, <0, 0, 1>, 1 scale <1.6, 0.9, 1> rotate z * 30 "
                 "pigment { rgb 1 } }")
    sc = load_pov(p, warn=None, width=n, height=n)
    res = scanray.render(sc, width=n, height=n, renderer=renderer, aov="id")
    covered = res.aovs["id"] >= 0
    half = 9 * math.tan(math.radians(15))  # half the view's width at the cap
    px = 2 * half / n
    c = (np.arange(n) + 0.5) * px - half
    x, y = np.meshgrid(c, -c)
    u = x * math.cos(turn) + y * math.sin(turn)
    v = -x * math.sin(turn) + y * math.cos(turn)
    f = np.sqrt((u / a) ** 2 + (v / b) ** 2)
    # a pixel centre |f - 1| b from the outline (a lower bound of its distance, the
    # ellipse being convex) more than a pixel away must be on the right side of it
    sure = np.abs(f - 1) * b > px
    assert np.array_equal(covered[sure], (f < 1)[sure])
    assert covered.sum() == pytest.approx(math.pi * a * b / px ** 2, rel=0.02)


def test_pre_37_scene_keeps_povray_legacy_shading(tmp_path):
    # #version 3.6 without assumed_gamma: POV-Ray writes the shading unencoded
    p = tmp_path / "v.pov"
    p.write_text("#version 3.6;\n" + CAM + "sphere { 0, 1 }")
    log = []
    load_pov(p, warn=log.append)
    assert any("unsupported" in n and "assumed_gamma" in n for n in log)
    # with it, a filtering pigment's ambient and diffuse are weighed by 3.6's
    # 1 - (filter max(r, g, b) + transmit) = 0.8 where 3.7 has 1 - 0.4 = 0.6
    body = (CAM + "sphere { 0, 1 pigment { rgbf <0.5, 0.2, 0.1, 0.4> } "
            "finish { ambient 0.3 diffuse 0.6 } }")
    for version, ratio in (("3.6", 0.8 / 0.6), ("3.7", 1.0)):
        p.write_text(f"#version {version};\nglobal_settings {{ assumed_gamma 1 }}\n" + body)
        log = []
        mat = next(v for k, v in load_pov(p, warn=log.append).materials.items()
                   if k != "default")
        assert not log
        assert (mat.ka, mat.kd) == pytest.approx((0.3 * ratio, 0.6 * ratio))


def test_texture_and_pigment_patterns_of_textures_warn(scene):
    # POV-Ray's balcony scene: checker of two textures (a comma between them), a
    # gradient's texture_map with a warp, a checker of pigments: read past, with warnings
    sc = scene("""
    #declare T1 = texture { pigment { rgb 1 } }
    box { 0, 1 texture { checker texture { T1 }, texture { pigment { rgb 0 } } scale 2 } }
    box { 0, 1 texture { gradient x texture_map { [0 T1] [1 T1] } warp { repeat x } } }
    sphere { 0, 1 pigment { checker pigment { rgb 1 } pigment { rgb x } scale 0.5 } }
    """)
    assert len(sc.objects) == 3
    for word in ("texture checker", "texture gradient", "texture warp",
                 "pigment checker of pigments"):
        assert any(f"'{word}'" in n for n in sc.log), word


def test_other_camera_types_warn_and_keep_reading(tmp_path):
    for cam in ("mesh_camera { 1 0 mesh { triangle { 0, x, y } } }", "panoramic angle 360",
                "cylinder 1 angle 200"):
        _, log = _camera(tmp_path, f"camera {{ {cam} location <0, 0, -5> "
                         "right x * 4/3 look_at 0 }")
        assert any(f"'camera {cam.split()[0]}'" in n for n in log), (cam, log)
