"""The radiosity renderer through the API and the CLI: the Cornell box against a Mitsuba 3
reference, emitters in every renderer, options and scene keys, tone mapping."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import scanray
from scanray.errors import SceneError
from scanray.image.tonemap import tonemap
from scanray.inspect.compare import psnr
from scanray.scene.load import load_scene, scene_from_dict

ROOT = Path(__file__).resolve().parents[2]
CORNELL = ROOT / "examples" / "cornell_radiosity.toml"
REFERENCE = Path(__file__).resolve().parent / "references" / "cornell_48.npy"


@pytest.fixture(scope="module")
def cornell():
    """The Cornell box at 48 x 48, coarse mesh, 16 samples a pixel of the display."""
    return scanray.render(CORNELL, renderer="radiosity", width=48, height=48, spp=16,
                          patch_size=150.0, elements_per_patch=2, threshold=0.01)


def test_cornell_box_against_mitsuba(cornell, tmp_path):
    """Radiance as Mitsuba 3's path tracer computes it (tests/radiosity/make_references.py),
    up to the coarse mesh: PSNR and the mean radiance of three walls."""
    ref = np.load(REFERENCE)
    img = cornell.image
    db = psnr(img, ref)
    if db < 26.0:
        scanray.RenderResult(img, {}).save(tmp_path / "actual.png")
        scanray.RenderResult(ref, {}).save(tmp_path / "reference.png")
    assert db >= 26.0, f"PSNR {db:.1f} dB (images in {tmp_path})"
    for y0, y1, x0, x1 in ((11, 19, 26, 31), (44, 47, 10, 21), (14, 28, 2, 8)):
        a = img[y0:y1, x0:x1].mean(axis=(0, 1))
        b = ref[y0:y1, x0:x1].mean(axis=(0, 1))
        np.testing.assert_allclose(a, b, rtol=0.1, atol=2e-3)
    # colour bleeding: the white back wall is redder near the red wall than near the green
    assert img[16, 8, 0] / img[16, 8, 1] > img[16, 39, 0] / img[16, 39, 1]


def test_stats_and_element_buffer(cornell):
    s = cornell.stats
    assert s["renderer"] == "radiosity"
    assert s["shots"] == s["hemicubes"] > 0
    assert s["elements"] >= s["patches"] > 0
    assert s["unshot_energy"] < 0.01
    for k in ("t_mesh", "t_solve", "t_hemicubes", "t_display", "seconds"):
        assert s[k] >= 0.0
    elem = cornell.aovs["element"]
    assert elem.shape == (48, 48) and elem[4:-4, 4:-4].min() >= 0  # the box fills the view


def _emitter_scene():
    return {"camera": {"position": [0.0, 0.0, -3.0], "look_at": [0.0, 0.0, 0.0],
                       "width": 8, "height": 8, "fov": 20.0},
            "render": {"background": [0.0, 0.0, 0.0], "ambient": [0.0, 0.0, 0.0]},
            "materials": {"e": {"color": [0.0, 0.0, 0.0], "kd": 0.0, "ka": 0.0,
                                "emission": [2.0, 3.0, 4.0]}},
            "objects": [{"kind": "polygon", "material": "e",
                         "vertices": [[-5, -5, 0], [5, -5, 0], [5, 5, 0], [-5, 5, 0]]}]}


@pytest.mark.parametrize("renderer", ["raytrace", "raster", "radiosity"])
def test_every_renderer_shows_an_emitter_at_its_radiance(renderer):
    r = scanray.render(_emitter_scene(), renderer=renderer)
    np.testing.assert_allclose(r.image, np.broadcast_to([2.0, 3.0, 4.0], (8, 8, 3)),
                               rtol=1e-6)


@pytest.mark.parametrize("bad, field", [
    ({"radiosity": {"hemicube": 7}}, "radiosity.hemicube"),
    ({"radiosity": {"threshold": -1}}, "radiosity.threshold"),
    ({"radiosity": {"patch": 1}}, "radiosity.patch"),
    ({"materials": {"x": {"emission": [1, -1, 0]}}}, "materials.x.emission[1]"),
])
def test_bad_scene_keys(bad, field):
    with pytest.raises(SceneError, match=field.replace("[", r"\[").replace("]", r"\]")):
        scene_from_dict(bad)


def test_bad_option():
    with pytest.raises(SceneError, match="threshold"):
        scanray.render(_emitter_scene(), renderer="radiosity", threshold=2.0)


def test_tonemap():
    x = np.array([[[0.25, 0.5, 4.0]]], np.float32)
    assert tonemap(x) is x  # clamp at exposure 0: untouched (the PNG writer clips)
    np.testing.assert_allclose(tonemap(x, 1.0), [[[0.5, 1.0, 1.0]]])
    y = tonemap(x, 0.0, "reinhard")
    lum = 0.2126 * 0.25 + 0.7152 * 0.5 + 0.0722 * 4.0
    np.testing.assert_allclose(y, np.clip(x / (1 + lum), 0, 1), rtol=1e-6)
    assert np.all(tonemap(np.full((2, 2, 3), 1e6, np.float32), 0.0, "reinhard") <= 1.0)


def test_cli_radiosity_with_exposure(tmp_path):
    out, st = tmp_path / "c.png", tmp_path / "s.json"
    cmd = [sys.executable, "-m", "scanray", "render", str(CORNELL), "--renderer", "radiosity",
           "--width", "24", "--height", "24", "--patch-size", "150", "--threshold", "0.05",
           "--elements-per-patch", "2", "--exposure", "-1", "--tonemap", "reinhard",
           "-o", str(out), "--stats", str(st)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "radiosity" in p.stderr and "shots" in p.stderr
    assert json.loads(st.read_text())["elements"] > 0
    from PIL import Image

    assert Image.open(out).size == (24, 24)
    bad = subprocess.run(cmd[:-4] + ["--hemicube", "7", "-o", str(out)], capture_output=True,
                         text=True)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
    assert "hemicube" in bad.stderr


def test_example_loads():
    sc = load_scene(CORNELL)
    assert sc.radiosity.patch_size == 50.0
    assert sc.materials["light"].emission[0] > 1.0


def test_the_sky_shows_behind_the_solution_as_in_the_rasteriser():
    d = {"camera": {"position": [0, 1, -4], "look_at": [0, 1, 0], "width": 24, "height": 24},
         "render": {"background": [0, 0, 0], "ambient": [0, 0, 0],
                    "sky": {"gradient": [0, 1, 0],
                            "colors": [[0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 1.0]]}},
         "materials": {"lamp": {"color": [0, 0, 0], "ka": 0, "kd": 0, "emission": [1, 1, 1]}},
         "radiosity": {"threshold": 0.1},
         "objects": [{"kind": "sphere", "material": "lamp", "center": [0, 0, 0],
                      "radius": 0.5}]}
    rad = scanray.render(d, renderer="radiosity")
    ras = scanray.render(d, renderer="raster").image
    empty = rad.aovs["element"] < 0
    assert empty.sum() > 100
    np.testing.assert_array_equal(rad.image[empty], ras[empty])
    assert rad.image[0, 0, 0] > rad.image[0, 0, 2]  # red above the horizon, blue below
    assert rad.image[-1, 0, 2] > rad.image[-1, 0, 0]
