"""The built-in scenes: Whitted's (1980) mirror and glass spheres over a checkerboard."""

from __future__ import annotations

from scanray.scene import model as m

DEFAULT_SCENE = {
    "camera": {"position": [0.0, 1.2, -6.0], "look_at": [0.0, 1.0, 0.0], "up": [0.0, 1.0, 0.0],
               "fov": 45.0, "width": 640, "height": 480},
    "render": {"max_depth": 5, "background": [0.35, 0.6, 1.0], "ambient": [1.0, 1.0, 1.0]},
    "lights": [{"kind": "point", "position": [-4.0, 8.0, -6.0], "color": [1.0, 1.0, 1.0]}],
    "materials": {
        "floor": {"pattern": "checker", "color": [1.0, 0.1, 0.1], "color2": [1.0, 1.0, 0.1],
                  "scale": 1.0, "ka": 0.1, "kd": 0.8},
        "mirror": {"color": [0.9, 0.9, 0.9], "ka": 0.0, "kd": 0.1, "ks": 0.8,
                   "shininess": 100, "kr": 0.8},
        "glass": {"color": [1.0, 1.0, 1.0], "kd": 0.0, "ks": 0.8, "shininess": 200, "kr": 0.1,
                  "kt": 0.9, "ior": 1.5},
    },
    "objects": [
        {"kind": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0],
         "material": "floor", "name": "floor"},
        {"kind": "sphere", "center": [0.8, 1.0, 1.5], "radius": 1.0, "material": "mirror",
         "name": "mirror sphere"},
        {"kind": "sphere", "center": [-0.7, 0.8, -0.5], "radius": 0.8, "material": "glass",
         "name": "glass sphere"},
    ],
}


def default_scene() -> m.Scene:
    """The Whitted scene of the README, as a fresh :class:`Scene`."""
    import copy

    from scanray.scene.load import scene_from_dict

    return scene_from_dict(copy.deepcopy(DEFAULT_SCENE), source="<default scene>")
