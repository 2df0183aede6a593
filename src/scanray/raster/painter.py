"""Painter's algorithm (Newell, Newell & Sancha 1972, without their overlap tests): sort the
triangles by their farthest point and draw back to front with no depth test, so nearer ones
paint over farther ones.

This is exactly where it fails: two triangles that interpenetrate, or three that overlap
cyclically, have no correct back-to-front order -- one of them is painted wholly over the
other where it should be partly behind it (tests/raster/test_raster_shading.py,
``test_painter_gets_interpenetration_wrong_and_the_zbuffer_right``, shows the case and the
z-buffer getting it right).
"""

from __future__ import annotations

import numpy as np


def back_to_front(K: np.ndarray, BB: np.ndarray) -> np.ndarray:
    """Drawing order ((m,) int64) of the drawn setup triangles: farthest point first.

    K : (n, 3) float64 depth keys, larger = nearer; BB : (n, 4) int64 pixel boxes.
    The sort is stable, so equal depths keep their original order.
    """
    drawn = np.flatnonzero(BB[:, 0] <= BB[:, 1])
    far = K[drawn].min(axis=1)  # the farthest vertex has the smallest key
    return drawn[np.argsort(far, kind="stable")].astype(np.int64)
