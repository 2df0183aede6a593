"""Ray-cylinder intersection: |w_p + t d_p|^2 = r^2 for the parts of the ray's origin offset
and direction perpendicular to the axis, 0 <= z <= height, closed by two discs when capped
(pbrt-v4 6.3). It is the cone of :mod:`scanray.geometry.cone` with equal radii: k = 0 makes
the cone's quadratic a = d_p.d_p, b = 2 d_p.w_p, c = w_p.w_p - r^2 term for term (x - 0
and x + 0 are exact), so both share one routine; the normal is radial, uv as the cone's.
"""

from scanray._jit import jit
from scanray.geometry.cone import cone_surface, hit_cone
from scanray.scene import layout as L


@jit
def intersect_cylinder(cyl, i, o, d, tmin, tmax):
    """(t, part) of (o, d) with cylinder row ``i`` of ``cyl`` ((n, CYL_N) float64); t = inf
    where missed, part = PART_SIDE / PART_BASE / PART_CAP as a float."""
    b = L.CYL_BASE
    a = L.CYL_AXIS
    r = cyl[i, L.CYL_RADIUS]
    return hit_cone(cyl[i, b], cyl[i, b + 1], cyl[i, b + 2], cyl[i, a], cyl[i, a + 1],
                    cyl[i, a + 2], cyl[i, L.CYL_HEIGHT], r, r, cyl[i, L.CYL_CAPPED] != 0.0,
                    o, d, tmin, tmax)


@jit
def cylinder_surface(cyl, i, p, part):
    """(unit outward normal, uv) of cylinder row ``i`` at its point p on part ``part``."""
    b = L.CYL_BASE
    a = L.CYL_AXIS
    f = L.CYL_REF
    r = cyl[i, L.CYL_RADIUS]
    return cone_surface((cyl[i, b], cyl[i, b + 1], cyl[i, b + 2]),
                        (cyl[i, a], cyl[i, a + 1], cyl[i, a + 2]),
                        (cyl[i, f], cyl[i, f + 1], cyl[i, f + 2]),
                        cyl[i, L.CYL_HEIGHT], r, r, p, part)
