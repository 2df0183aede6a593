"""Raster animations that move only the camera share one scanray.Renderer: each frame is
that Renderer's image at the frame's camera."""

import numpy as np

from scanray.animation.frames import render_animation
from scanray.animation.spec import camera_at, parse
from scanray.renderer import Renderer
from scanray.scene.load import scene_from_dict

SCENE = {
    "camera": {"position": [0.0, 1.2, -6.0], "look_at": [0.0, 1.0, 0.0], "width": 32,
               "height": 24},
    "lights": [{"kind": "point", "position": [3.0, 6.0, -4.0]}],
    "materials": {"red": {"color": [0.9, 0.2, 0.2]}},
    "objects": [{"kind": "plane"},
                {"kind": "box", "name": "crate", "material": "red", "min": [-0.5, 0, -0.5],
                 "max": [0.5, 1.0, 0.5]}],
    "animation": {"frames": 3, "orbit": {"degrees": 90}},
}


def test_camera_only_raster_frames_share_a_renderer(tmp_path):
    scene = scene_from_dict(SCENE, source="scene.toml")
    got = {}
    s = render_animation(scene, {"renderer": "raster"}, parse(scene), [1, 2, 3],
                         str(tmp_path / "f_#.png"), lambda p, r: got.setdefault(p.name, r))
    assert s["frames"] == 3 and len(got) == 3
    r = Renderer(scene, renderer="raster")
    anim = parse(scene)
    images = [got[f"f_{f}.png"].image for f in (1, 2, 3)]
    for f, img in zip((1, 2, 3), images, strict=True):
        assert np.array_equal(img, r.render(camera=camera_at(anim, scene.camera, f)).image)
    assert not np.array_equal(images[0], images[2])
