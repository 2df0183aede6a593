"""Showing a radiosity solution: element radiances -> vertex radiances -> Gouraud pixels.

Each shared display vertex (radiosity/mesh.py: corners at one place, on one side of one
smooth or flat surface of one material) takes the area-weighted mean of the elements around
it; a pixel interpolates its element's three vertex radiances with perspective-correct
barycentrics (Gouraud 1971; Cohen et al. 1986 section 5). The camera's view is one
``raster.draw.draw`` pass of the element soup: the solution is view-independent, so any
view of a solved scene costs one rasteriser frame. (The ray tracer could look radiances up
at its hits instead; drawing the elements themselves shows exactly what was solved, and at
raster speed.)
"""

from __future__ import annotations

import numpy as np
from numba import prange

from scanray import camera as cm
from scanray._jit import jit
from scanray.radiosity.mesh import RadMesh
from scanray.raster.draw import draw
from scanray.raster.transform import clip_from_world


def vertex_radiance(mesh: RadMesh, L: np.ndarray) -> np.ndarray:
    """(ne, 3, 3) float32 radiance at each element's corners (area-weighted vertex means)."""
    acc = np.zeros((mesh.n_vertices, 3))
    wsum = np.zeros(mesh.n_vertices)
    for k in range(3):
        np.add.at(acc, mesh.key[:, k], mesh.area[:, None] * L)
        np.add.at(wsum, mesh.key[:, k], mesh.area)
    v = acc / np.maximum(wsum, 1e-300)[:, None]
    return np.ascontiguousarray(v[mesh.key], dtype=np.float32)


@jit(parallel=True)
def gouraud(tri, QP, SRC, VL, background, img, elem):
    """img[y, x] = the radiance of the element seen there, interpolated from its corners.

    tri, QP, SRC : the view pass (raster/draw.py); VL : (ne, 3, 3) float32 corner radiances
    background   : (3,) float64;  img : (H, W, 3) float32 out;  elem : (H, W) int32 out,
    the element seen (-1: none)"""
    H, W = tri.shape
    for y in prange(H):
        fy = y + 0.5
        for x in range(W):
            t = tri[y, x]
            if t < 0:
                for c in range(3):
                    img[y, x, c] = background[c]
                elem[y, x] = -1
                continue
            fx = x + 0.5
            q0 = QP[t, 0, 0] * fx + QP[t, 0, 1] * fy + QP[t, 0, 2]
            q1 = QP[t, 1, 0] * fx + QP[t, 1, 1] * fy + QP[t, 1, 2]
            q2 = QP[t, 2, 0] * fx + QP[t, 2, 1] * fy + QP[t, 2, 2]
            s = 1.0 / (q0 + q1 + q2)
            e = SRC[t]
            for c in range(3):
                img[y, x, c] = (q0 * VL[e, 0, c] + q1 * VL[e, 1, c] + q2 * VL[e, 2, c]) * s
            elem[y, x] = e


def draw_solution(hemicube_soup, VL: np.ndarray, camera, background: np.ndarray,
                  near: float, far: float, tile: int = 128,
                  ws: dict | None = None, sky: np.ndarray | None = None
                  ) -> tuple[np.ndarray, np.ndarray, dict]:
    """Draw the elements from ``camera`` (a scene.model.Camera); returns the (H, W, 3)
    float32 image, the (H, W) int32 element buffer and the pass's stats. ``sky``: the
    scene's S_SKY table, seen where no element is (as in the rasteriser)."""
    W, H = int(camera.width), int(camera.height)
    M = clip_from_world(cm.camera_from_world(camera), cm.clip_from_camera(camera, near, far))
    soup = hemicube_soup
    p = draw(soup, M, W, H, True, np.ones(soup.n, np.int8), cull=True, tile=tile, ws=ws)
    img = np.empty((H, W, 3), np.float32)
    elem = np.empty((H, W), np.int32)
    bg = np.ascontiguousarray(background, dtype=np.float64)
    gouraud(p.tri, p.QP, p.SRC, VL, bg, img, elem)
    if sky is not None and len(sky):
        from scanray.shading.sky import fill_sky

        fill_sky(sky, cm.pack_camera(camera), p.tri, bg, img)
    return img, elem, p.stats
