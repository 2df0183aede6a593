"""Ray-triangle intersection, Moller & Trumbore (1997), "Fast, minimum storage ray/triangle
intersection", J. Graphics Tools 2(1).

Solves o + t d = (1-u-v) v0 + u v1 + v v2 by Cramer's rule with two cross products.
Edges are inclusive (u >= 0, v >= 0, u+v <= 1) so a ray through a shared edge of a mesh
hits at least one of the two triangles. Degenerate triangles (zero area, or slivers flat to
rounding, whose det is noise) are held by no accelerator (scene/pack.py bounded_pids).
"""

import math

import numpy as np

from scanray._jit import jit
from scanray.geometry.vec import dot
from scanray.tolerances import FLAT_TRIANGLE_REL, PARALLEL_EPS


@jit(inline="always")
def intersect_triangle(verts, tri, i, o, d, tmin, tmax):
    """Hit of ray (o, d) with triangle row ``i`` of ``tri`` ((n, 3) int: rows of ``verts``,
    (nv, 3) float64, holding v0, v1, v2).

    Returns ``(t, u, v)``: t = inf where missed; (u, v) the barycentrics of v1 and v2.
    """
    return intersect_triangle_rows(verts, tri[i, 0], tri[i, 1], tri[i, 2], o, d, tmin, tmax)


@jit(inline="always")
def intersect_triangle_rows(verts, a, b, c, o, d, tmin, tmax):
    """:func:`intersect_triangle` of the triangle whose v0, v1, v2 are rows a, b, c of
    ``verts`` (the BVH's leaves keep them, one memory access fewer a test)."""
    v0x = verts[a, 0]
    v0y = verts[a, 1]
    v0z = verts[a, 2]
    e1x = verts[b, 0] - v0x
    e1y = verts[b, 1] - v0y
    e1z = verts[b, 2] - v0z
    e2x = verts[c, 0] - v0x
    e2y = verts[c, 1] - v0y
    e2z = verts[c, 2] - v0z
    # p = d x e2
    px = d[1] * e2z - d[2] * e2y
    py = d[2] * e2x - d[0] * e2z
    pz = d[0] * e2y - d[1] * e2x
    det = e1x * px + e1y * py + e1z * pz
    if abs(det) < PARALLEL_EPS:
        return math.inf, 0.0, 0.0
    inv = 1.0 / det
    sx = o[0] - v0x
    sy = o[1] - v0y
    sz = o[2] - v0z
    u = (sx * px + sy * py + sz * pz) * inv
    if u < 0.0 or u > 1.0:
        return math.inf, 0.0, 0.0
    # q = s x e1
    qx = sy * e1z - sz * e1y
    qy = sz * e1x - sx * e1z
    qz = sx * e1y - sy * e1x
    v = (d[0] * qx + d[1] * qy + d[2] * qz) * inv
    if v < 0.0 or u + v > 1.0:
        return math.inf, 0.0, 0.0
    t = (e2x * qx + e2y * qy + e2z * qz) * inv
    if t > tmin and t < tmax:
        return t, u, v
    return math.inf, 0.0, 0.0


@jit(inline="always")
def corner_edges_and_normal(v0, v1, v2):
    """(e1, e2, n) of the triangle with corners v0, v1, v2 (3-tuples): its edges v1 - v0
    and v2 - v0 and their cross product e1 x e2, the normal as wound (unnormalised: twice
    the area). The one arithmetic for every layout of corners (:func:`edges_and_normal`,
    the rasteriser's soup)."""
    e1x = v1[0] - v0[0]
    e1y = v1[1] - v0[1]
    e1z = v1[2] - v0[2]
    e2x = v2[0] - v0[0]
    e2y = v2[1] - v0[1]
    e2z = v2[2] - v0[2]
    return ((e1x, e1y, e1z), (e2x, e2y, e2z),
            (e1y * e2z - e1z * e2y, e1z * e2x - e1x * e2z, e1x * e2y - e1y * e2x))


@jit(inline="always")
def edges_and_normal(verts, a, b, c):
    """:func:`corner_edges_and_normal` of the triangle whose v0, v1, v2 are rows a, b, c
    of ``verts``."""
    return corner_edges_and_normal((verts[a, 0], verts[a, 1], verts[a, 2]),
                                   (verts[b, 0], verts[b, 1], verts[b, 2]),
                                   (verts[c, 0], verts[c, 1], verts[c, 2]))


@jit(nrt=True)
def flat_triangles(verts, tri):
    """(n,) bool: the triangles of ``tri`` ((n, 3) rows of ``verts``) flat to rounding,
    |e1 x e2| <= FLAT_TRIANGLE_REL |e1| |e2| (zero area included), which no accelerator
    holds (their determinant is noise, tolerances.py). One pass, no temporaries: a mesh of
    a million triangles is checked in milliseconds."""
    n = tri.shape[0]
    out = np.empty(n, np.bool_)
    r2 = FLAT_TRIANGLE_REL * FLAT_TRIANGLE_REL
    for i in range(n):
        e1, e2, nm = edges_and_normal(verts, tri[i, 0], tri[i, 1], tri[i, 2])
        out[i] = dot(nm, nm) <= r2 * dot(e1, e1) * dot(e2, e2)
    return out
