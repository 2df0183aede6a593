"""Animations: [animation] validation messages, the orbit and keyframe maths, frames through
the CLI, GIF / MP4 assembly."""

import math
import sys

import numpy as np
import pytest

from scanray.animation.spec import (
    camera_at,
    frame_job,
    frame_path,
    frame_pattern,
    parse,
    parse_frames,
    scene_at,
)
from scanray.cli import main
from scanray.errors import SceneError
from scanray.job import prepare
from scanray.scene.load import scene_from_dict
from scanray.scene.model import Transform

SCENE = {
    "camera": {"position": [0.0, 1.2, -6.0], "look_at": [0.0, 1.0, 0.0], "width": 32,
               "height": 24},
    "lights": [{"position": [3.0, 6.0, -4.0]}],
    "materials": {"red": {"color": [0.9, 0.2, 0.2]}},
    "objects": [{"kind": "plane"},
                {"kind": "sphere", "name": "ball", "material": "red", "center": [0, 1, 0],
                 "radius": 0.6},
                {"kind": "box", "name": "crate", "min": [1, 0, 1], "max": [1.5, 0.5, 1.5]}],
}

TOML = """
[camera]
position = [0.0, 1.2, -6.0]
look_at = [0.0, 1.0, 0.0]
width = 32
height = 24

[[lights]]
position = [3.0, 6.0, -4.0]

[[objects]]
kind = "plane"

[[objects]]
kind = "sphere"
name = "ball"
center = [0.0, 1.0, 0.0]
radius = 0.6

[animation]
frames = 4
fps = 10
orbit = { degrees = 60 }

[[animation.objects]]
name = "ball"
frame = 4
translate = [0.5, 0.3, 0.0]
"""


def scene_with(anim):
    return scene_from_dict({**SCENE, "animation": anim}, source="scene.toml")


@pytest.mark.parametrize("anim, message", [
    ({"frames": 0, "orbit": {}}, "animation.frames: must be >= 1, got 0"),
    ({"frames": 10, "orbit": {"radius": -1}}, "animation.orbit.radius: must be > 0, got -1"),
    ({"frames": 10, "fps": 0, "orbit": {}}, "animation.fps: must be > 0, got 0"),
    ({"orbit": {}}, "animation.frames: missing"),
    ({"frames": 10, "orbit": {"spin": 1}}, "animation.orbit.spin: unknown key"),
    ({"frames": 10, "bogus": 1}, "animation.bogus: unknown key"),
    ({"frames": 10}, "animation: nothing moves"),
    ({"frames": 10, "camera": [{"position": [0, 1, -5]}]}, "animation.camera[0].frame: missing"),
    ({"frames": 10, "camera": [{"frame": 11, "fov": 30}]},
     "animation.camera[0].frame: must be <= 10, got 11"),
    ({"camera": [{"frame": 2, "fov": 30}, {"frame": 2, "fov": 40}]},
     "animation.camera[1].frame: frame 2 is keyed twice"),
    ({"camera": [{"frame": 1}]}, "animation.camera[0]: a camera key needs"),
    ({"camera": [{"frame": 1, "fov": 200}]}, "animation.camera[0].fov: must be <= 179"),
    ({"frames": 10, "orbit": {}, "camera": [{"frame": 1, "position": [0, 1, -5]}]},
     "animation.camera[0].position: the orbit sets"),
    ({"objects": [{"name": "nope", "frame": 1, "translate": [0, 0, 0]}]},
     "animation.objects[0].name: no object named 'nope' (named objects: ball, crate)"),
    ({"objects": [{"name": "ball", "frame": 1, "scale": [1, 2, 1]}]},
     "animation.objects[0].scale: a sphere takes a uniform scale only"),
    ({"objects": [{"name": "crate", "frame": 1, "scale": 0}]},
     "animation.objects[0].scale: must be > 0"),
    ({"objects": [{"name": "crate", "frame": 1, "translate": [0, 0]}]},
     "animation.objects[0].translate: expected a list of 3 numbers"),
])
def test_validation_names_the_field(anim, message):
    with pytest.raises(SceneError) as e:
        parse(scene_with(anim))
    assert str(e.value).startswith("scene.toml: " + message), str(e.value)


def test_orbit_defaults_start_at_the_scene_camera():
    sc = scene_with({"frames": 4, "orbit": {}})
    anim = parse(sc)
    c1 = camera_at(anim, sc.camera, 1)
    assert np.allclose(c1.position, sc.camera.position) and c1.look_at == (0.0, 1.0, 0.0)
    c2 = camera_at(anim, sc.camera, 2)  # a quarter turn: from -z round to +x
    assert np.allclose(c2.position, (6.0, 1.2, 0.0))
    for f in range(1, 5):
        p = np.subtract(camera_at(anim, sc.camera, f).position, (0.0, 1.0, 0.0))
        assert math.isclose(math.hypot(p[0], p[2]), 6.0) and math.isclose(p[1], 0.2)


def test_orbit_explicit():
    sc = scene_with({"frames": 8, "orbit": {"center": [1, 0, 1], "radius": 2, "height": 3,
                                            "start": 90, "degrees": 180}})
    c = camera_at(parse(sc), sc.camera, 5)  # 90 + 180 * 4/8 = 180 degrees
    assert np.allclose(c.position, (1.0, 3.0, 3.0)) and c.look_at == (1.0, 0.0, 1.0)


