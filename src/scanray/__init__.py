"""scanray: a Whitted ray tracer and a z-buffer rasteriser over one scene.

    >>> import scanray
    >>> result = scanray.render(width=64, height=48)   # the built-in Whitted scene
    >>> result.image.shape
    (48, 64, 3)

The names below are imported on first use (PEP 562): ``import scanray`` alone, or the
command line's ``scanray --help``, does not load NumPy, Numba and the kernels' modules.
"""

import importlib

__version__ = "0.1.0"

#: public name -> the module defining it, imported when the name is first read
_HOMES = {
    "RenderResult": "scanray.api", "render": "scanray.api",
    "SceneError": "scanray.errors",
    "Renderer": "scanray.renderer",
    "load_scene": "scanray.scene.load",
    **{name: "scanray.scene.model" for name in (
        "Box", "Camera", "Cone", "Cylinder", "Disc", "Light", "Material", "Mesh", "Plane",
        "Polygon", "RenderSettings", "Scene", "Sphere", "Transform")},
    # not in __all__: RayCaster pulls in the accelerators' build code
    "RayCaster": "scanray.raycaster",
}

__all__ = [
    "Box", "Camera", "Cone", "Cylinder", "Disc", "Light", "Material", "Mesh", "Plane", "Polygon",
    "RenderResult", "RenderSettings", "Renderer", "Scene", "SceneError", "Sphere", "Transform",
    "load_scene", "render", "__version__",
]


def __getattr__(name):
    home = _HOMES.get(name)
    if home is not None:
        value = getattr(importlib.import_module(home), name)
        globals()[name] = value  # later reads are plain attribute reads
        return value
    if name == "view":  # the live viewer (a callable package): imported on first use
        return importlib.import_module("scanray.view")
    raise AttributeError(f"module 'scanray' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_HOMES) | {"view"})
