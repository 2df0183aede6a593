"""The benchmark scenes: the spheres-N generator is seeded and valid, and the POV-Ray twin
writer converts the camera (vertical fov -> horizontal angle, x mirrored) and the
materials as benchmarks/scenes/povwriter.py documents. POV-Ray itself is never run here."""

from __future__ import annotations

import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCH))

from scenes import povwriter  # noqa: E402
from scenes.spheres import HALF, HEIGHT, radius, spheres_scene  # noqa: E402

# off the path again: benchmarks/distributed.py would otherwise shadow dask's `distributed`
sys.path.remove(str(BENCH))

from scanray.scene import layout as L  # noqa: E402
from scanray.scene.load import scene_from_dict  # noqa: E402
from scanray.scene.model import Camera  # noqa: E402
from scanray.scene.pack import pack  # noqa: E402


def test_spheres_scene_is_seeded():
    assert spheres_scene(100) == spheres_scene(100)
    a, b = spheres_scene(10), spheres_scene(100)
    assert a["objects"][1]["center"] != b["objects"][1]["center"]


@pytest.mark.parametrize("n", [1, 10, 1000])
def test_spheres_scene_is_valid_and_in_its_box(n):
    d = spheres_scene(n)
    sc = scene_from_dict(d, source=f"spheres-{n}")
    packed = pack(sc)
    S = packed.arrays
    sph = S[L.S_SPH]
    assert len(sph) == n and len(S[L.S_PLN]) == 1
    r = radius(n)
    np.testing.assert_allclose(sph[:, 3], r, rtol=1e-5)
    assert np.all(np.abs(sph[:, [0, 2]]) <= HALF + 1e-9)
    # every sphere rests above the floor plane y = 0
    assert np.all(sph[:, 1] - sph[:, 3] >= -1e-6)
    assert np.all(sph[:, 1] <= r + HEIGHT + 1e-6)


def test_spheres_committed_files_match_the_generator():
    import json

    d = json.loads((BENCH / "scenes" / "spheres-10.json").read_text())
    assert d == spheres_scene(10)


def test_spheres_radius_keeps_coverage():
    # N r^2 constant: the projected area of all spheres does not depend on N
    assert 10 * radius(10) ** 2 == pytest.approx(100_000 * radius(100_000) ** 2)


@pytest.mark.parametrize("fov,w,h", [(45.0, 640, 480), (45.0, 1920, 1080), (90.0, 100, 100),
                                     (30.0, 480, 640)])
def test_horizontal_angle(fov, w, h):
    ang = povwriter.horizontal_angle(fov, w, h)
    # tan(horizontal / 2) = tan(vertical / 2) * aspect
    assert math.tan(math.radians(ang) / 2) == pytest.approx(math.tan(math.radians(fov) / 2)
                                                            * w / h)
    if w == h:
        assert ang == pytest.approx(fov)


def test_camera_block_mirrors_x_and_keeps_fov():
    cam = Camera(position=(1.5, 2.0, -6.0), look_at=(-0.5, 1.0, 0.0), up=(0.0, 1.0, 0.0),
                 fov=45.0, width=640, height=480)
    text = povwriter.camera_block(cam)
    assert "location <-1.5,2,-6>" in text
    assert "look_at <0.5,1,0>" in text
    assert "#declare SR_FOV = 45;" in text
    assert "right x*SR_ASPECT" in text and "up y" in text
    # the angle expression is the same formula as horizontal_angle
    assert "angle degrees(2 * atan(tan(radians(SR_FOV / 2)) * SR_ASPECT))" in text


def _material_rows(d):
    sc = scene_from_dict(d)
    S = pack(sc).arrays
    return {n: S[L.S_MAT][i] for i, n in enumerate(sc.materials)}


def test_material_block_maps_the_whitted_terms():
    rows = _material_rows({"materials": {
        "glass": {"color": [1, 1, 1], "ka": 0.1, "kd": 0.0, "ks": 0.8, "shininess": 200,
                  "kr": 0.1, "kt": 0.9, "ior": 1.5},
        "floor": {"pattern": "checker", "color": [1, 0.1, 0.1], "color2": [1, 1, 0.1],
                  "scale": 2.0, "ka": 0.1, "kd": 0.8}}})
    g = povwriter.material_block("G", rows["glass"])
    assert "rgbf <1,1,1,0.9>" in g
    assert "interior { ior 1.5 }" in g
    assert "phong 0.8 phong_size 200" in g and "reflection { 0.1 }" in g
    # ambient and diffuse divided by POV-Ray's 1 - filter * max(C) = 0.1
    amb = float(re.search(r"ambient ([\d.e-]+)", g).group(1))
    assert amb == pytest.approx(1.0)
    f = povwriter.material_block("F", rows["floor"])
    # colours swapped (mirroring x flips the checker's parity), scale kept
    assert "checker color rgb <1,1,0.1> color rgb <1,0.1,0.1> scale 2" in f
    assert "ambient 0.1 diffuse 0.8" in f and "phong" not in f


def test_twin_mirrors_geometry(tmp_path):
    d = {"camera": {"position": [0, 1, -5], "look_at": [0, 1, 0]},
         "render": {"max_depth": 4},
         "lights": [{"position": [3, 5, -2]}],
         "objects": [{"kind": "sphere", "center": [1.0, 2.0, 3.0], "radius": 0.5},
                     {"kind": "plane", "point": [0, -1, 0], "normal": [1, 1, 0]},
                     {"kind": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                      "faces": [[0, 1, 2]]}]}
    sc = scene_from_dict(d)
    out = tmp_path / "t.pov"
    inc = tmp_path / "t-mesh.inc"
    povwriter.write_twin(sc, pack(sc), out, inc)
    text = out.read_text()
    assert "max_trace_level 5" in text  # POV-Ray counts the camera ray as level 1
    assert "sphere { <-1,2,3>, 0.5" in text
    assert "light_source { <-3,5,-2>" in text
    # plane: normal mirrored, offset n.p unchanged: n = (-1, 1, 0)/sqrt 2, p = (0, -1, 0)
    m = re.search(r"plane \{ <([^>]*)>, ([-\d.e]+)", text)
    n = np.array([float(x) for x in m.group(1).split(",")])
    np.testing.assert_allclose(n, np.array([-1, 1, 0]) / math.sqrt(2), rtol=1e-8)
    assert float(m.group(2)) == pytest.approx(-1 / math.sqrt(2))
    assert '#include "t-mesh.inc"' in text
    mesh = inc.read_text()
    assert "<-1,0,0>" in mesh and "face_indices { 1," in mesh
