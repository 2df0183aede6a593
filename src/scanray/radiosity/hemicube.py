"""Form factors by hemicube (Cohen & Greenberg 1985, "The hemi-cube: a radiosity solution for
complex environments"), drawn by scanray's own rasteriser.

A hemicube is half a cube around the shooter's centre x with its top face facing the normal
n: five z-buffer renders of element ids, a 90-degree view up n and four half views sideways
(the upper half of a 90-degree frustum, above the horizon). Each render is one
``raster.draw.draw`` pass of the element soup -- the same transform, clip, setup, binning and
edge-function scan conversion as the camera's view -- whose visibility buffer holds, in each
pixel, the element seen there (an item buffer). Back faces are culled, so an element is seen
from its lit side only.

Delta form factors, the share of a pixel of area dA (faces at unit distance, 2 x 2 top face):

    top face, pixel centre (x, y, 1):          dF = dA / (pi (x^2 + y^2 + 1)^2)
    side face, pixel centre (x, z) on x = 1:   dF = z dA / (pi (y^2 + z^2 + 1)^2)

and F(x -> element j) is the sum of dF over the pixels that show j. The weights of a whole
hemicube sum to 1 up to the pixels' quadrature error; they are scaled to sum to exactly 1,
so a closed scene conserves the energy shot. The error shrinks with the resolution (tests).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from scanray import camera as cm
from scanray._jit import jit
from scanray.raster.draw import draw
from scanray.raster.tessellate import TriSoup
from scanray.raster.transform import clip_from_world
from scanray.scene.model import Camera

#: threads for a hemicube's passes. Each pass is small (a 128^2 face, a few thousand
#: triangles: ~0.1 ms of work a kernel), so a parallel launch costs more than it saves:
#: measured on the 2-core development machine under load, 528 ms of wall time a hemicube on
#: two threads against 41 ms on one (20,064 elements; docs/radiosity.md).
HEMICUBE_THREADS = 1


def delta_form_factors(n: int) -> tuple[np.ndarray, np.ndarray]:
    """(n, n) top-face and (n // 2, n) side-face weights, rows top to bottom as drawn
    (a side face's row 0 is next to the top face), together summing to 1."""
    c = -1.0 + (np.arange(n) + 0.5) * (2.0 / n)  # pixel centres on [-1, 1]
    da = (2.0 / n) ** 2
    x, y = np.meshgrid(c, c[::-1])
    top = da / (math.pi * (x * x + y * y + 1.0) ** 2)
    z = 1.0 - (np.arange(n // 2) + 0.5) / (n // 2)  # height above the horizon, row 0 highest
    xs, zs = np.meshgrid(c, z)
    side = zs * da / (math.pi * (xs * xs + zs * zs + 1.0) ** 2)
    total = top.sum() + 4.0 * side.sum()
    return top / total, side / total


def _frustum(near: float, far: float, bottom: float) -> np.ndarray:
    """glFrustum with left, right, top = -near, near, near and bottom = ``bottom`` * near:
    -1 gives the 90-degree top face, 0 the upper half of a side face."""
    m = np.zeros((4, 4))
    m[0, 0] = 1.0
    m[1, 1] = 2.0 / (1.0 - bottom)
    m[1, 2] = (1.0 + bottom) / (1.0 - bottom)
    m[2, 2] = -(far + near) / (far - near)
    m[2, 3] = -2.0 * far * near / (far - near)
    m[3, 2] = -1.0
    return m


def tangent_frame(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors (u, v) with (u, v, n) right-handed and orthonormal."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, a)
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


def face_matrices(x: np.ndarray, n: np.ndarray, near: float, far: float) -> list[np.ndarray]:
    """clip_from_world of the five faces: top (looking along n), then the sides looking
    along u, v, -u, -v with n up."""
    u, v = tangent_frame(n)
    views = [(n, u, -1.0)] + [(d, n, 0.0) for d in (u, v, -u, -v)]
    out = []
    for d, up, bottom in views:
        cam = Camera(position=tuple(x), look_at=tuple(x + d), up=tuple(up))
        out.append(clip_from_world(cm.camera_from_world(cam), _frustum(near, far, bottom)))
    return out


@jit
def add_form_factors(tri, SRC, w, F):
    """F[element] += w[pixel] for every pixel of a face that shows an element.

    tri : (h, n) int32 setup triangle per pixel (-1 empty);  SRC : (m,) int64 its element
    w   : (h, n) float64 delta form factors;  F : (ne,) float64 in/out

    One thread: a face is at most a few tens of thousands of pixels (~20 us), and the
    scatter into F would need a private copy of F per thread."""
    for r in range(tri.shape[0]):
        for c in range(tri.shape[1]):
            t = tri[r, c]
            if t >= 0:
                F[SRC[t]] += w[r, c]


def element_soup(P: np.ndarray) -> TriSoup:
    """The element triangles ((ne, 9), wound to their lit side) as a soup the rasteriser
    draws, every back face culled; soup triangle j is element j."""
    ne = len(P)
    return TriSoup(P=np.ascontiguousarray(P, dtype=np.float64), N=np.zeros((ne, 9)),
                   UV=np.zeros((ne, 6)), PID=np.arange(ne, dtype=np.int64),
                   CULL=np.ones(ne, np.int8), CAST=np.ones(ne, np.int8))


class Hemicube:
    """Draws hemicubes of resolution ``n`` (even) over the element triangles ``P``
    ((ne, 9), wound to their lit side); keeps the rasteriser's scratch buffers between
    shots."""

    def __init__(self, P: np.ndarray, n: int, size: float, tile: int = 128):
        ne = len(P)
        self.soup = element_soup(P)
        self.n = int(n)
        self.top, self.side = delta_form_factors(self.n)
        self.near = 1e-6 * size
        self.far = 4.0 * size
        self.lift = 1e-6 * size  # the eye sits this far off the shooter's plane
        self.tile = tile
        self._above = np.zeros(ne, np.bool_)
        self.ws = [{} for _ in range(5)]
        self.drawn = 0

    def form_factors(self, x: np.ndarray, nrm: np.ndarray, F: np.ndarray) -> np.ndarray:
        """F[j] = form factor from the point x with normal nrm to element j ((ne,) out)."""
        F[:] = 0.0
        eye = np.asarray(x, dtype=np.float64) + self.lift * nrm
        # only elements with a corner above the shooter's plane can show on the hemicube
        h = self.soup.P.reshape(-1, 3) @ nrm - float(eye @ nrm)
        np.greater(h.reshape(-1, 3).max(axis=1), 0.0, out=self._above)
        active = self._above.view(np.int8)
        previous = numba.get_num_threads()
        numba.set_num_threads(HEMICUBE_THREADS)
        try:
            for k, M in enumerate(face_matrices(eye, nrm, self.near, self.far)):
                rows = self.n if k == 0 else self.n // 2
                p = draw(self.soup, M, self.n, rows, True, active, cull=True, tile=self.tile,
                         ws=self.ws[k])
                add_form_factors(p.tri, p.SRC, self.top if k == 0 else self.side, F)
        finally:
            numba.set_num_threads(previous)
        self.drawn += 1
        return F
