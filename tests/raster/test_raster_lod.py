"""Sphere level of detail: the sagitta of each icosphere level, the level chosen from a
sphere's size on screen, and raster depth with it against the ray tracer."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_raster_crosscheck import SCENES, both, interior, points

from scanray.raster.options import MAX_SUBDIV
from scanray.raster.pipeline import prepare, render_raster
from scanray.raster.tessellate import icosphere, sagitta, sphere_levels
from scanray.scene import layout as L
from scanray.scene import model as m
from scanray.scene.pack import pack
from scanray.tolerances import RASTER_DEPTH_REL, RASTER_LOD_PIXELS

FOV = 45.0


def pixel_angle(height: int, fov: float = FOV) -> float:
    return 2 * math.tan(math.radians(fov) / 2) / height


def one_sphere(distance: float, radius: float = 1.0, width: int = 1920,
               height: int = 1080) -> m.Scene:
    """One sphere on the view axis, its centre ``distance`` from the eye."""
    return m.Scene(camera=m.Camera(position=(0.0, 0.0, -distance), look_at=(0.0, 0.0, 0.0),
                                   fov=FOV, width=width, height=height),
                   materials={"d": m.Material()},
                   objects=[m.Sphere("sphere", material="d", center=(0.0, 0.0, 0.0),
                                     radius=radius)])


def tessellated_level(sc: m.Scene, options: dict | None = None) -> int:
    """The icosphere level the pipeline gave the scene's one sphere (from its count)."""
    n = prepare(sc, pack(sc), options).soup.n
    level = round(math.log(n / 20, 4))
    assert n == 20 * 4 ** level
    return level


@pytest.mark.parametrize("level", [0, 1, 2, 3])
def test_sagitta_is_the_deepest_gap_of_the_polyhedron(level):
    # sample every face densely; the deepest point (the circumcentre) is sampled too
    v, f = icosphere(level)
    t = v[f]
    k = 24
    a, b = np.meshgrid(np.arange(k + 1), np.arange(k + 1))
    keep = a + b <= k
    w = np.stack([a[keep], b[keep], k - a[keep] - b[keep]], 1) / k  # barycentric grid
    pts = np.einsum("sj,fjc->fsc", w, t).reshape(-1, 3)
    gap = 1 - np.linalg.norm(pts, axis=1)
    s = sagitta(level)
    assert gap.max() <= s + 1e-12
    assert gap.max() > 0.97 * s  # the grid comes near the deepest point
    # deeper than the midpoint of the longest edge, 1 - cos(theta / 2), by under a half
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    theta = np.arccos(np.clip(np.sum(e[:, 0] * e[:, 1], axis=1), -1, 1)).max()
    assert 1 - math.cos(theta / 2) < s < 1.5 * (1 - math.cos(theta / 2))


def test_sagitta_shrinks_fourfold_a_level():
    s = np.array([sagitta(k) for k in range(6)])
    assert 0.2 < s[0] < 0.21  # icosahedron: 1 - inradius / circumradius = 0.2054
    assert np.all((s[1:] / s[:-1] > 0.24) & (s[1:] / s[:-1] < 0.33))


def test_level_falls_as_the_sphere_moves_away():
    pix = pixel_angle(1080)
    # a sphere D pixels across sits at distance ~ 2 r / (D pix)
    far2 = tessellated_level(one_sphere(2 / (2 * pix)))
    far6 = tessellated_level(one_sphere(2 / (6 * pix)))
    # filling the screen: r / |c - eye| = sin(fov / 2)
    full = tessellated_level(one_sphere(1 / math.sin(math.radians(FOV / 2))))
    assert far2 == 0 and far6 <= 1 and full == 5
    levels = [tessellated_level(one_sphere(d)) for d in np.geomspace(1.5, 2000, 12)]
    assert levels[0] == 5 and levels[-1] == 0
    assert all(a >= b for a, b in zip(levels, levels[1:], strict=False))
    # fewer rows, bigger pixels, a coarser sphere; LOD off: always sphere_subdiv
    assert tessellated_level(one_sphere(20.0, height=90, width=160)) < \
        tessellated_level(one_sphere(20.0))
    assert tessellated_level(one_sphere(2000.0), {"sphere_lod": False}) == 5
    assert tessellated_level(one_sphere(2000.0), {"sphere_lod": False, "sphere_subdiv": 2}) \
        == 2


def test_level_is_the_smallest_under_a_quarter_pixel():
    pix = pixel_angle(720)
    near = np.geomspace(0.5, 5000, 40)
    c = np.stack([np.zeros_like(near), np.zeros_like(near), near + 1.0], 1)
    top = 6  # not MAX_SUBDIV: level 8 alone takes seconds to build
    lv = sphere_levels(c, np.ones(len(near)), np.zeros(3), pix, top)
    s = np.array([sagitta(k) for k in range(top + 1)])
    seen = s[lv] / near / pix  # the gap in pixels at the chosen level
    coarser = s[np.maximum(lv - 1, 0)] / near / pix
    assert lv.max() == top
    assert np.all((seen < RASTER_LOD_PIXELS) | (lv == top))
    assert np.all((coarser >= RASTER_LOD_PIXELS) | (lv == 0))
    assert len(set(lv)) >= 6  # the sweep crosses most levels


