"""Scene files: the issue's TOML loads as written; every kind of bad input is one clear
error naming the file and the field."""

import json
import math

import pytest

from scanray import SceneError, load_scene
from scanray.scene import model as m
from scanray.scene.builtin import DEFAULT_SCENE
from scanray.scene.load import scene_from_dict

WHITTED_TOML = """
[camera]
position = [0.0, 1.2, -6.0]
look_at  = [0.0, 1.0, 0.0]
up       = [0.0, 1.0, 0.0]
fov      = 45.0                 # vertical field of view, degrees
width    = 640
height   = 480

[render]
max_depth  = 5
background = [0.35, 0.6, 1.0]
ambient    = [1.0, 1.0, 1.0]    # Ia

[[lights]]
kind     = "point"              # also "directional" (with direction = [...])
position = [-4.0, 8.0, -6.0]
color    = [1.0, 1.0, 1.0]      # Il

[materials.floor]
pattern = "checker"
color   = [1.0, 0.1, 0.1]
color2  = [1.0, 1.0, 0.1]
scale   = 1.0                   # checker square size
ka = 0.1
kd = 0.8

[materials.mirror]
color = [0.9, 0.9, 0.9]
ka = 0.0
kd = 0.1
ks = 0.8
shininess = 100
kr = 0.8

[materials.glass]
color = [1.0, 1.0, 1.0]
kd = 0.0
ks = 0.8
shininess = 200
kr = 0.1
kt = 0.9
ior = 1.5

[[objects]]
kind = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
material = "floor"

[[objects]]
kind = "sphere"
center = [0.8, 1.0, 1.5]
radius = 1.0
material = "mirror"

[[objects]]
kind = "sphere"
center = [-0.7, 0.8, -0.5]
radius = 0.8
material = "glass"
"""


def test_issue_toml_loads_as_written(tmp_path):
    p = tmp_path / "scene.toml"
    p.write_text(WHITTED_TOML)
    sc = load_scene(p)
    assert sc.camera.width == 640 and sc.camera.fov == 45.0
    assert [o.kind for o in sc.objects] == ["plane", "sphere", "sphere"]
    glass = sc.materials["glass"]
    assert (glass.kt, glass.ior, glass.ka) == (0.9, 1.5, 0.1)  # ka from the defaults
    assert sc.lights[0].position == (-4.0, 8.0, -6.0)


def test_json_and_dict_same_schema(tmp_path):
    p = tmp_path / "scene.json"
    p.write_text(json.dumps(DEFAULT_SCENE))
    a = load_scene(p)
    b = load_scene(DEFAULT_SCENE)
    assert a.camera == b.camera and a.materials == b.materials and len(a.objects) == 3


def test_material_defaults():
    mt = m.Material()
    assert (mt.ka, mt.kd, mt.ks, mt.shininess, mt.kr, mt.kt, mt.ior) == (0.1, 0.9, 0, 32, 0, 0, 1)


def test_default_scene_without_argument():
    sc = load_scene()
    assert len(sc.objects) == 3 and sc.camera.height == 480


def bad(d, match, tmp_path=None):
    with pytest.raises(SceneError, match=match) as e:
        scene_from_dict(d, source="scene.toml")
    assert str(e.value).startswith("scene.toml: ")
    assert "\n" not in str(e.value)


SPHERE = {"kind": "sphere", "center": [0, 0, 0], "radius": 1.0}


