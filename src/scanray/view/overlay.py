"""A pixel's ray tree drawn over the image: each ray as a segment in pixel coordinates.

Each ray runs from its origin to its hit (a shadow ray to its light; a miss to a far
point), is clipped in homogeneous coordinates against the camera's near plane (w > near:
the primary ray starts at the eye itself), then divided by w and mapped to pixels with the
same camera matrices the rasteriser uses, so the segments land on the rendered picture.
"""

from __future__ import annotations

import math

import numpy as np

from scanray import camera as cm

#: a miss is drawn this many scene radii long
MISS_LENGTH = 100.0


def segments(tree, camera, scene_radius: float) -> list[dict]:
    """[{row, kind, depth, a: [x, y], b: [x, y]}] for the rays of ``tree`` (a RayTree)
    seen by ``camera`` (a Camera); rays wholly behind the near plane are left out."""
    near = 1e-4 * max(scene_radius, 1e-9)
    M = cm.clip_from_camera(camera, near, 1e9) @ cm.camera_from_world(camera)
    W, H = camera.width, camera.height
    out = []
    for n in tree.nodes:
        o = np.asarray(n.origin, dtype=float)
        d = np.asarray(n.direction, dtype=float)
        t = n.t if math.isfinite(n.t) else MISS_LENGTH * scene_radius
        seg = _clip(M @ np.append(o, 1.0), M @ np.append(o + t * d, 1.0), near)
        if seg is None:
            continue
        a, b = ([(c[0] / c[3] + 1) * W / 2, (1 - c[1] / c[3]) * H / 2] for c in seg)
        out.append({"row": n.index, "kind": n.kind, "depth": n.depth, "a": a, "b": b})
    return out


def _clip(p: np.ndarray, q: np.ndarray, near: float):
    """The part of clip-space segment pq with w >= near, or None."""
    if p[3] < near and q[3] < near:
        return None
    if p[3] < near:
        p = p + (q - p) * (near - p[3]) / (q[3] - p[3])
    elif q[3] < near:
        q = q + (p - q) * (near - q[3]) / (p[3] - q[3])
    return p, q
