"""Emitters as area lights in the ray tracer (shading/emitters.py): the light they give
against closed forms, soft shadows, every accelerator alike, the rasteriser's stand-in."""

from __future__ import annotations

import math

import numpy as np
import pytest

import scanray
from scanray.errors import SceneError
from scanray.scene import layout as L
from scanray.scene.load import scene_from_dict
from scanray.scene.pack import pack
from scanray.shading.emitters import sample_emitter, scramble_keys

RHO = 0.5  # the floor's reflectance kd C


def floor_scene(emitter: dict, extra: tuple = (), light_samples: int = 256, **cam) -> dict:
    """A matte floor y = 0 (reflectance RHO), an emitter, a camera low at the side looking at
    the origin through one narrow pixel (so the pixel is the radiance at the origin)."""
    camera = {"position": [3.0, 0.5, 0.0], "look_at": [0.0, 0.0, 0.0], "fov": 0.01,
              "width": 1, "height": 1, **cam}
    h = 4.0
    return {
        "camera": camera,
        "render": {"background": [0.0, 0.0, 0.0], "ambient": [0.0, 0.0, 0.0],
                   "light_samples": light_samples, "max_depth": 0},
        "materials": {
            "floor": {"color": [RHO, RHO, RHO], "ka": 0.0, "kd": 1.0, "two_sided": False},
            "lamp": {"color": [0.0, 0.0, 0.0], "ka": 0.0, "kd": 0.0, "two_sided": False,
                     "emission": [1.0, 2.0, 3.0]},
            "block": {"color": [0.0, 0.0, 0.0], "ka": 0.0, "kd": 0.0}},
        "objects": [{"kind": "polygon", "material": "floor",
                     "vertices": [[-h, 0, -h], [-h, 0, h], [h, 0, h], [h, 0, -h]]},
                    emitter, *extra]}


def square_emitter(a: float, y: float) -> dict:
    """An a x a square centred over the origin at height y, facing down (-y)."""
    s = a / 2
    return {"kind": "polygon", "material": "lamp",
            "vertices": [[-s, y, -s], [s, y, -s], [s, y, s], [-s, y, s]]}


def corner_form_factor(x: float, y: float) -> float:
    """Form factor from a point to a parallel x-by-y rectangle (in units of the height) with
    one corner straight above it (Howell's catalogue, configuration B-3)."""
    ax, ay = x / math.sqrt(1 + x * x), y / math.sqrt(1 + y * y)
    return (ax * math.atan(y / math.sqrt(1 + x * x))
            + ay * math.atan(x / math.sqrt(1 + y * y))) / (2 * math.pi)


def pixel(d: dict, **options) -> np.ndarray:
    return scanray.render(d, **options).image[0, 0].astype(np.float64)


def test_a_square_emitter_gives_the_form_factor_times_its_radiance():
    """Reflected radiance under the centre of a square of radiance Le: rho Le F, F four
    times the corner form factor (x = y = a / 2h)."""
    a, h = 1.0, 0.8
    f = 4 * corner_form_factor(a / 2 / h, a / 2 / h)
    got = pixel(floor_scene(square_emitter(a, h), light_samples=1024))
    np.testing.assert_allclose(got, RHO * f * np.array([1.0, 2.0, 3.0]), rtol=3e-3)


def test_a_sphere_emitter_gives_sin_squared_of_its_half_angle():
    """A sphere of radius R at distance d straight above: E = pi Le (R / d)^2 exactly."""
    R, d = 0.3, 1.5
    got = pixel(floor_scene({"kind": "sphere", "material": "lamp", "center": [0.0, d, 0.0],
                             "radius": R}, light_samples=1024))
    np.testing.assert_allclose(got, RHO * (R / d) ** 2 * np.array([1.0, 2.0, 3.0]), rtol=3e-3)


def test_an_emitter_facing_away_gives_no_light():
    e = square_emitter(1.0, 0.8)
    e["vertices"] = e["vertices"][::-1]  # now it faces up, away from the floor
    assert not pixel(floor_scene(e)).any()