def test_eye_inside_or_on_a_sphere_gets_the_finest_level():
    c = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 3.0], [0.0, 1e-9, 1e3]])
    r = np.array([2.0, 3.0, 1e3 - 1e-9])  # inside, on the surface, a hair off a huge one
    assert list(sphere_levels(c, r, np.zeros(3), pixel_angle(36), 4)) == [4, 4, 4]
    assert tessellated_level(one_sphere(0.5, width=32, height=24)) == 5


@settings(max_examples=80, derandomize=True, deadline=None)
@given(st.lists(st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3), st.floats(-1e3, 1e3),
                          st.floats(1e-3, 1e2)), min_size=1, max_size=20),
       st.integers(0, MAX_SUBDIV), st.floats(1e-5, 0.1), st.floats(1.0, 100.0))
def test_level_never_exceeds_sphere_subdiv_and_never_rises_with_distance(sph, top, pix, k):
    a = np.array(sph)
    eye = np.array([1.0, -2.0, 3.0])
    lv = sphere_levels(a[:, :3], a[:, 3], eye, pix, top)
    assert lv.dtype == np.int64 and np.all((lv >= 0) & (lv <= top))
    # the same spheres k times farther from the eye
    lv_far = sphere_levels(eye + k * (a[:, :3] - eye), a[:, 3], eye, pix, top)
    assert np.all(lv_far <= lv)


def test_mixed_levels_tessellate_each_sphere_at_its_own():
    sc = one_sphere(10.0, width=320, height=180)
    sc.objects = [m.Sphere("sphere", material="d", center=(x, 0.0, z), radius=0.5)
                  for x, z in ((-1.0, 0.0), (1.0, 30.0), (0.0, 300.0), (2.0, -9.0))]
    pk = pack(sc)
    soup = prepare(sc, pk, {"sphere_subdiv": 4}).soup
    sph = pk.arrays[L.S_SPH]
    want = sphere_levels(sph[:, :3], sph[:, 3], np.array(sc.camera.position),
                         pixel_angle(180), 4)
    assert len(set(want)) >= 3 and want.max() == 4
    pids = np.flatnonzero(pk.arrays[L.S_PRIM_KIND] == L.SPHERE)
    counts = np.bincount(soup.PID, minlength=pids.max() + 1)[pids]
    assert list(counts) == [20 * 4 ** int(k) for k in want[pk.arrays[L.S_PRIM_REF][pids]]]
    # every vertex of sphere i lies on sphere i
    ref = pk.arrays[L.S_PRIM_REF][soup.PID]
    v = soup.P.reshape(-1, 3, 3) - sph[ref, None, :3]
    assert np.allclose(np.linalg.norm(v, axis=2), sph[ref, 3, None])


def test_depth_with_lod_matches_ray_traced_within_the_lod_bound():
    """The default scene at 80x60: spheres at a coarse level (2 here, not 5), depth against
    ray-traced depth. A facet lies at most s_k r < RASTER_LOD_PIXELS * pixel_angle * near
    inside the sphere, so along a ray meeting the sphere at incidence a the depth grows by at
    most that over cos a: relative error RASTER_LOD_PIXELS * pixel_angle / cos a."""
    sc = SCENES["default"]
    pk = pack(sc)
    (tdepth, tid, _), _ = both("default")
    _, aovs, st = render_raster(sc, pk, {"shadow_map_size": 512})
    assert st["triangles_tessellated"] < 2 * 20 * 4 ** 3  # the level did fall
    rid = aovs["id"].astype(np.int64)
    covered = interior(tid) & (tid >= 0)
    ok = covered & (rid == tid)
    assert ok.sum() / covered.sum() >= 0.995
    eye = np.asarray(sc.camera.position, dtype=np.float64)
    p = points(sc, tdepth)
    d = (p - eye) / np.where(np.isfinite(tdepth), tdepth, 1.0)[..., None]
    cos_a = np.ones(tdepth.shape)
    on_sphere = np.zeros(tdepth.shape, bool)
    for row in pk.arrays[L.S_SPH]:
        c, r = row[:3], row[3]
        on = np.abs(np.linalg.norm(p - c, axis=-1) - r) < 1e-6 * r
        cos_a = np.where(on, np.abs(np.sum((p - c) / r * d, axis=-1)), cos_a)
        on_sphere |= on
    assert (ok & on_sphere).sum() > 200
    with np.errstate(invalid="ignore"):
        rel = np.abs(aovs["depth"] - tdepth) / tdepth
    bound = RASTER_DEPTH_REL + RASTER_LOD_PIXELS * pixel_angle(sc.camera.height) / cos_a
    assert np.mean(rel[ok] <= bound[ok]) >= 0.995, np.sort(rel[ok] / bound[ok])[-5:]
    # the bound is needed: the coarse spheres' error exceeds the finest level's tolerance
    assert rel[ok & on_sphere].max() > RASTER_DEPTH_REL
