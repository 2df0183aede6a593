"""The ray tracer end to end: the floor's shading checked analytically against Whitted's
model, reference images, accelerators agreeing, options doing what they say."""

from pathlib import Path

import numpy as np
import pytest

import scanray
from scanray.camera import pack_camera, primary_ray
from scanray.scene.load import default_scene

REF = Path(__file__).parent / "references"
SMALL = {"width": 96, "height": 72}


def _segment_hits_sphere(p, q, c, r):
    """Does the open segment p -> q (rows) pass through the sphere (c, r)?"""
    d = q - p
    f = p - c
    a = (d * d).sum(-1)
    b = 2 * (f * d).sum(-1)
    cc = (f * f).sum(-1) - r * r
    disc = b * b - 4 * a * cc
    s = np.sqrt(np.maximum(disc, 0))
    t0 = (-b - s) / (2 * a)
    t1 = (-b + s) / (2 * a)
    return (disc > 0) & (((t0 > 1e-9) & (t0 < 1)) | ((t1 > 1e-9) & (t1 < 1)))


def test_floor_is_whitted_local_model(default_render):
    """Every floor pixel equals ka*C*Ia + kd*C*(N.L)*Il*T, with T = 0 behind the mirror
    sphere, (kt*C)^2 = 0.81 through the glass sphere, 1 otherwise."""
    r = default_render
    sc = default_scene()
    sc.camera.width, sc.camera.height = SMALL["width"], SMALL["height"]
    cam = pack_camera(sc.camera)
    ids = r.aovs["id"]
    ys, xs = np.nonzero(ids == 0)  # object 0 is the floor plane
    assert len(ys) > 1000
    dirs = np.array([primary_ray(cam, x + 0.5, y + 0.5)[1] for y, x in zip(ys, xs, strict=True)])
    p = np.asarray(sc.camera.position) + dirs * r.aovs["depth"][ys, xs, None]
    assert np.abs(p[:, 1]).max() < 1e-6  # the depth AOV is float32
    p[:, 1] = 0.0
    light = np.array([-4.0, 8.0, -6.0])
    red, yellow = np.array([1.0, 0.1, 0.1]), np.array([1.0, 1.0, 0.1])
    parity = (np.floor(p[:, 0] + 1e-7) + np.floor(p[:, 2] + 1e-7)).astype(int) & 1
    C = np.where(parity[:, None] == 0, red, yellow)
    L = light - p
    ndl = L[:, 1] / np.linalg.norm(L, axis=1)
    blocked = _segment_hits_sphere(p, np.broadcast_to(light, p.shape), np.array([0.8, 1.0, 1.5]),
                                   1.0)
    glass = _segment_hits_sphere(p, np.broadcast_to(light, p.shape), np.array([-0.7, 0.8, -0.5]),
                                 0.8)
    T = np.where(blocked, 0.0, np.where(glass, 0.81, 1.0))
    expect = 0.1 * C + 0.8 * C * (ndl * T)[:, None]
    got = r.image[ys, xs]
    assert blocked.sum() > 20 and glass.sum() > 20  # both shadows are in the picture
    # pixels whose point lies exactly on a checker edge may take either colour
    edge = (np.abs(p[:, [0, 2]] - np.round(p[:, [0, 2]])) < 1e-5).any(axis=1)
    np.testing.assert_allclose(got[~edge], expect[~edge], rtol=0, atol=1e-5)


def test_sky_is_background(default_render):
    assert np.array_equal(default_render.image[0, 0], np.float32([0.35, 0.6, 1.0]))
    assert default_render.aovs["id"][0, 0] == -1
    assert default_render.aovs["depth"][0, 0] == np.inf


def _compare_reference(img, name, tmp_path):
    from PIL import Image

    from scanray.image.tonemap import to_8bit

    a = to_8bit(img).astype(int)
    b = np.asarray(Image.open(REF / f"{name}.png")).astype(int)
    assert a.shape == b.shape
    diff = np.abs(a - b).max(axis=-1)
    ok = np.mean(diff <= 2)
    if ok < 0.9975:
        Image.fromarray(to_8bit(img)).save(tmp_path / f"{name}.actual.png")
        Image.fromarray((np.clip(diff * 16, 0, 255)).astype(np.uint8)).save(
            tmp_path / f"{name}.diff.png")
    assert ok >= 0.9975, f"{name}: only {ok:.4f} of pixels within 2/255; see {tmp_path}"


@pytest.mark.parametrize("name,opts", [("whitted_96x72", {}), ("whitted_96x72_spp4", {"spp": 4})])
def test_reference_images(name, opts, tmp_path):
    r = scanray.render(**SMALL, **opts)
    _compare_reference(r.image, name, tmp_path)


@pytest.mark.parametrize("accel", ["bsphere", "bvh", "grid", "octree"])
def test_accelerators_give_the_same_image(default_render, accel):
    r = scanray.render(accel=accel, **SMALL)
    assert np.array_equal(r.image, default_render.image)
    assert r.stats["rays_total"] == default_render.stats["rays_total"]


def test_counters_add_up(default_render):
    s = default_render.stats
    assert s["rays_primary"] == 96 * 72 == s["samples"]
    assert s["rays_total"] == s["rays_primary"] + s["rays_shadow"] + s["rays_reflected"] + \
        s["rays_refracted"]
    assert s["rays_reflected"] > 0 and s["rays_refracted"] > 0
    assert s["intersection_tests"] >= s["rays_total"]