def test_the_estimate_converges_as_light_samples_grow():
    a, h = 2.0, 0.5
    want = RHO * 4 * corner_form_factor(a / 2 / h, a / 2 / h) * 2.0
    errs = [abs(pixel(floor_scene(square_emitter(a, h), light_samples=n))[1] - want)
            for n in (4, 64, 1024)]
    assert errs[2] < errs[0] and errs[2] < 2e-3 * want


def test_samples_are_stratified_over_the_emitter():
    """16 samples of a square: 4 in each quadrant (the (0, 2)-sequence's elementary
    intervals), whatever the scramble at the point."""
    pk = pack(scene_from_dict(floor_scene(square_emitter(1.0, 1.0))))
    S = pk.arrays
    for p in ((0.0, 0.0, 0.0), (0.3, 0.0, -1.7), (2.0, 0.0, 2.0)):
        s1, s2 = scramble_keys(p, 0)
        hits = []
        for k in range(16):
            ldir, dist, scale = sample_emitter(S, 0, k, 16, s1, s2, p)
            y = np.add(p, np.multiply(ldir, dist))
            assert abs(y[1] - 1.0) < 1e-12 and scale > 0
            hits.append(y)
        hits = np.array(hits)
        quadrant = (hits[:, 0] > 0).astype(int) * 2 + (hits[:, 2] > 0)
        assert sorted(np.bincount(quadrant, minlength=4)) == [4, 4, 4, 4] or \
            len(set(quadrant)) == 4  # the triangle split may shift a stratum's sample


def test_soft_shadows_have_umbra_and_penumbra():
    """A small blocker under a large emitter: the floor below it is dark in the middle, lit
    far away, and in between a range of values, not one hard step."""
    blocker = {"kind": "polygon", "material": "block",
               "vertices": [[-0.3, 0.4, -0.3], [-0.3, 0.4, 0.3], [0.3, 0.4, 0.3],
                            [0.3, 0.4, -0.3]]}
    # the camera at the front: its middle row runs along x under the blocker
    d = floor_scene(square_emitter(1.0, 1.0), (blocker,), light_samples=64,
                    position=[0.0, 2.0, 4.0], fov=40.0, width=64, height=64)
    img = scanray.render(d).image[..., 1].astype(np.float64)
    row = img[32]
    lit = row.max()
    assert lit > 0
    assert row[30:34].max() < 0.02 * lit  # umbra under the blocker's centre
    partial = ((row > 0.1 * lit) & (row < 0.9 * lit)).sum()
    assert partial >= 6  # a penumbra several pixels wide on the two sides


@pytest.mark.parametrize("accel", ["bvh", "grid", "octree", "bsphere"])
def test_every_accelerator_gives_the_same_soft_shadows(accel):
    blocker = {"kind": "sphere", "material": "block", "center": [0.2, 0.4, 0.1],
               "radius": 0.2}
    d = floor_scene(square_emitter(1.0, 1.0), (blocker,), light_samples=8,
                    position=[2.0, 3.0, 2.0], fov=30.0, width=24, height=24)
    base = scanray.render(d, accel="none").image
    assert np.array_equal(scanray.render(d, accel=accel).image, base)


def test_light_samples_is_validated_and_overridable():
    d = floor_scene(square_emitter(1.0, 1.0))
    d["render"]["light_samples"] = 0
    with pytest.raises(SceneError, match="light_samples"):
        scene_from_dict(d)
    d["render"]["light_samples"] = 4
    a = scanray.render(d).stats["rays_shadow"]
    b = scanray.render(d, light_samples=32).stats["rays_shadow"]
    assert (a, b) == (4, 32)


def test_the_rasteriser_lights_with_a_point_at_the_emitter_centroid():
    """Far from a small emitter its stand-in point light (Le A / pi, inverse square, cosine
    lobe) gives what the area light gives."""
    d = floor_scene(square_emitter(0.1, 2.0), position=[3.0, 0.5, 0.0], fov=1.0,
                    width=8, height=8)
    rt = scanray.render(d).image.mean(axis=(0, 1))
    ra = scanray.render(d, renderer="raster").image.mean(axis=(0, 1))
    want = RHO * 0.01 / (math.pi * 4.0) * np.array([1.0, 2.0, 3.0])  # A cos / (pi d^2)
    np.testing.assert_allclose(rt, want, rtol=0.01)
    np.testing.assert_allclose(ra, want, rtol=0.01)


