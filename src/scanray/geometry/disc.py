"""Ray-disc intersection: the disc's plane, then hole <= |p - c| <= radius (pbrt-v4 6.5).

Also the caps of cylinders and cones (:func:`hit_disc`). A disc is two-sided and has no
inside; its texture coordinates are pbrt's: u = phi / 2 pi about the centre from the
reference direction, v = (radius - |p - c|) / (radius - hole), 0 on the rim.
"""

import math

from scanray._jit import jit
from scanray.geometry.vec import cross, dot, sub
from scanray.scene import layout as L
from scanray.tolerances import PARALLEL_EPS


@jit
def hit_disc(cx, cy, cz, nx, ny, nz, r, hole, o, d, tmin, tmax):
    """t of the hit of ray (o, d) with the disc (centre c, unit normal n, radii hole..r) in
    (tmin, tmax), else inf; inf also for a ray parallel to the disc's plane.

    The radial test uses the full 3-D offset p - c, rounding off the plane included, and is
    inclusive at both rims, so a cap and the side it closes meet without a crack.
    """
    denom = d[0] * nx + d[1] * ny + d[2] * nz
    if abs(denom) < PARALLEL_EPS:
        return math.inf
    t = ((cx - o[0]) * nx + (cy - o[1]) * ny + (cz - o[2]) * nz) / denom
    if not (t > tmin and t < tmax):
        return math.inf
    qx = o[0] + t * d[0] - cx
    qy = o[1] + t * d[1] - cy
    qz = o[2] + t * d[2] - cz
    rho2 = qx * qx + qy * qy + qz * qz
    if rho2 > r * r or rho2 < hole * hole:
        return math.inf
    return t


@jit
def intersect_disc(disc, i, o, d, tmin, tmax):
    """t of the hit of (o, d) with disc row ``i`` of ``disc`` ((n, DISC_N) float64), else inf."""
    c = L.DISC_CENTER
    n = L.DISC_NORMAL
    return hit_disc(disc[i, c], disc[i, c + 1], disc[i, c + 2], disc[i, n], disc[i, n + 1],
                    disc[i, n + 2], disc[i, L.DISC_RADIUS], disc[i, L.DISC_HOLE], o, d, tmin,
                    tmax)


@jit
def azimuth(q, axis, ref):
    """Angle in [0, 2 pi) of the offset q about the unit ``axis``, from the unit ``ref``
    (perpendicular to it) toward axis x ref."""
    e2 = cross(axis, ref)
    phi = math.atan2(dot(q, e2), dot(q, ref))
    if phi < 0.0:
        phi += 2.0 * math.pi
    return phi


@jit
def disc_surface(disc, i, p):
    """(unit normal, uv) of disc row ``i`` at its point p (see the module docstring)."""
    c = (disc[i, L.DISC_CENTER], disc[i, L.DISC_CENTER + 1], disc[i, L.DISC_CENTER + 2])
    n = (disc[i, L.DISC_NORMAL], disc[i, L.DISC_NORMAL + 1], disc[i, L.DISC_NORMAL + 2])
    ref = (disc[i, L.DISC_REF], disc[i, L.DISC_REF + 1], disc[i, L.DISC_REF + 2])
    q = sub(p, c)
    r = disc[i, L.DISC_RADIUS]
    hole = disc[i, L.DISC_HOLE]
    rho = math.sqrt(dot(q, q))
    return n, (azimuth(q, n, ref) / (2.0 * math.pi), (r - rho) / (r - hole))
