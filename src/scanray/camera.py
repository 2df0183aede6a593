"""One pinhole camera model for both pipelines.

Pixel (i, j) -- column i from the left, row j from the top -- has its centre at image
coordinates (i + 0.5, j + 0.5). Its primary ray leaves the eye through
``forward + sx * right + sy * up`` with sx = (2x/W - 1) tan(fov/2) W/H and
sy = (1 - 2y/H) tan(fov/2). ``right = forward x up`` (so a camera at -z looking at +z sees
+x on its left, as in OpenGL and glTF). The rasteriser's ``clip_from_world`` maps a world
point to the same pixel: both are built here from the same numbers.
"""

from __future__ import annotations

import math

import numpy as np

from scanray._jit import jit
from scanray.scene.model import Camera

# columns of the packed camera array
CAM_EYE = 0
CAM_FORWARD = 3
CAM_RIGHT = 6
CAM_UP = 9
CAM_TAN = 12  # tan(fov / 2)
CAM_ASPECT = 13  # width / height
CAM_WIDTH = 14
CAM_HEIGHT = 15
CAM_ORTHO = 16  # 1: orthographic (parallel rays along forward; CAM_TAN = half view height)
CAM_N = 17


def basis(cam: Camera) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(forward, right, up), unit and orthogonal."""
    f = np.subtract(cam.look_at, cam.position).astype(float)
    f /= np.linalg.norm(f)
    r = np.cross(f, cam.up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    return f, r, u


def pack_camera(cam: Camera) -> np.ndarray:
    """The camera as a (CAM_N,) float64 array for kernels."""
    f, r, u = basis(cam)
    a = np.zeros(CAM_N)
    a[CAM_EYE:CAM_EYE + 3] = cam.position
    a[CAM_FORWARD:CAM_FORWARD + 3] = f
    a[CAM_RIGHT:CAM_RIGHT + 3] = r
    a[CAM_UP:CAM_UP + 3] = u
    if cam.projection == "orthographic":
        a[CAM_ORTHO] = 1.0
        a[CAM_TAN] = cam.view_height / 2
    else:
        a[CAM_TAN] = math.tan(math.radians(cam.fov) / 2)
    a[CAM_ASPECT] = cam.width / cam.height
    a[CAM_WIDTH] = cam.width
    a[CAM_HEIGHT] = cam.height
    return a


@jit(inline="llvm")  # per camera sample: inlined into the tile loops (a call cost ~8 % of a render)
def primary_ray(cam, x, y):
    """Origin and unit direction of the ray through image point (x, y) in pixels.

    Orthographic: the ray leaves eye + sx right + sy up along forward (sx, sy in scene units:
    CAM_TAN is half the view's height)."""
    sx = (2.0 * x / cam[CAM_WIDTH] - 1.0) * cam[CAM_TAN] * cam[CAM_ASPECT]
    sy = (1.0 - 2.0 * y / cam[CAM_HEIGHT]) * cam[CAM_TAN]
    if cam[CAM_ORTHO] > 0.0:
        return ((cam[CAM_EYE] + sx * cam[CAM_RIGHT] + sy * cam[CAM_UP],
                 cam[CAM_EYE + 1] + sx * cam[CAM_RIGHT + 1] + sy * cam[CAM_UP + 1],
                 cam[CAM_EYE + 2] + sx * cam[CAM_RIGHT + 2] + sy * cam[CAM_UP + 2]),
                (cam[CAM_FORWARD], cam[CAM_FORWARD + 1], cam[CAM_FORWARD + 2]))
    dx = cam[CAM_FORWARD] + sx * cam[CAM_RIGHT] + sy * cam[CAM_UP]
    dy = cam[CAM_FORWARD + 1] + sx * cam[CAM_RIGHT + 1] + sy * cam[CAM_UP + 1]
    dz = cam[CAM_FORWARD + 2] + sx * cam[CAM_RIGHT + 2] + sy * cam[CAM_UP + 2]
    inv = 1.0 / math.sqrt(dx * dx + dy * dy + dz * dz)
    return (cam[CAM_EYE], cam[CAM_EYE + 1], cam[CAM_EYE + 2]), (dx * inv, dy * inv, dz * inv)


def camera_from_world(cam: Camera) -> np.ndarray:
    """4x4 view matrix: camera space has x = right, y = up, and looks down -z (OpenGL)."""
    f, r, u = basis(cam)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = r, u, -f
    m[:3, 3] = -m[:3, :3] @ np.asarray(cam.position, dtype=float)
    return m


def clip_from_camera(cam: Camera, near: float, far: float) -> np.ndarray:
    """4x4 OpenGL perspective projection with the camera's vertical fov and aspect."""
    t = math.tan(math.radians(cam.fov) / 2)
    a = cam.width / cam.height
    m = np.zeros((4, 4))
    m[0, 0] = 1.0 / (t * a)
    m[1, 1] = 1.0 / t
    m[2, 2] = -(far + near) / (far - near)
    m[2, 3] = -2.0 * far * near / (far - near)
    m[3, 2] = -1.0
    return m


def pixel_from_ndc(cam: Camera) -> np.ndarray:
    """3x3 map from NDC (x, y in [-1, 1], y up) to image coordinates (x right, y down),
    so that NDC (-1, 1) is the image's top-left corner and pixel centres sit at +0.5."""
    w, h = cam.width, cam.height
    return np.array([[w / 2, 0, w / 2], [0, -h / 2, h / 2], [0, 0, 1]])