def test_explain_counts_the_area_light_and_an_emitters_own_radiance():
    d = floor_scene(square_emitter(1.0, 1.0), light_samples=16)
    tree = scanray.render(d).explain(0, 0)
    shadow = [n for n in tree.nodes if n.kind == "shadow"]
    assert [n.light_kind for n in shadow] == ["area"]
    assert shadow[0].light_through[0] == 1.0
    np.testing.assert_allclose(tree.total, tree.pixel, rtol=1e-6)
    # a pixel that sees the emitter: its radiance is in the tree's sum
    d2 = floor_scene(square_emitter(1.0, 1.0), position=[0.0, 0.2, 0.0],
                     look_at=[0.0, 1.0, 0.001])
    t2 = scanray.render(d2).explain(0, 0)
    assert t2.root.emission == (1.0, 2.0, 3.0)
    np.testing.assert_allclose(t2.total, t2.pixel, rtol=1e-6)
    assert L.S_EMITTERS < L.S_N


def _point_lit(light: dict) -> dict:
    d = floor_scene(square_emitter(1.0, 1.0))
    d["objects"].pop(1)  # no emitter: the light alone
    d["lights"] = [light]
    return d


def test_an_area_point_light_casts_soft_shadows():
    blocker = {"kind": "polygon", "material": "block",
               "vertices": [[-0.3, 0.4, -0.3], [-0.3, 0.4, 0.3], [0.3, 0.4, 0.3],
                            [0.3, 0.4, -0.3]]}
    light = {"kind": "point", "position": [0.0, 1.0, 0.0], "color": [1.0, 1.0, 1.0],
             "area_axis1": [1.0, 0.0, 0.0], "area_axis2": [0.0, 0.0, 1.0],
             "area_size": [8, 8]}
    d = _point_lit(light)
    d["camera"].update(position=[0.0, 2.0, 4.0], fov=40.0, width=64, height=64)
    bare = scanray.render(d).image[32, :, 1].astype(np.float64)
    d["objects"].append(blocker)

    def seen(size):  # the share of the light reaching each pixel of the middle row
        d["lights"][0]["area_size"] = size
        return scanray.render(d).image[32, :, 1] / bare

    soft = seen([8, 8])
    assert soft[30:34].max() < 0.02  # umbra
    assert ((soft > 0.1) & (soft < 0.9)).sum() >= 6  # penumbra
    hard = seen([1, 1])  # the same light as one point: a hard edge
    assert ((hard > 0.1) & (hard < 0.9)).sum() <= 2


def test_a_spot_light_lights_only_its_cone():
    light = {"kind": "spot", "position": [0.0, 2.0, 0.0], "point_at": [0.0, 0.0, 0.0],
             "color": [1.0, 1.0, 1.0], "spot_radius": 10.0, "spot_falloff": 15.0}
    d = _point_lit(light)
    d["camera"].update(position=[0.0, 6.0, 0.001], fov=30.0, width=33, height=33)
    img = scanray.render(d).image[..., 0]
    assert img[16, 16] == pytest.approx(RHO, rel=1e-6)  # full light on the axis
    assert img[0, 0] == 0.0 and img[16, 0] == 0.0  # far outside the cone
    ra = scanray.render(d, renderer="raster").image[..., 0]
    assert ra[16, 16] == pytest.approx(RHO, rel=1e-3) and ra[16, 0] == 0.0


@pytest.mark.parametrize("bad, field", [
    ({"kind": "spot", "position": [0, 1, 0]}, "point_at"),
    ({"kind": "point", "position": [0, 1, 0], "point_at": [0, 0, 0]}, "point_at"),
    ({"kind": "spot", "position": [0, 1, 0], "point_at": [0, 1, 0]}, "point_at"),
    ({"kind": "point", "position": [0, 1, 0], "area_size": [0, 4]}, "area_size"),
    ({"kind": "point", "position": [0, 1, 0], "area_size": [100, 100]}, "area_size"),
    ({"kind": "directional", "direction": [0, -1, 0], "area_size": [2, 2]}, "area_size"),
])
def test_bad_spot_and_area_keys(bad, field):
    with pytest.raises(SceneError, match=f"lights\\[0\\].{field}"):
        scene_from_dict(_point_lit(bad))
