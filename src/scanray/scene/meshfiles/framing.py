"""A ready-to-render scene around one mesh file: camera on its bounds, key light, floor.

``scanray render model.obj`` comes here. The camera looks at the centre of the bounding box
from the front (+z, glTF's "front of the asset"), a little above and to the right, at the
distance where the bounding sphere fits both the vertical and the horizontal field of view.
A camera or lights stored in the file (glTF) are used as they are.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from scanray.scene import model as m
from scanray.scene.meshfiles.base import MeshFile, add_file_materials
from scanray.scene.meshfiles.read import load_mesh_file
from scanray.tolerances import FLOOR_GAP_REL

#: Unit direction from the model's centre to the camera: front (+z), 20 degrees to the
#: right, 15 degrees up.
VIEW_DIR = np.array([math.sin(math.radians(20)) * math.cos(math.radians(15)),
                     math.sin(math.radians(15)),
                     math.cos(math.radians(20)) * math.cos(math.radians(15))])
#: Key light: up, to the left of the camera and in front, at this many bounding radii.
KEY_DIR = np.array([-0.55, 0.75, 0.65]) / np.linalg.norm([-0.55, 0.75, 0.65])
KEY_DISTANCE = 4.0
#: Field of view of the framing camera, degrees (vertical).
FRAMING_FOV = 40.0
#: Margin around the bounding sphere, as a factor on the camera distance.
MARGIN = 1.05

DEFAULT_MATERIAL = m.Material(color=(0.8, 0.8, 0.8), ka=0.1, kd=0.8, ks=0.3, shininess=50.0)


def nice_step(x: float) -> float:
    """The 1-2-5 number nearest below ``x`` (x > 0): floor checker sizes that read well."""
    e = 10.0 ** math.floor(math.log10(x))
    return max(s * e for s in (1.0, 2.0, 5.0) if s * e <= x)


def frame_bounds(lo, hi, fov: float = FRAMING_FOV, width: int = 640,
                 height: int = 480) -> m.Camera:
    """A camera from :data:`VIEW_DIR` that fits the box [lo, hi]'s bounding sphere."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    centre = (lo + hi) / 2
    radius = float(np.linalg.norm(hi - lo)) / 2 or 1.0
    half_v = math.radians(fov) / 2
    half_h = math.atan(math.tan(half_v) * width / height)
    dist = radius / math.sin(min(half_v, half_h)) * MARGIN
    eye = centre + VIEW_DIR * dist
    return m.Camera(position=_t(eye), look_at=_t(centre), up=(0.0, 1.0, 0.0), fov=fov,
                    width=width, height=height)


def key_light(lo, hi) -> m.Light:
    """One white point light above-left-front of the model, no falloff."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    radius = float(np.linalg.norm(hi - lo)) / 2 or 1.0
    return m.Light(kind="point", position=_t((lo + hi) / 2 + KEY_DIR * KEY_DISTANCE * radius))


def floor_plane(lo, hi) -> tuple[m.Plane, m.Material]:
    """A grey checker plane just under the model's lowest point, squares ~1/4 of its size."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    size = float(np.max(hi - lo)) or 1.0
    mat = m.Material(pattern="checker", color=(0.75, 0.75, 0.75), color2=(0.35, 0.35, 0.35),
                     scale=nice_step(size / 4), ka=0.1, kd=0.8)
    y = float(lo[1]) - FLOOR_GAP_REL * size
    return m.Plane("plane", material="floor", name="floor", point=(0.0, y, 0.0)), mat


def scene_from_mesh_file(mf: MeshFile, floor: bool = False,
                         auto_light: bool | None = None) -> m.Scene:
    """Wrap a loaded :class:`MeshFile` in a scene (see :func:`scene_for_mesh_file`)."""
    lo, hi = mf.bounds()
    sc = m.Scene(source=str(mf.path))
    sc.materials = {"default": replace(DEFAULT_MATERIAL)}
    rename = add_file_materials(mf, sc.materials, mf.path.stem)
    for mesh in mf.meshes:
        mesh.material = rename[mesh.material]
        mesh.file = str(mf.path)
    sc.objects = list(mf.meshes)
    if mf.cameras:
        sc.camera = mf.cameras[0]
    else:
        sc.camera = frame_bounds(lo, hi)
    sc.lights = list(mf.lights)
    if auto_light or (auto_light is None and not sc.lights):
        sc.lights.append(key_light(lo, hi))
    if floor:
        plane, mat = floor_plane(lo, hi)
        sc.materials["floor"] = mat
        sc.objects.append(plane)
    return sc


def scene_for_mesh_file(path: str | Path, floor: bool = False,
                        auto_light: bool | None = None) -> m.Scene:
    """A scene showing one mesh file (OBJ, PLY, STL, OFF, glTF, GLB).

    floor : add a checker plane under the model (at its lowest y).
    auto_light : True adds the key light, False never does, None (default) adds it only
        when the file brings no lights of its own.
    The camera is the file's first camera (glTF) or :func:`frame_bounds`.
    """
    return scene_from_mesh_file(load_mesh_file(Path(path)), floor=floor, auto_light=auto_light)


def _t(a) -> tuple[float, float, float]:
    return (float(a[0]), float(a[1]), float(a[2]))
