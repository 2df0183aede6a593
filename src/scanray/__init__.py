"""scanray: a Whitted ray tracer and a z-buffer rasteriser over one scene.

    >>> import scanray
    >>> result = scanray.render(width=64, height=48)   # the built-in Whitted scene
    >>> result.image.shape
    (48, 64, 3)
"""

from scanray.api import RenderResult, render
from scanray.errors import SceneError
from scanray.renderer import Renderer
from scanray.scene.load import load_scene
from scanray.scene.model import (
    Box,
    Camera,
    Cone,
    Cylinder,
    Disc,
    Light,
    Material,
    Mesh,
    Plane,
    Polygon,
    RenderSettings,
    Scene,
    Sphere,
    Transform,
)

__version__ = "0.1.0"

__all__ = [
    "Box", "Camera", "Cone", "Cylinder", "Disc", "Light", "Material", "Mesh", "Plane", "Polygon",
    "RenderResult", "RenderSettings", "Renderer", "Scene", "SceneError", "Sphere", "Transform",
    "load_scene", "render", "__version__",
]


def __getattr__(name):
    # RayCaster pulls in the accelerators' build code: import it on first use
    if name == "RayCaster":
        from scanray.raycaster import RayCaster

        return RayCaster
    if name == "view":  # the live viewer (a callable package): imported on first use
        import scanray.view

        return scanray.view
    raise AttributeError(f"module 'scanray' has no attribute {name!r}")
