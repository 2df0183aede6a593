"""Sutherland-Hodgman clipping of a triangle in homogeneous clip coordinates (Sutherland &
Hodgman 1974; Blinn & Newell 1978), against the near and far planes and a guard band.

Near and far are clipped exactly, so triangles crossing the near plane or reaching behind the
eye are cut before the divide by w and render correctly. The four side planes are *not* the
viewport: they form a guard band GUARD_BAND times as wide as the view (|x|, |y| <= G w). A
triangle that leaves the view but stays in the band is not clipped at all; the scan converter
only visits pixels inside the image, so its off-screen part costs nothing. The band exists so
that projected coordinates stay bounded and fit the 8-bit sub-pixel int64 edge functions
(|x| < 2^31 after snapping). Each output vertex carries its barycentric coordinates in the
original triangle, so attributes are interpolated from the original's vertices later.
"""

from __future__ import annotations

import numpy as np

from scanray._jit import jit

#: Side planes at |x|, |y| <= GUARD_BAND * w: wide enough that almost nothing in view is
#: side-clipped, small enough that 16k-pixel images keep snapped coordinates below 2^31.
GUARD_BAND = 32.0
#: A clipped triangle has at most 3 + (number of planes) vertices.
MAX_CLIP_VERTS = 9


def clip_planes(guard: float = GUARD_BAND) -> np.ndarray:
    """(6, 4) float64 planes p with p . (x, y, z, w) >= 0 inside: near (z >= -w),
    far (z <= w), then the guard band's left, right, bottom and top."""
    return np.array([[0, 0, 1, 1], [0, 0, -1, 1], [1, 0, 0, guard], [-1, 0, 0, guard],
                     [0, 1, 0, guard], [0, -1, 0, guard]], dtype=np.float64)


@jit
def clip_triangle(planes, c, vout, bout, va, ba):
    """Clip triangle ``c`` ((3, 4) float64 clip coordinates) against ``planes``.

    vout : (MAX_CLIP_VERTS, 4) float64 out, the clipped convex polygon's vertices in order
    bout : (MAX_CLIP_VERTS, 3) float64 out, their barycentrics in the original triangle
    va, ba : scratch of the same shapes (kernels do not allocate: see scanray/_jit.py)
    Returns the vertex count (0 when nothing is left). Winding is preserved.
    """
    n = 3
    for k in range(3):
        for r in range(4):
            vout[k, r] = c[k, r]
        for r in range(3):
            bout[k, r] = 1.0 if r == k else 0.0
    for j in range(planes.shape[0]):
        # copy the current polygon to va/ba, then clip it back into vout/bout
        for k in range(n):
            for r in range(4):
                va[k, r] = vout[k, r]
            for r in range(3):
                ba[k, r] = bout[k, r]
        m = 0
        for k in range(n):
            a = k
            b = (k + 1) % n
            da = (planes[j, 0] * va[a, 0] + planes[j, 1] * va[a, 1] + planes[j, 2] * va[a, 2]
                  + planes[j, 3] * va[a, 3])
            db = (planes[j, 0] * va[b, 0] + planes[j, 1] * va[b, 1] + planes[j, 2] * va[b, 2]
                  + planes[j, 3] * va[b, 3])
            if da >= 0.0:
                for r in range(4):
                    vout[m, r] = va[a, r]
                for r in range(3):
                    bout[m, r] = ba[a, r]
                m += 1
            if (da >= 0.0) != (db >= 0.0):
                # the edge crosses the plane at s, where the signed distance is zero
                s = da / (da - db)
                for r in range(4):
                    vout[m, r] = va[a, r] + s * (va[b, r] - va[a, r])
                for r in range(3):
                    bout[m, r] = ba[a, r] + s * (ba[b, r] - ba[a, r])
                m += 1
        n = m
        if n == 0:
            return 0
    return n
