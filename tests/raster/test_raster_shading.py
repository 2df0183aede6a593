"""Painter's algorithm against the z-buffer, shadow-map artefacts and cures, Gouraud against
Phong, and the counters the pipeline reports."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from test_raster_crosscheck import interior, ray_traced

from scanray.raster.pipeline import render_raster
from scanray.scene import layout as L
from scanray.scene import model as m
from scanray.scene.pack import pack

W, H = 48, 36


def crossing_scene() -> m.Scene:
    """Two triangles that pass through each other along x = 0: A is nearer on the left,
    B on the right. No back-to-front order of the two is right everywhere."""
    a = np.array([[-2.0, -1.5, 4.0], [2.0, -1.5, 6.0], [0.0, 1.5, 5.0]])
    b = np.array([[-2.0, -1.2, 6.0], [2.0, -1.2, 4.0], [0.0, 1.8, 5.0]])
    f = np.array([[0, 1, 2]])
    return m.Scene(camera=m.Camera(position=(0.0, 0.0, 0.0), look_at=(0.0, 0.0, 1.0),
                                   fov=50.0, width=W, height=H),
                   materials={"d": m.Material()},
                   objects=[m.Mesh("mesh", material="d", vertices=a, faces=f, name="A"),
                            m.Mesh("mesh", material="d", vertices=b, faces=f, name="B")])


def test_painter_gets_interpenetration_wrong_and_the_zbuffer_right():
    sc = crossing_scene()
    pk = pack(sc)
    _, tid, _ = ray_traced(sc, pk)
    both_seen = interior(tid) & (tid >= 0)
    assert {0, 1} <= set(np.unique(tid[both_seen]))
    _, zaovs, _ = render_raster(sc, pk, {"shadows": False, "hidden_surface": "zbuffer"})
    _, paovs, _ = render_raster(sc, pk, {"shadows": False, "hidden_surface": "painter"})
    z_ok = np.mean(zaovs["id"][both_seen] == tid[both_seen])
    p_ok = np.mean(paovs["id"][both_seen] == tid[both_seen])
    assert z_ok >= 0.995
    # the painter shows one triangle wholly in front: wrong on a large part of the image
    assert p_ok < 0.85
    # but it gets a plain back-to-front case right: the same triangles moved apart
    sc.objects[1].vertices = sc.objects[1].vertices + [0.0, 0.0, 3.0]
    pk = pack(sc)
    _, tid2, _ = ray_traced(sc, pk)
    _, paovs, _ = render_raster(sc, pk, {"shadows": False, "hidden_surface": "painter"})
    sel = interior(tid2)
    assert np.mean(paovs["id"][sel] == tid2[sel]) >= 0.995


def floor_scene(kind="directional") -> m.Scene:
    light = (m.Light(kind="directional", direction=(0.5, -0.6, 0.8)) if kind == "directional"
             else m.Light(kind="point", position=(-3.0, 4.0, -2.0)))
    return m.Scene(camera=m.Camera(position=(0.0, 3.0, -5.0), look_at=(0.0, 0.0, 1.0),
                                   fov=50.0, width=W, height=H),
                   lights=[light],
                   materials={"f": m.Material(color=(0.8, 0.8, 0.8)),
                              "s": m.Material(color=(0.2, 0.4, 0.9), ks=0.4)},
                   # a bounded floor, so the directional map (fitted to the bounds) covers it
                   objects=[m.Polygon("polygon", material="f", name="floor", vertices=np.array(
                       [[-6.0, 0, -4], [-6, 0, 8], [6, 0, 8], [6, 0, -4]])),
                            m.Sphere("sphere", material="s", center=(0.0, 1.0, 1.0),
                                     radius=0.8)])


def _shadowed_floor_fraction(opts, kind):
    sc = floor_scene(kind)
    pk = pack(sc)
    _, tid, tvis = ray_traced(sc, pk)
    _, aovs, st = render_raster(sc, pk, opts)
    floor_lit = interior(tid) & (tid == 0) & (tvis[..., 0] > 0) & (aovs["id"] == 0)
    return np.mean(aovs["visibility"][..., 0][floor_lit] < 1.0), floor_lit.sum(), st


def test_zero_bias_gives_acne_and_the_default_does_not():
    for kind in ("directional", "point"):
        acne, n, _ = _shadowed_floor_fraction(
            {"shadow_bias": 0.0, "shadow_slope_bias": 0.0, "pcf": 1, "shadow_map_size": 256},
            kind)
        assert n > 500
        assert acne > 0.2, kind  # speckled self-shadowing all over the lit floor
        clean, _, _ = _shadowed_floor_fraction({"shadow_map_size": 256}, kind)
        assert clean < 0.01, kind


def test_shadow_map_memory_is_reported():
    _, _, st = _shadowed_floor_fraction({"shadow_map_size": 128}, "point")
    assert st["shadow_maps"] == 6 and st["shadow_map_bytes"] == 6 * 128 * 128 * 4
    _, _, st = _shadowed_floor_fraction({"shadow_map_size": 128}, "directional")
    assert st["shadow_maps"] == 1 and st["shadow_map_bytes"] == 128 * 128 * 4
    _, _, st = _shadowed_floor_fraction({"shadows": False}, "directional")
    assert st["shadow_maps"] == 0 and st["shadow_map_bytes"] == 0


def test_gouraud_equals_phong_where_lighting_is_linear_and_is_close_on_a_sphere():
    sc = floor_scene("directional")
    pk = pack(sc)
    pimg, paovs, _ = render_raster(sc, pk, {"shading": "phong"})
    gimg, gaovs, _ = render_raster(sc, pk, {"shading": "gouraud"})
    floor = interior(paovs["id"]) & (paovs["id"] == 0)
    # flat floor, directional light, no highlight: every vertex has the same colour
    assert np.allclose(pimg[floor], gimg[floor], atol=1e-5)
    ball = interior(paovs["id"]) & (paovs["id"] == 1)
    assert np.mean(np.abs(pimg[ball] - gimg[ball])) < 0.02


def test_stats_count_the_stages():
    sc = floor_scene("point")
    sc.materials["s"].two_sided = False  # the sphere is closed and one-sided: culled
    pk = pack(sc)
    _, aovs, st = render_raster(sc, pk, {"sphere_subdiv": 3, "sphere_lod": False})
    assert st["triangles_in"] == 2 + 20 * 4 ** 3
    assert st["triangles_culled"] > 0.3 * 20 * 4 ** 3
    assert st["fragments_passed"] <= st["fragments"]
    assert st["pixels_covered"] == np.count_nonzero(aovs["id"] >= 0)
    _, _, st2 = render_raster(sc, pk, {"sphere_subdiv": 3, "sphere_lod": False,
                                        "cull": False})
    assert st2["triangles_culled"] == 0
    assert np.all(pk.arrays[L.S_PRIM_FLAGS][1] & L.FLAG_CLOSED)


def test_reused_buffers_and_image_only_frames_give_the_same_image():
    from scanray.raster.pipeline import draw_frame, prepare

    for kind in ("point", "directional"):
        sc = floor_scene(kind)
        prep = prepare(sc, pack(sc))
        img, aovs, _ = draw_frame(prep, sc.camera)
        out = np.full_like(img, np.nan)
        img2, aovs2, _ = draw_frame(prep, sc.camera, aovs=False, out=out)  # buffers reused
        assert img2 is out and aovs2 == {}
        assert np.array_equal(img, img2)
        img3, aovs3, _ = draw_frame(prep, sc.camera)
        assert np.array_equal(img, img3)
        for k in aovs:
            assert np.array_equal(aovs[k], aovs3[k])


def _lanes_and_pixels(monkeypatch, sc, opts):
    """(image, AOVs) shaded in lanes (the default) and a pixel at a time (the reference)."""
    import scanray.raster.pipeline as pl

    pk = pack(sc)
    img, aovs, _ = pl.render_raster(sc, pk, opts)
    with monkeypatch.context() as mp:
        mp.setattr(pl, "SHADE_RUN_MIN", 1 << 30)
        img1, aovs1, _ = pl.render_raster(sc, pk, opts)
    return (img, aovs), (img1, aovs1)


def _assert_same(a, b, what):
    assert np.array_equal(a[0], b[0]), what
    for k in a[1]:
        assert np.array_equal(a[1][k], b[1][k]), (what, k)


def test_lanes_shade_like_single_pixels(monkeypatch):
    """Shading in lanes (raster/shade.py's shade_lanes: runs of pixels of many triangles
    set out one quantity a lane) gives the image and AOVs of the per-pixel path bit for
    bit: both kinds of light, with and without a highlight, shadows off, checkers (a
    power-of-two scale, multiplied by its reciprocal, and another, divided), a pattern
    transform, falloff, fade, a shadowless light and one without highlights, PCF widths."""
    cases = []
    for kind in ("point", "directional"):
        for ks, shadows in ((0.0, True), (0.5, True), (0.0, False)):
            cases.append((kind, {"ks": ks}, {}, {"shadows": shadows}))
    cases += [("point", {"pattern": "checker", "scale": 0.5, "color2": (0.1, 0.2, 0.3)}, {},
               {}),
              ("point", {"pattern": "checker", "scale": 0.3}, {"falloff": "inverse_square"},
               {"pcf": 5}),
              ("directional", {"pattern": "checker", "scale": 0.25,
                               "pattern_matrix": (0.5, 0, 0.2, 0.1, 0, 1, 0, 0, 0, 0, 1, 0)},
               {}, {"pcf": 1}),
              ("point", {"ks": 0.3}, {"fade_distance": 3.0, "fade_power": 2.0}, {}),
              ("point", {"ks": 0.3}, {"shadows": False}, {}),
              ("directional", {"ks": 0.3}, {"shadows": False, "highlights": False}, {})]
    for kind, mat, light, opts in cases:
        sc = floor_scene(kind)
        sc.camera.width, sc.camera.height = 96, 72  # long runs on the floor, short on the ball
        for k, v in mat.items():
            setattr(sc.materials["f"], k, v)
        for k, v in light.items():
            setattr(sc.lights[0], k, v)
        sc.lights.append(m.Light(kind="directional", direction=(-0.3, -1.0, 0.2),
                                 color=(0.3, 0.2, 0.1)))
        lanes, pixels = _lanes_and_pixels(monkeypatch, sc, {"shadow_map_size": 256, **opts})
        _assert_same(lanes, pixels, (kind, mat, light, opts))
        assert np.count_nonzero(lanes[1]["id"] == 0) > 2000  # the floor is in view
        assert np.count_nonzero(lanes[1]["id"] == 1) > 200  # and the ball


def test_lanes_shade_textures_like_single_pixels(monkeypatch):
    from scanray.scene.load import load_scene

    sc = load_scene(Path(__file__).parents[2] / "examples" / "textured.toml")
    sc.camera.width, sc.camera.height = 96, 72
    lanes, pixels = _lanes_and_pixels(monkeypatch, sc, {"shadow_map_size": 128})
    _assert_same(lanes, pixels, "textured")


def test_pcf_bounds_answer_like_the_taps(monkeypatch):
    """A lookup the PCF bounds decide (every tap lit, or none) gives what the taps give: the
    same images with bounds that never decide, and the same fractions at random texels,
    clamped edges and thresholds equal to a stored key included."""
    import numba

    import scanray.raster.pipeline as pl
    from scanray.raster.shadowmap import pcf, pcf_bounds, pcf_taps

    for kind in ("point", "directional"):
        sc = floor_scene(kind)
        sc.camera.width, sc.camera.height = 96, 72
        pk = pack(sc)
        got = pl.render_raster(sc, pk, {"shadow_map_size": 256})
        with monkeypatch.context() as mp:
            def undecided(maps, r):
                b = pcf_bounds(maps, r)
                b[..., 0], b[..., 1] = -np.inf, np.inf
                return b
            mp.setattr(pl, "pcf_bounds", undecided)
            ref = pl.render_raster(sc, pk, {"shadow_map_size": 256})
        _assert_same(got, ref, kind)

    @numba.njit
    def both(mf, bf, u, v, kt, r, out):
        for i in range(u.shape[0]):
            out[i, 0] = pcf(mf, bf, u[i], v[i], kt[i], r)
            out[i, 1] = pcf_taps(mf, u[i], v[i], kt[i], r)

    rng = np.random.default_rng(7)
    n = 37  # odd: the last bounds block is cut by the edge
    maps = np.where(rng.random((1, n, n)) < 0.1, -np.inf,
                    np.round(rng.random((1, n, n)) * 4) / 4).astype(np.float32)
    u, v = rng.uniform(-2, n + 2, 20000), rng.uniform(-2, n + 2, 20000)
    kt = np.where(rng.random(20000) < 0.5, rng.choice([0.0, 0.25, 0.5, 1.0], 20000),
                  rng.uniform(-0.5, 1.5, 20000))
    for r in (0, 1, 2):
        bf = pcf_bounds(maps, r)
        out = np.empty((20000, 2))
        both(maps[0], bf[0], u, v, kt, r, out)
        assert np.array_equal(out[:, 0], out[:, 1]), r
        if r:
            assert 0.05 < np.mean((out[:, 1] > 0) & (out[:, 1] < 1)) < 0.95
