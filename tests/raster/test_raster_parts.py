"""Tessellation, homogeneous clipping and options of the rasteriser, one part at a time."""

from __future__ import annotations

import argparse

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scanray.errors import SceneError
from scanray.raster import options as ro
from scanray.raster.clip import MAX_CLIP_VERTS, clip_planes, clip_triangle
from scanray.raster.tessellate import box_triangles, ear_clip, icosphere, polygon_triangles


def _normals(t: np.ndarray) -> np.ndarray:
    return np.cross(t[:, 3:6] - t[:, 0:3], t[:, 6:9] - t[:, 0:3])


@pytest.mark.parametrize("level", [0, 1, 3])
def test_icosphere_is_on_the_sphere_and_wound_outward(level):
    v, f = icosphere(level)
    assert len(f) == 20 * 4 ** level
    assert len(v) == 10 * 4 ** level + 2  # Euler: V - E + F = 2
    assert np.allclose(np.linalg.norm(v, axis=1), 1.0)
    t = v[f].reshape(-1, 9)
    centroid = (t[:, 0:3] + t[:, 3:6] + t[:, 6:9]) / 3
    assert np.all(np.sum(_normals(t) * centroid, axis=1) > 0)
    # closed: every edge appears once in each direction
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    assert len({tuple(x) for x in e}) == len(e)
    assert {tuple(x) for x in e} == {tuple(x[::-1]) for x in e}


def test_sphere_sagitta_at_the_default_level_is_tiny():
    v, f = icosphere(ro.RASTER_OPTIONS["sphere_subdiv"])
    c = v[f].mean(axis=1)
    assert 1 - np.linalg.norm(c, axis=1).min() < 3e-4


def test_box_triangles_are_wound_outward_and_cover_the_surface():
    lo, hi = np.array([-1.0, 0.0, 2.0]), np.array([1.0, 3.0, 2.5])
    t = box_triangles(lo, hi)
    n = _normals(t)
    centroid = (t[:, 0:3] + t[:, 3:6] + t[:, 6:9]) / 3
    assert np.all(np.sum(n * (centroid - (lo + hi) / 2), axis=1) > 0)
    area = np.linalg.norm(n, axis=1).sum() / 2
    dx, dy, dz = hi - lo
    assert area == pytest.approx(2 * (dx * dy + dy * dz + dz * dx))


def _poly_area(q):
    x, y = q[:, 0], q[:, 1]
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


def test_ear_clipping_a_concave_polygon():
    # a comb: three teeth, reflex vertices between them
    q = np.array([[0, 0], [6, 0], [6, 3], [5, 3], [5, 1], [4, 1], [4, 3], [2, 3], [2, 1],
                  [1, 1], [1, 3], [0, 3]], dtype=float)
    tris = ear_clip(q)
    assert len(tris) == len(q) - 2
    areas = [_poly_area(q[list(t)]) for t in tris]
    assert min(areas) > 0  # all counter-clockwise, none flipped
    assert sum(areas) == pytest.approx(_poly_area(q))


def test_polygon_triangles_follow_the_normal_either_way():
    v = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [1, 0.5, 0], [0, 2, 0]], dtype=float)
    for n in (np.array([0, 0, 1.0]), np.array([0, 0, -1.0])):
        vv = v if n[2] > 0 else v[::-1]
        t = polygon_triangles(vv, n)
        assert len(t) == 3
        assert np.all(_normals(t) @ n > 0)
        assert np.linalg.norm(_normals(t), axis=1).sum() / 2 == pytest.approx(2.5)


finite = st.floats(-50, 50, allow_nan=False)


@settings(max_examples=60, derandomize=True, deadline=None)
@given(st.lists(st.tuples(finite, finite, finite, st.floats(-5, 50)), min_size=3, max_size=3))
def test_clipping_keeps_inside_points_and_drops_outside_ones(pts):
    c = np.array(pts, dtype=np.float64)
    planes = clip_planes(4.0)
    vout = np.zeros((MAX_CLIP_VERTS, 4))
    bout = np.zeros((MAX_CLIP_VERTS, 3))
    n = clip_triangle(planes, c, vout, bout, np.zeros_like(vout), np.zeros_like(bout))
    d = c @ planes.T
    if np.all(d >= 0):
        assert n == 3 and np.allclose(vout[:3], c)
    if np.any(np.all(d < 0, axis=0)):
        assert n == 0
    if n:
        assert n >= 3
        scale = 1 + np.abs(c).max()
        assert np.all(vout[:n] @ planes.T >= -1e-9 * scale)
        # each output vertex is the barycentric mix of the input it claims to be
        assert np.allclose(bout[:n] @ c, vout[:n], atol=1e-9 * scale)
        assert np.allclose(bout[:n].sum(axis=1), 1.0)


def test_options_defaults_validate_and_resolve():
    o = ro.resolve({"shadow_map_size": None, "pcf": 5, "accel": "bvh"})
    assert o["pcf"] == 5 and o["shadow_map_size"] == ro.RASTER_OPTIONS["shadow_map_size"]
    assert "accel" not in o


@pytest.mark.parametrize("bad", [{"hidden_surface": "abuffer"}, {"shading": "flat"},
                                 {"pcf": 4}, {"pcf": 0}, {"shadow_map_size": 8},
                                 {"shadow_map_size": 1.5}, {"shadow_bias": -1},
                                 {"shadow_slope_bias": float("nan")}, {"sphere_subdiv": 12},
                                 {"shadows": "yes"}, {"raster_tile": 3}, {"sphere_lod": "yes"},
                                 {"sphere_lod": 1}])
def test_nonsense_options_give_one_line_errors(bad):
    with pytest.raises(SceneError) as e:
        ro.validate(bad)
    msg = str(e.value)
    assert "\n" not in msg and next(iter(bad)) in msg


def test_cli_flags_have_the_option_names():
    p = argparse.ArgumentParser()
    p.add_argument("--cull", action=argparse.BooleanOptionalAction)  # already there: kept
    ro.add_arguments(p)
    ns = p.parse_args(["--hidden-surface", "painter", "--shading", "gouraud", "--no-shadows",
                       "--shadow-map-size", "512", "--shadow-bias", "0.5", "--pcf", "5",
                       "--sphere-subdiv", "3", "--no-cull", "--shadow-slope-bias", "2",
                       "--no-sphere-lod"])
    o = ro.from_namespace(ns)
    assert o == {"hidden_surface": "painter", "shading": "gouraud", "shadows": False,
                 "shadow_map_size": 512, "shadow_bias": 0.5, "shadow_slope_bias": 2.0,
                 "pcf": 5, "sphere_subdiv": 3, "cull": False, "sphere_lod": False}
    assert ro.from_namespace(p.parse_args(["--sphere-lod"])) == {"sphere_lod": True}
    assert ro.from_namespace(p.parse_args([])) == {}


def test_raster_render_keeps_kernel_loading_out_of_its_time():
    import scanray
    from scanray.commands.render import summary_line

    r = scanray.render(None, renderer="raster", width=32, height=24, shadows=False)
    assert r.stats["kernel_seconds"] > 0.0 and r.stats["seconds"] > 0.0
    s = dict(r.stats, kernel_seconds=40.0)
    assert "first run: compiled the kernels in 40 s" in summary_line("a.png", s)
    assert "first run" not in summary_line("a.png", dict(r.stats, kernel_seconds=0.1))
