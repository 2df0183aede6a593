"""The built-in scenes, as data only (``scene.load.default_scene`` / ``cornell_box`` build
them): Whitted's (1980) mirror and glass spheres over a checkerboard, and the Cornell box."""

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


def _quad(*corners) -> list[list[float]]:
    return [list(map(float, c)) for c in corners]


#: The Cornell box, squared off to 555 units (examples/cornell.toml is the same scene).
CORNELL_BOX = {
    "camera": {"position": [278.0, 273.0, -800.0], "look_at": [278.0, 273.0, 0.0],
               "up": [0.0, 1.0, 0.0], "fov": 39.3, "width": 512, "height": 512},
    "render": {"max_depth": 4, "background": [0.0, 0.0, 0.0], "ambient": [1.0, 1.0, 1.0]},
    "lights": [{"kind": "point", "position": [278.0, 540.0, 279.5], "color": [1.0, 0.95, 0.85]}],
    "materials": {
        "white": {"color": [0.73, 0.73, 0.73], "ka": 0.15, "kd": 0.8},
        "red": {"color": [0.63, 0.06, 0.05], "ka": 0.15, "kd": 0.8},
        "green": {"color": [0.14, 0.45, 0.09], "ka": 0.15, "kd": 0.8},
        "lamp": {"color": [1.0, 0.95, 0.85], "ka": 1.0, "kd": 0.0},
    },
    "objects": [
        {"kind": "polygon", "name": "floor", "material": "white",
         "vertices": _quad((0, 0, 0), (0, 0, 555), (555, 0, 555), (555, 0, 0))},
        {"kind": "polygon", "name": "ceiling", "material": "white",
         "vertices": _quad((0, 555, 0), (555, 555, 0), (555, 555, 555), (0, 555, 555))},
        {"kind": "polygon", "name": "back wall", "material": "white",
         "vertices": _quad((0, 0, 555), (0, 555, 555), (555, 555, 555), (555, 0, 555))},
        {"kind": "polygon", "name": "red wall", "material": "red",
         "vertices": _quad((555, 0, 0), (555, 0, 555), (555, 555, 555), (555, 555, 0))},
        {"kind": "polygon", "name": "green wall", "material": "green",
         "vertices": _quad((0, 0, 0), (0, 555, 0), (0, 555, 555), (0, 0, 555))},
        {"kind": "polygon", "name": "lamp", "material": "lamp",
         "vertices": _quad((213, 554, 227), (343, 554, 227), (343, 554, 332), (213, 554, 332))},
        {"kind": "box", "name": "short block", "material": "white", "min": [-82.5, 0.0, -82.5],
         "max": [82.5, 165.0, 82.5],
         "transform": {"rotate": [0.0, -17.0, 0.0], "translate": [185.0, 0.0, 169.0]}},
        {"kind": "box", "name": "tall block", "material": "white", "min": [-82.5, 0.0, -82.5],
         "max": [82.5, 330.0, 82.5],
         "transform": {"rotate": [0.0, 17.0, 0.0], "translate": [368.0, 0.0, 351.0]}},
    ],
}

