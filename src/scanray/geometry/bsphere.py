"""Tight bounding spheres of bounded primitives, and the conservative ray-sphere test.

Constructions (each the minimal enclosing sphere of the primitive, or the box's circumsphere):

- triangle: the smallest sphere through or around its three vertices -- the circumsphere
  (centre in the triangle's plane) when the triangle is not obtuse, else the sphere on its
  longest edge as diameter (Ericson, *Real-Time Collision Detection*, 2005, 4.3.4).
- polygon: the minimal enclosing circle of its vertices in the polygon's plane, by Welzl's
  algorithm in its iterative form (Welzl 1991; de Berg et al., *Computational Geometry*,
  3rd ed., 4.7 "MiniDisc"), lifted to a sphere: the minimal ball of coplanar points is
  centred in their plane (reflecting it through the plane gives another minimal ball, and
  the minimal ball is unique).
- box: its circumsphere (centre, half the diagonal). A sphere is its own bound.
- cylinder, cone, disc: the minimal sphere of the two end circles
  (:func:`scanray.geometry.axial.axial_spheres`).

Every radius is finally recomputed as the largest distance from the centre to a vertex, so
containment holds to rounding whatever the arithmetic of the construction did.
"""

from __future__ import annotations

import math

import numpy as np

from scanray._jit import jit
from scanray.tolerances import BSPHERE_PAD_REL, CIRCLE_SLACK_REL


def triangle_spheres(tri: np.ndarray) -> np.ndarray:
    """Minimal enclosing spheres of triangles.

    tri : (n, 9) float64, vertices v0, v1, v2 per row.
    Returns (n, 4) float64: centre xyz, radius.
    """
    v = tri.reshape(-1, 3, 3)
    a, b, c = v[:, 0], v[:, 1], v[:, 2]
    u = b - a
    w = c - a
    uu = np.einsum("ij,ij->i", u, u)
    ww = np.einsum("ij,ij->i", w, w)
    uw = np.einsum("ij,ij->i", u, w)
    # the angle at each vertex is obtuse (or right) when its two edge vectors have dot <= 0
    obtuse_a = uw <= 0.0
    obtuse_b = np.einsum("ij,ij->i", a - b, c - b) <= 0.0
    obtuse_c = np.einsum("ij,ij->i", a - c, b - c) <= 0.0
    n = np.cross(u, w)
    nn = np.einsum("ij,ij->i", n, n)
    # circumcentre a + (|u|^2 (w x n) + |w|^2 (n x u)) / (2 |n|^2)
    with np.errstate(divide="ignore", invalid="ignore"):
        cc = a + (uu[:, None] * np.cross(w, n) + ww[:, None] * np.cross(n, u)) / (2.0 * nn[:, None])
    # obtuse or degenerate: the midpoint of the longest edge
    e = np.stack([uu, ww, np.einsum("ij,ij->i", c - b, c - b)], axis=1)
    longest = np.argmax(e, axis=1)
    mid = np.where((longest == 0)[:, None], (a + b) * 0.5,
                   np.where((longest == 1)[:, None], (a + c) * 0.5, (b + c) * 0.5))
    edge_case = obtuse_a | obtuse_b | obtuse_c | ~(nn > 0.0) | ~np.isfinite(cc).all(axis=1)
    centre = np.where(edge_case[:, None], mid, cc)
    r2 = np.max(np.sum((v - centre[:, None, :]) ** 2, axis=2), axis=1)
    return np.concatenate([centre, np.sqrt(r2)[:, None]], axis=1)


def box_spheres(box: np.ndarray) -> np.ndarray:
    """Circumspheres of axis-aligned boxes: box (n, 6) min, max -> (n, 4) centre, radius."""
    centre = (box[:, :3] + box[:, 3:]) * 0.5
    r = np.sqrt(np.sum((box[:, 3:] - centre) ** 2, axis=1))
    r = np.maximum(r, np.sqrt(np.sum((box[:, :3] - centre) ** 2, axis=1)))
    return np.concatenate([centre, r[:, None]], axis=1)


@jit
def _circle2(ax, ay, bx, by):
    """The circle with segment ab as diameter: (cx, cy, r^2)."""
    cx = 0.5 * (ax + bx)
    cy = 0.5 * (ay + by)
    return cx, cy, (ax - cx) ** 2 + (ay - cy) ** 2


@jit
def _circle3(ax, ay, bx, by, qx, qy):
    """The circle through a, b, q: (cx, cy, r^2); collinear points fall back to the widest
    pair as diameter (the minimal circle of collinear points)."""
    bx -= ax
    by -= ay
    qx -= ax
    qy -= ay
    den = 2.0 * (bx * qy - by * qx)
    if den == 0.0:
        c1 = _circle2(0.0, 0.0, bx, by)
        c2 = _circle2(0.0, 0.0, qx, qy)
        c3 = _circle2(bx, by, qx, qy)
        best = c1
        if c2[2] > best[2]:
            best = c2
        if c3[2] > best[2]:
            best = c3
        return best[0] + ax, best[1] + ay, best[2]
    bb = bx * bx + by * by
    qq = qx * qx + qy * qy
    ux = (qy * bb - by * qq) / den
    uy = (bx * qq - qx * bb) / den
    return ux + ax, uy + ay, ux * ux + uy * uy