def test_keys_interpolate_linearly_and_hold_outside():
    sc = scene_with({"frames": 9, "camera": [
        {"frame": 3, "position": [0, 1, -6], "fov": 30},
        {"frame": 7, "position": [4, 3, -2], "fov": 50}]})
    anim = parse(sc)
    assert camera_at(anim, sc.camera, 5).position == (2.0, 2.0, -4.0)
    assert camera_at(anim, sc.camera, 5).fov == 40.0
    assert camera_at(anim, sc.camera, 1).position == (0.0, 1.0, -6.0)
    assert camera_at(anim, sc.camera, 9).fov == 50.0
    assert camera_at(anim, sc.camera, 5).look_at == sc.camera.look_at  # not keyed: the scene's
    assert not anim.moves_objects


def test_frames_default_to_the_last_key():
    anim = parse(scene_with({"objects": [{"name": "crate", "frame": 12, "rotate": [0, 90, 0]}]}))
    assert anim.frames == 12 and anim.fps == 24.0 and anim.moves_objects


def test_moving_object_frame_equals_the_static_scene():
    """Frame 3 of a keyed ball renders exactly as a still scene with the ball's transform set
    to the interpolated value by hand."""
    sc = scene_with({"frames": 5, "objects": [
        {"name": "ball", "frame": 1, "translate": [0, 0, 0], "scale": 1},
        {"name": "ball", "frame": 5, "translate": [1, 0.4, 0], "scale": 0.5}]})
    anim = parse(sc)
    base = prepare(sc)
    job = frame_job(base, anim, 3, {})
    img, aov = job.new_buffers()
    job.run_tiles(job.tiles, img, aov)
    still = scene_from_dict(SCENE, source="still")
    still.objects[1].transform = Transform(scale=(0.75, 0.75, 0.75),
                                           translate=(0.5, 0.2, 0.0))
    ref_job = prepare(still)
    ref, ref_aov = ref_job.new_buffers()
    ref_job.run_tiles(ref_job.tiles, ref, ref_aov)
    assert np.array_equal(img, ref)
    first = frame_job(base, anim, 1, {})
    i1, a1 = first.new_buffers()
    first.run_tiles(first.tiles, i1, a1)
    assert not np.array_equal(i1, img)
    assert scene_at(sc, anim, 3).objects[2] is sc.objects[2]  # unkeyed objects are shared


def test_frame_numbers_and_names():
    assert parse_frames("1-5", 10) == [1, 2, 3, 4, 5]
    assert parse_frames("1-9:4, 10", 10) == [1, 5, 9, 10]
    assert parse_frames(None, 3) == [1, 2, 3]
    for bad in ("0-3", "5-2", "11", "a-b", "1-3:0"):
        with pytest.raises(SceneError, match="--frames"):
            parse_frames(bad, 10)
    assert frame_path("out/frame_####.png", 7).as_posix() == "out/frame_0007.png"
    assert frame_path(frame_pattern("out/render.png"), 12).as_posix() == "out/render_0012.png"
    with pytest.raises(SceneError, match="one run of #"):
        frame_pattern("f_##_##.png")


def test_cli_frames_gif_and_checkpoint(tmp_path, capsys):
    iio = pytest.importorskip("imageio.v3")

    (tmp_path / "anim.toml").write_text(TOML)
    scene = str(tmp_path / "anim.toml")
    ck = str(tmp_path / "ck")
    cmd = ["render", scene, "--quiet", "--checkpoint", ck]
    assert main([*cmd, "--frames", "1-3", "-o", str(tmp_path / "f_##.npy"),
                 "--gif", str(tmp_path / "a.gif")]) == 0
    frames = [np.load(tmp_path / f"f_0{k}.npy") for k in (1, 2, 3)]
    assert not np.array_equal(frames[0], frames[2])
    gif = iio.imread(tmp_path / "a.gif", index=None)
    assert gif.shape == (3, 24, 32, 3)
    # a rerun reads the frames back from the checkpoint, bit for bit
    assert main([*cmd, "--frames", "1-3", "-o", str(tmp_path / "g_##.npy")]) == 0
    for k in (1, 2, 3):
        assert np.array_equal(np.load(tmp_path / f"g_0{k}.npy"), frames[k - 1])
    # a changed orbit keeps frame 1 (where the orbit starts) and refuses frame 2
    (tmp_path / "anim.toml").write_text(TOML.replace("degrees = 60", "degrees = 90"))
    assert main([*cmd, "--frames", "1-3", "-o", str(tmp_path / "h_##.npy")]) == 2
    err = capsys.readouterr().err
    assert "frame_0002: checkpoint belongs to another render (camera changed)" in err


def test_cli_without_animation_table(tmp_path, capsys):
    assert main(["render", "--frames", "1-2", "-o", str(tmp_path / "f.png"), "--quiet"]) == 2
    assert "animation: the scene has no [animation] table" in capsys.readouterr().err


def test_mp4_needs_imageio_ffmpeg(tmp_path, monkeypatch):
    pytest.importorskip("imageio")
    from scanray.animation.video import check_output

    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    with pytest.raises(SceneError, match=r"needs the imageio-ffmpeg package \(pip install"):
        check_output(tmp_path / "a.mp4")
    with pytest.raises(SceneError, match="--gif writes .gif files"):
        check_output(tmp_path / "a.mp4", "--gif")
    with pytest.raises(SceneError, match="unknown animation format '.png'"):
        check_output(tmp_path / "a.png")


def test_cli_mp4(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    import imageio.v2 as iio2

    (tmp_path / "anim.toml").write_text(TOML)
    out = tmp_path / "a.mp4"
    assert main(["render", str(tmp_path / "anim.toml"), "-o", str(tmp_path / "f_#.png"),
                 "--video", str(out), "--quiet"]) == 0
    r = iio2.get_reader(out)
    assert r.count_frames() == 4 and r.get_meta_data()["fps"] == 10.0
    assert r.get_data(0).shape == (24, 32, 3)
    r.close()
    assert not list(tmp_path.glob(".a.mp4.*"))  # written to a temp name, then renamed
