"""Ray-polygon intersection: the polygon's plane first, then the even-odd (crossings)
point-in-polygon test in the 2-D projection that drops the normal's dominant axis
(Haines, "Point in Polygon Strategies", Graphics Gems IV, 1994; Glassner, An Introduction
to Ray Tracing, ch. 2). Works for convex and concave simple polygons alike.
"""

import math

from scanray._jit import jit
from scanray.tolerances import PARALLEL_EPS


@jit
def point_in_polygon_2d(verts, start, count, ax0, ax1, px, py):
    """Even-odd test of (px, py) against the polygon's vertices projected on axes ax0, ax1.

    A horizontal ray from the point to +inf crosses the boundary an odd number of times
    iff the point is inside. The half-open rule (y_i > py) != (y_j > py) counts a vertex
    exactly on the test line once, so shared edges are not double counted.
    """
    inside = False
    j = start + count - 1
    for i in range(start, start + count):
        xi = verts[i, ax0]
        yi = verts[i, ax1]
        xj = verts[j, ax0]
        yj = verts[j, ax1]
        if (yi > py) != (yj > py):
            # x of the edge at height py
            x_cross = xi + (py - yi) * (xj - xi) / (yj - yi)
            if px < x_cross:
                inside = not inside
        j = i
    return inside


@jit
def intersect_polygon(verts, info, plane, i, o, d, tmin, tmax):
    """t of the hit of (o, d) with polygon ``i``, else inf.

    verts : (nv, 3) float64, every polygon's vertices in order
    info  : (np, 2) int64, (first vertex, vertex count) per polygon
    plane : (np, 4) float64, unit normal n and offset w with n.x = w on the plane
    """
    nx = plane[i, 0]
    ny = plane[i, 1]
    nz = plane[i, 2]
    denom = d[0] * nx + d[1] * ny + d[2] * nz
    if abs(denom) < PARALLEL_EPS:
        return math.inf
    t = (plane[i, 3] - (o[0] * nx + o[1] * ny + o[2] * nz)) / denom
    if not (t > tmin and t < tmax):
        return math.inf
    hx = o[0] + t * d[0]
    hy = o[1] + t * d[1]
    hz = o[2] + t * d[2]
    # drop the dominant axis of the normal: the projection with the largest area
    anx, any_, anz = abs(nx), abs(ny), abs(nz)
    if anx >= any_ and anx >= anz:
        inside = point_in_polygon_2d(verts, info[i, 0], info[i, 1], 1, 2, hy, hz)
    elif any_ >= anz:
        inside = point_in_polygon_2d(verts, info[i, 0], info[i, 1], 2, 0, hz, hx)
    else:
        inside = point_in_polygon_2d(verts, info[i, 0], info[i, 1], 0, 1, hx, hy)
    if inside:
        return t
    return math.inf