@pytest.mark.parametrize("d,match", [
    ({"objects": [SPHERE, SPHERE, {**SPHERE, "radius": -1}]},
     r"objects\[2\]\.radius: must be > 0, got -1"),
    ({"objects": [{**SPHERE, "radius": 1.0, "radiu": 2}]}, r"objects\[0\]\.radiu: unknown key"),
    ({"camera": {"fovv": 30}}, r"camera\.fovv: unknown key"),
    ({"cameras": {}}, r"cameras: unknown key"),
    ({"objects": [{**SPHERE, "material": "gold"}]}, r"objects\[0\]\.material: unknown material"),
    ({"objects": [{"kind": "polygon", "vertices": [[0, 0, 0], [1, 0, 0], [1, 1, 0],
                                                    [0, 1, 0.5]]}]}, r"not planar"),
    ({"objects": [{"kind": "polygon", "vertices": [[0, 0, 0], [1, 1, 1], [2, 2, 2]]}]},
     r"degenerate polygon"),
    ({"objects": [{**SPHERE, "center": [0, math.nan, 0]}]}, r"center\[1\]: must be finite"),
    ({"objects": [{**SPHERE, "center": [0, math.inf, 0]}]}, r"must be finite"),
    ({"objects": [{"kind": "plane", "normal": [0, 0, 0]}]}, r"normal: must not be the zero"),
    ({"camera": {"up": [0, 0, 0]}}, r"camera\.up: must not be the zero"),
    ({"camera": {"position": [0, 0, 0], "look_at": [0, 0, 0]}}, r"look_at: must differ"),
    ({"camera": {"position": [0, 0, 0], "look_at": [0, 5, 0]}}, r"camera\.up: must not be par"),
    ({"camera": {"width": 100000, "height": 100000}}, r"width: must be <= 65536"),
    ({"camera": {"width": 60000, "height": 60000}}, r"exceeds the limit"),
    ({"camera": {"width": 10.5}}, r"expected an integer"),
    ({"camera": {"width": True}}, r"expected an integer"),
    ({"camera": {"fov": 180}}, r"fov: must be <= 179"),
    ({"render": {"max_depth": -1}}, r"max_depth: must be >= 0"),
    ({"lights": [{"kind": "area", "position": [0, 1, 0]}]}, r"lights\[0\]\.kind: expected one"),
    ({"render": {"sky": 3}}, r"render\.sky: expected a table or a list of tables"),
    ({"render": {"sky": {"gradient": [0, 1, 0]}}}, r"render\.sky\.colors: missing"),
    ({"render": {"sky": {"colours": []}}}, r"render\.sky\.colours: unknown key"),
    ({"render": {"sky": {"colors": []}}}, r"render\.sky\.colors: expected a non-empty"),
    ({"render": {"sky": {"colors": [[0, 1, 1]]}}},
     r"render\.sky\.colors\[0\]: expected \[value, r, g, b\]"),
    ({"render": {"sky": [{"colors": [[0, 1, 1, 1]]},
                         {"colors": [[0.5, 1, 1, 1], [0.2, 0, 0, 0]]}]}},
     r"render\.sky\[1\]\.colors\[1\]\[0\]: values must be ascending"),
    ({"render": {"sky": {"colors": [[0, 1, -1, 1]]}}},
     r"render\.sky\.colors\[0\]\[2\]: must be >= 0"),
    ({"render": {"sky": {"gradient": [0, 1], "colors": [[0, 1, 1, 1]]}}},
     r"render\.sky\.gradient: expected a list of 3"),
    ({"lights": [{"kind": "directional", "direction": [0, 0, 0]}]}, r"must not be the zero"),
    ({"lights": [{"kind": "point"}]}, r"lights\[0\]\.position: missing"),
    ({"materials": {"x": {"kd": "lots"}}}, r"materials\.x\.kd: expected a number"),
    ({"materials": {"x": {"ior": 0}}}, r"materials\.x\.ior: must be > 0"),
    ({"objects": [{"kind": "box", "min": [0, 0, 0], "max": [1, 0, 1]}]}, r"must exceed min"),
    ({"objects": [{"kind": "torus"}]}, r"objects\[0\]\.kind: expected one of"),
    ({"objects": [{"kind": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                   "faces": [[0, 1, 3]]}]}, r"faces\[0\]: index 3 out of range"),
    ({"objects": [{"kind": "mesh", "file": "missing.obj"}]}, r"missing\.obj"),
    ({"objects": [{**SPHERE, "transform": {"scale": [1, 2, 1]}}]}, r"uniform scale"),
    ({"objects": [{**SPHERE, "transform": {"scale": 0}}]}, r"must not be zero"),
])
def test_bad_input(d, match):
    bad(d, match)


def test_unreadable_files(tmp_path):
    with pytest.raises(SceneError, match="no such file"):
        load_scene(tmp_path / "nope.toml")
    p = tmp_path / "broken.toml"
    p.write_text("[camera\nwidth = 3")
    with pytest.raises(SceneError, match=r"broken\.toml: invalid TOML"):
        load_scene(p)
    p = tmp_path / "broken.json"
    p.write_text("{\"camera\": ")
    with pytest.raises(SceneError, match=r"broken\.json: invalid JSON at line 1"):
        load_scene(p)
    p = tmp_path / "scene.yaml"
    p.write_text("camera: {}")
    with pytest.raises(SceneError, match="unknown scene format"):
        load_scene(p)


def test_transform_order_scale_rotate_translate():
    t = m.Transform(scale=(2.0, 1.0, 1.0), rotate=(0.0, 0.0, 90.0), translate=(0.0, 0.0, 5.0))
    p = t.matrix() @ [1.0, 0.0, 0.0, 1.0]
    # scale x by 2 -> (2,0,0); rotate 90 about z -> (0,2,0); translate -> (0,2,5)
    assert p[:3] == pytest.approx([0.0, 2.0, 5.0])
