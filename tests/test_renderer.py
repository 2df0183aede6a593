"""scanray.Renderer: kept state gives scanray.render's pixels from any camera, and what does
not depend on the camera (accelerators, the raster soup, shadow maps) is made once."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import scanray
from scanray.errors import SceneError
from scanray.renderer import KINDS, Renderer, as_camera_dict

SMALL = {"width": 64, "height": 48}
MOVED = {"position": [2.5, 1.8, -5.0], "look_at": [0.2, 0.8, 0.0]}


def _scene_with(camera: dict):
    sc = scanray.load_scene(None)
    cam = dataclasses.replace(sc.camera, position=tuple(camera["position"]),
                              look_at=tuple(camera["look_at"]))
    return dataclasses.replace(sc, camera=cam)


@pytest.fixture(scope="module")
def raster():
    return Renderer(None, renderer="raster", **SMALL)


def test_kinds_are_a_dispatch():
    assert {"raytrace", "raster"} <= set(KINDS)


def test_raytrace_any_camera_equals_render():
    r = Renderer(None, spp=2, **SMALL)
    assert np.array_equal(r.render().image, scanray.render(spp=2, **SMALL).image)
    moved = r.render(camera=MOVED)
    assert np.array_equal(moved.image, scanray.render(_scene_with(MOVED), spp=2, **SMALL).image)
    assert moved.stats["rays_total"] > 0 and moved.job.scene.camera.position == (2.5, 1.8, -5.0)
    # overrides per render; the accelerator is built once per kind
    a = r.render(max_depth=1, accel="grid")
    assert a.stats["accel"] == "grid"
    r.render(accel="grid", width=32, height=24)
    assert len(r._accels) == 2


def test_raster_kept_state(raster):
    first = raster.render()
    assert np.array_equal(first.image, scanray.render(renderer="raster", **SMALL).image)
    moved = raster.render(camera=MOVED)
    again = raster.render()
    assert np.array_equal(again.image, first.image)  # the kept buffers are not disturbed
    assert not np.array_equal(moved.image, first.image)
    # one tessellation and one set of shadow maps served all three frames
    (prep,) = raster._raster.values()
    assert len(prep.kept) == 1 and again.stats["shadow_maps"] >= 1
    assert again.stats["t_shadow"] < first.stats["t_frame"]
    # and the maps' PCF bounds, made once for the PCF width and kept beside them
    (sm, biases, _), = prep.kept.values()
    bounds = biases[("bounds", 1)]
    assert again.stats["shadow_bounds_bytes"] == bounds.nbytes == sm.maps.nbytes // 2
    raster.render(camera=MOVED)
    assert biases[("bounds", 1)] is bounds
    raster.render(pcf=5)
    assert ("bounds", 2) in biases
    off = raster.render(shadows=False)
    assert len(prep.kept) == 2 and not np.array_equal(off.image, first.image)


def test_frames_reuse_buffers_only_when_let_go(raster):
    """A frame the caller keeps is never drawn over; one it lets go lends its memory to a
    later frame (FrameBuffers), with the pixels that frame should have."""
    from scanray.renderer import FrameBuffers

    ref = raster.render(camera=MOVED, image_only=True).image.copy()
    kept = raster.render(image_only=True)
    before = kept.image.copy()
    addr = raster.render(camera=MOVED, image_only=True).image.ctypes.data  # let go at once
    again = raster.render(camera=MOVED, image_only=True)
    assert again.image.ctypes.data == addr and np.array_equal(again.image, ref)
    assert np.array_equal(kept.image, before)  # held throughout: untouched
    view = again.image[::2]  # a view holds its base too
    del again
    third = raster.render(image_only=True)
    assert not np.shares_memory(third.image, view)
    pool = FrameBuffers()
    a = pool((4, 4), np.float32)
    b = pool((4, 4), np.float32)  # a is held here: another array
    assert a is not b
    addr = a.ctypes.data
    del a
    assert pool((4, 4), np.float32).ctypes.data == addr  # let go: handed out again
    assert pool((4, 4), np.float64) is not b  # per dtype


def test_raster_moving_camera_close_to_a_fresh_render(raster):
    """From another eye only the sphere levels of detail and the shadow maps' depth range
    (made for the scene camera's eye) differ from a render made for that eye."""
    got = raster.render(camera=MOVED).image
    ref = scanray.render(_scene_with(MOVED), renderer="raster", **SMALL).image
    off = np.abs(got - ref).max(axis=2) > 2 / 255
    assert off.mean() < 0.01


def test_camera_dict_and_sizes(raster):
    cam = {**as_camera_dict(raster.scene.camera), "width": 40, "height": 30}
    assert raster.render(camera=cam).image.shape == (30, 40, 3)
    assert raster.render(camera=cam, width=20, height=10).image.shape == (10, 20, 3)
    with pytest.raises(SceneError, match="fov"):
        raster.render(camera={"fov": 500})
    with pytest.raises(SceneError, match="look_at"):
        raster.render(camera={"position": [0, 1, 0], "look_at": [0, 1, 0]})
    with pytest.raises(SceneError):
        raster.render(renderer="nope")
