"""How parallel loops hand out work.

Numba's ``prange`` gives each thread one contiguous share of the iteration space, so a loop
over image rows or tiles in order gives one thread the sky and the other the floor. Visiting
them in :func:`spread_order` makes every contiguous share sample the whole image, so the
shares cost about the same (the rasteriser's tiles and rows). The ray tracer hands its
tiles out one at a time and keeps them in scanline order (api.run_with_progress).
"""

from __future__ import annotations

import math

import numpy as np


def spread_order(n: int) -> np.ndarray:
    """A permutation of range(n) at a golden-ratio stride: any run of consecutive entries
    samples the whole range evenly (int64)."""
    if n < 3:
        return np.arange(n, dtype=np.int64)
    k = max(1, round(n * 0.6180339887))
    while math.gcd(k, n) != 1:
        k += 1
    return (np.arange(n, dtype=np.int64) * k) % n