@jit
def _inside(cx, cy, r2, px, py):
    """p within the circle, with a relative slack so rounding does not re-trigger a rebuild."""
    return (px - cx) ** 2 + (py - cy) ** 2 <= r2 * (1.0 + CIRCLE_SLACK_REL)


@jit
def min_circle(p):
    """Minimal enclosing circle of 2-D points (Welzl / MiniDisc, expected O(n) when the
    points come in random order).

    p : (m, 2) float64, m >= 1. Returns (cx, cy, r^2).
    """
    m = p.shape[0]
    cx, cy, r2 = p[0, 0], p[0, 1], 0.0
    for i in range(1, m):
        if _inside(cx, cy, r2, p[i, 0], p[i, 1]):
            continue
        # p_i lies on the boundary of the minimal circle of p_0..p_i
        cx, cy, r2 = p[i, 0], p[i, 1], 0.0
        for j in range(i):
            if _inside(cx, cy, r2, p[j, 0], p[j, 1]):
                continue
            # p_i and p_j both on the boundary
            cx, cy, r2 = _circle2(p[i, 0], p[i, 1], p[j, 0], p[j, 1])
            for k in range(j):
                if not _inside(cx, cy, r2, p[k, 0], p[k, 1]):
                    cx, cy, r2 = _circle3(p[i, 0], p[i, 1], p[j, 0], p[j, 1], p[k, 0], p[k, 1])
    return cx, cy, r2


@jit(nrt=True)
def _polygon_spheres(verts, info, plane, perm_key):
    n = info.shape[0]
    out = np.empty((n, 4))
    for q in range(n):
        a = info[q, 0]
        m = info[q, 1]
        nx, ny, nz = plane[q, 0], plane[q, 1], plane[q, 2]
        # orthonormal basis (e1, e2) of the polygon's plane
        if abs(nx) > 0.9:
            tx, ty, tz = 0.0, 1.0, 0.0
        else:
            tx, ty, tz = 1.0, 0.0, 0.0
        e1x = ty * nz - tz * ny
        e1y = tz * nx - tx * nz
        e1z = tx * ny - ty * nx
        inv = 1.0 / math.sqrt(e1x * e1x + e1y * e1y + e1z * e1z)
        e1x *= inv
        e1y *= inv
        e1z *= inv
        e2x = ny * e1z - nz * e1y
        e2y = nz * e1x - nx * e1z
        e2z = nx * e1y - ny * e1x
        ox, oy, oz = verts[a, 0], verts[a, 1], verts[a, 2]
        p = np.empty((m, 2))
        # vertices in a scrambled (but fixed) order: MiniDisc's expected linear time
        stride = perm_key if m % perm_key != 0 else 1
        for k in range(m):
            s = a + (k * stride) % m
            dx = verts[s, 0] - ox
            dy = verts[s, 1] - oy
            dz = verts[s, 2] - oz
            p[k, 0] = dx * e1x + dy * e1y + dz * e1z
            p[k, 1] = dx * e2x + dy * e2y + dz * e2z
        cx, cy, _ = min_circle(p)
        px = ox + cx * e1x + cy * e2x
        py = oy + cx * e1y + cy * e2y
        pz = oz + cx * e1z + cy * e2z
        r2 = 0.0
        for s in range(a, a + m):
            d2 = (verts[s, 0] - px) ** 2 + (verts[s, 1] - py) ** 2 + (verts[s, 2] - pz) ** 2
            r2 = max(r2, d2)
        out[q, 0] = px
        out[q, 1] = py
        out[q, 2] = pz
        out[q, 3] = math.sqrt(r2)
    return out


def polygon_spheres(verts: np.ndarray, info: np.ndarray, plane: np.ndarray) -> np.ndarray:
    """Minimal enclosing spheres of planar polygons.

    verts : (nv, 3) float64; info : (np, 2) int64 first vertex, count; plane : (np, 4) float64
    unit normal, offset. Returns (np, 4) float64: centre xyz, radius.
    """
    if len(info) == 0:
        return np.zeros((0, 4))
    # a stride coprime with every count visits each vertex once in a scrambled order
    return _polygon_spheres(verts, info, plane, 7919)


@jit
def ray_hits_bsphere(cx, cy, cz, r, o, d, tmin, tmax):
    """Could ray (o, d) meet anything inside the sphere (c, r) at some t in (tmin, tmax]?

    Conservative: the radius is grown by BSPHERE_PAD_REL of (r + |c - o|), which covers the
    rounding of this test and of the primitive's own routine. The distance from the centre
    to the line is taken from the perpendicular vector l = (c - o) - tc d rather than from
    |c - o|^2 - tc^2 |d|^2, which cancels catastrophically for far-away origins (Haines et
    al., "Precision Improvements for Ray/Sphere Intersection", Ray Tracing Gems, 2019).
    """
    ocx = cx - o[0]
    ocy = cy - o[1]
    ocz = cz - o[2]
    dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    if dd == 0.0:
        return False
    tc = (ocx * d[0] + ocy * d[1] + ocz * d[2]) / dd
    lx = ocx - tc * d[0]
    ly = ocy - tc * d[1]
    lz = ocz - tc * d[2]
    perp2 = lx * lx + ly * ly + lz * lz
    re = r + BSPHERE_PAD_REL * (r + math.sqrt(ocx * ocx + ocy * ocy + ocz * ocz))
    rr = re * re
    if perp2 > rr:
        return False
    h = math.sqrt((rr - perp2) / dd)
    return tc + h > tmin and tc - h <= tmax
