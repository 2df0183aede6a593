"""Ray-plane intersection: (o + t d - p).n = 0, t = (p - o).n / d.n."""

import math

from scanray._jit import jit
from scanray.tolerances import PARALLEL_EPS


@jit
def intersect_plane(px, py, pz, nx, ny, nz, o, d, tmin, tmax):
    """t of the hit with the plane through p with normal n, else inf (also when parallel)."""
    denom = d[0] * nx + d[1] * ny + d[2] * nz
    if abs(denom) < PARALLEL_EPS:
        return math.inf
    t = ((px - o[0]) * nx + (py - o[1]) * ny + (pz - o[2]) * nz) / denom
    if t > tmin and t < tmax:
        return t
    return math.inf