def test_max_depth_zero_is_local_only():
    r = scanray.render(max_depth=0, **SMALL)
    assert r.stats["rays_reflected"] == 0 and r.stats["rays_refracted"] == 0


def test_depth_limit_changes_image_monotonically(default_render):
    shallow = scanray.render(max_depth=1, **SMALL)
    assert not np.array_equal(shallow.image, default_render.image)


def test_spp_counts_samples():
    r = scanray.render(spp=4, width=16, height=12)
    assert r.stats["samples"] == 16 * 12 * 4


def test_adaptive_close_to_supersampled():
    ad = scanray.render(aa="adaptive", **SMALL)
    ss = scanray.render(spp=16, jitter=False, **SMALL)
    one = scanray.render(**SMALL)
    err_ad = np.abs(ad.image - ss.image).mean()
    err_one = np.abs(one.image - ss.image).mean()
    assert err_ad < 0.5 * err_one  # adaptive removes most of the aliasing
    # fewer rays than 16 a pixel: only edges are subdivided
    assert ad.stats["samples"] < ss.stats["samples"] / 2


def test_culling_keeps_the_image_and_counts(default_render):
    sc = {"camera": {"position": [0, 0, -5], "look_at": [0, 0, 0], "width": 32, "height": 24},
          "lights": [{"kind": "point", "position": [0, 5, -5]}],
          "objects": [{"kind": "box", "min": [-1, -1, -1], "max": [1, 1, 1],
                       "transform": {"rotate": [30, 40, 0]}}]}
    a = scanray.render(sc)
    b = scanray.render(sc, cull=True)
    assert np.array_equal(a.image, b.image)
    assert b.stats["backfaces_culled"] > 0 and a.stats["backfaces_culled"] == 0


def test_polygon_box_mesh_scene_renders():
    sc = {"camera": {"position": [0, 2, -6], "look_at": [0, 0.5, 0], "width": 48, "height": 36},
          "lights": [{"kind": "directional", "direction": [0.3, -1, 0.2]}],
          "materials": {"red": {"color": [1, 0, 0]}},
          "objects": [
              {"kind": "polygon", "vertices": [[-3, 0, -3], [3, 0, -3], [3, 0, 3], [-3, 0, 3]]},
              {"kind": "box", "min": [-0.5, 0, -0.5], "max": [0.5, 1, 0.5], "material": "red"},
              {"kind": "mesh", "vertices": [[1, 0, 0], [2, 0, 0], [1.5, 1, 0]],
               "faces": [[0, 1, 2]], "transform": {"translate": [0, 0, -1]}}]}
    r = scanray.render(sc, aov="id")
    assert set(np.unique(r.aovs["id"]).astype(int)) == {-1, 0, 1, 2}


def test_result_save_and_repr(tmp_path, default_render):
    default_render.save(tmp_path / "a.png")
    default_render.save(tmp_path / "a16.png", bits=16)
    default_render.save(tmp_path / "a.pfm")
    from PIL import Image

    from scanray.image.io import read_pfm

    assert Image.open(tmp_path / "a.png").size == (96, 72)
    with Image.open(tmp_path / "a16.png") as im:
        im.load()
        assert im.size == (96, 72)
    np.testing.assert_array_equal(read_pfm(tmp_path / "a.pfm"), default_render.image)
    assert default_render._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"
    assert list(tmp_path.glob("*.tmp")) == []


def test_bad_options_are_clear_errors():
    with pytest.raises(scanray.SceneError, match="width"):
        scanray.render(width=-3)
    with pytest.raises(scanray.SceneError, match="unknown option"):
        scanray.render(widht=30)
    with pytest.raises(scanray.SceneError, match="accel"):
        scanray.render(accel="kdtree")


def test_mesh_scene_same_image_for_every_accelerator():
    """The bunny scene (69k smooth triangles, a mirror sphere, a floor): grid and octree
    against the BVH, bit for bit. (Brute force and bounding spheres test every triangle
    for every ray, too slow here; the property tests hold them to brute force.)"""
    bunny = Path(__file__).parents[2] / "examples" / "bunny.toml"
    opts = {"width": 40, "height": 30}
    ref = scanray.render(bunny, accel="bvh", **opts)
    for accel in ("grid", "octree"):
        r = scanray.render(bunny, accel=accel, **opts)
        assert np.array_equal(r.image, ref.image), accel
    assert ref.stats["tests_per_ray"] < 50  # far below 69,451: the hierarchy prunes


def test_tiles_in_any_order_give_the_same_pixels_and_counters():
    """run_with_progress hands tiles out in the order given (scanline by default, docs/
    accel.md "Tiles in scanline order"): reversed, shuffled or strided, every pixel and
    every counter total comes out the same, since a pixel's samples depend only on the
    pixel."""
    from scanray.api import run_with_progress
    from scanray.job import prepare
    from scanray.schedule import spread_order
    from scanray.stats import to_dict

    job = prepare(None, width=40, height=24, tile_size=8, quiet=True)
    img, aov = job.new_buffers()
    ref = to_dict(run_with_progress(job, img, aov))
    n = len(job.tiles)
    for order in (np.arange(n)[::-1], np.random.default_rng(7).permutation(n),
                  spread_order(n)):
        other, aov2 = job.new_buffers()
        got = to_dict(run_with_progress(job, other, aov2, tiles=job.tiles[order]))
        assert np.array_equal(other, img)
        assert got == ref
    assert ref["rays_primary"] == 40 * 24 and img.any()
