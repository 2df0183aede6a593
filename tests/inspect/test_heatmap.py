"""Cost heat maps: the per-pixel counts add up to the render's counters; the false colour
and its colour bar; ``scanray render --heatmap`` / ``--aov cost`` write them."""

import json

import numpy as np
import pytest
from PIL import Image

import scanray
from scanray.cli import main
from scanray.inspect.heatmap import (
    MIN_SIDE,
    VIRIDIS,
    false_colour,
    heatmap_image,
    nice_ticks,
    requested,
)

W, H = 48, 36


@pytest.mark.parametrize("opts", [{"accel": "bvh"}, {"accel": "grid", "spp": 4},
                                  {"accel": "none"}])
def test_cost_maps_sum_to_the_stats(opts):
    r = scanray.render(width=W, height=H, aov="cost", **opts)
    assert r.aovs["tests"].sum(dtype=np.float64) == r.stats["intersection_tests"]
    assert r.aovs["nodes"].sum(dtype=np.float64) == r.stats["nodes_visited"]
    assert r.aovs["tests"].min() >= 1  # every ray meets at least the floor plane test
    assert set(np.unique(r.aovs["tree_depth"])) <= set(range(1, 7))


def test_false_colour_ends_and_order():
    v = np.array([[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]])
    c = false_colour(v)
    np.testing.assert_array_equal(c[0], VIRIDIS.astype(np.uint8))  # the anchors exactly
    # viridis grows lighter monotonically: a fine ramp has increasing luminance
    ramp = false_colour(np.linspace(0, 1, 200)[None, :]).astype(float)[0]
    lum = ramp @ [0.2126, 0.7152, 0.0722]
    assert np.all(np.diff(lum) >= -1.0)
    assert (false_colour(v, vmax=14.0)[0, -1] < VIRIDIS[-1]).any()  # vmax rescales
    bad = false_colour(np.array([[np.nan, np.inf, 1.0]]))
    np.testing.assert_array_equal(bad[0, :2], 0)
    np.testing.assert_array_equal(false_colour(np.zeros((2, 3))), np.broadcast_to(
        VIRIDIS[0].astype(np.uint8), (2, 3, 3)))


@pytest.mark.parametrize("vmax", [1, 7, 10, 57, 1234, 0.37])
def test_nice_ticks(vmax):
    integer = float(vmax).is_integer()
    t = nice_ticks(vmax, integer=integer)
    assert t[0] == 0 and t[-1] <= vmax * (1 + 1e-9) and 2 <= len(t) <= 11
    steps = np.diff(t)
    assert np.allclose(steps, steps[0])
    if integer:
        assert all(float(x).is_integer() for x in t)


def test_heatmap_image_has_bar_and_enlarges_small_maps():
    v = np.arange(12 * 16, dtype=float).reshape(12, 16)
    img = heatmap_image(v, "intersection tests per pixel")
    k = -(-MIN_SIDE // 12)
    assert img.height >= 12 * k and img.width > 16 * k
    a = np.asarray(img)
    # the map's top-left pixel (value 0) and bottom-right (the max), enlarged k times
    rows = np.nonzero((a == VIRIDIS[0].astype(np.uint8)).all(-1))
    assert len(rows[0]) >= k * k
    assert ((a == VIRIDIS[-1].astype(np.uint8)).all(-1)).sum() >= k * k


def test_render_heatmap_flag_writes_pngs(tmp_path, capsys):
    out = tmp_path / "f.png"
    stats = tmp_path / "s.json"
    rc = main(["render", "--width", "32", "--height", "24", "-o", str(out), "--heatmap",
               "tests,depth", "--stats", str(stats), "--quiet"])
    assert rc == 0
    for kind in ("tests", "depth"):
        im = Image.open(tmp_path / f"f.heatmap-{kind}.png")
        assert im.mode == "RGB" and im.height >= MIN_SIDE
    assert not (tmp_path / "f.heatmap-nodes.png").exists()
    assert not list(tmp_path.glob("*.pfm"))  # the cost AOVs were only for the maps
    assert json.loads(stats.read_text())["intersection_tests"] > 0
    rc = main(["render", "--width", "32", "--height", "24", "-o", str(out), "--aov", "cost",
               "--quiet"])
    assert rc == 0
    assert {p.name for p in tmp_path.glob("f.heatmap-*.png")} == {
        "f.heatmap-tests.png", "f.heatmap-nodes.png", "f.heatmap-depth.png"}
    assert (tmp_path / "f.tests.pfm").exists()
    assert main(["render", "--width", "8", "--height", "6", "-o", str(out), "--heatmap",
                 "time"]) == 2
    assert "heatmap" in capsys.readouterr().err


def test_requested():
    assert requested("", "") == ([], "")
    assert requested("depth", "nodes") == (["nodes"], "depth,cost")
    assert requested("cost", "") == (["tests", "nodes", "depth"], "cost")
