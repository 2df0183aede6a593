"""scanray.inspect.compare: side-by-side image and agreement figures."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image
from test_raster_crosscheck import SCENES, ray_traced

from scanray.inspect.compare import agreement, compare, heat
from scanray.scene.pack import pack


def test_heat_map_runs_black_to_white():
    h = heat(np.array([[0.0, 0.5, 1.0, 2.0]]), 1.0)
    assert np.allclose(h[0, 0], 0) and np.allclose(h[0, 2], 1) and np.allclose(h[0, 3], 1)
    assert h[0, 1, 0] == 1 and h[0, 1, 2] == 0


def test_identical_renders_agree_perfectly():
    ids = np.zeros((8, 8), np.float32)
    ids[2:6, 2:6] = 1
    a = {"id": ids, "depth": np.full((8, 8), 3.0, np.float32)}
    img = np.full((8, 8, 3), 0.5, np.float32)
    f = agreement(img, a, img, a, 1e-3)
    assert f["id_agreement"] == 1 and f["depth_agreement"] == 1 and f["psnr_db"] == np.inf


def test_compare_writes_three_panels(tmp_path):
    sc = SCENES["mesh"]
    depth, obj, _ = ray_traced(sc, pack(sc))
    img = np.zeros((sc.camera.height, sc.camera.width, 3), np.float32)
    out = tmp_path / "compare.png"
    f = compare(sc, out, {"shadow_map_size": 256},
                reference=(img, {"depth": depth, "id": obj.astype(np.float32)}))
    assert f["id_agreement"] > 0.99 and f["depth_agreement"] > 0.995
    with Image.open(out) as im:
        assert im.size == (3 * sc.camera.width, sc.camera.height)


def test_compare_against_the_ray_tracer(tmp_path):
    import scanray

    if not hasattr(scanray, "render"):
        pytest.skip("scanray.render not available")
    sc = SCENES["default"]
    # spheres at the finest level: RASTER_DEPTH_REL is its error; at 80x60 the level of
    # detail's coarse spheres are off by more (tests/raster/test_raster_lod.py bounds that)
    f = compare(sc, tmp_path / "c.png", {"shadow_map_size": 256, "sphere_lod": False})
    assert f["id_agreement"] > 0.99 and f["depth_agreement"] > 0.995
