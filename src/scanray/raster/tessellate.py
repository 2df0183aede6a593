"""Everything in the packed scene as a triangle soup the rasteriser can draw.

Triangles are copied as they are; spheres become icospheres (vertices on the sphere, so the
tessellated surface lies inside it by at most the sagitta, ~2e-4 r at level 5); boxes give
12 triangles; polygons are ear-clipped (concave ones work); a plane becomes one large quad
centred under the eye, which the homogeneous clipper then cuts to the view volume.

The soup (struct of arrays, one row per triangle, three vertices each, no sharing):

    P    : (nt, 9) float64  world positions v0, v1, v2
    N    : (nt, 9) float64  unit shading normals at v0, v1, v2
    UV   : (nt, 6) float64  texture coordinates (zero where the primitive has none)
    PID  : (nt,)   int64    the packed primitive each triangle came from
    CULL : (nt,)   int8     1 where back faces may be culled (closed and one-sided)
    CAST : (nt,)   int8     1 where it casts shadows (opaque: kt == 0)

Every triangle is wound so that (v1 - v0) x (v2 - v0) points to the primitive's outside (the
plane's / polygon's normal), the convention of the packed triangles.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from scanray.scene import layout as L
from scanray.tolerances import RASTER_PLANE_EXTENT


@dataclass
class TriSoup:
    P: np.ndarray
    N: np.ndarray
    UV: np.ndarray
    PID: np.ndarray
    CULL: np.ndarray
    CAST: np.ndarray

    @property
    def n(self) -> int:
        return len(self.PID)


@cache
def icosphere(level: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit icosphere: (nv, 3) float64 vertices on the sphere, (20 * 4**level, 3) int64
    faces wound outward. Each level splits every triangle in four at its edge midpoints."""
    p = (1 + 5 ** 0.5) / 2
    v = np.array([[-1, p, 0], [1, p, 0], [-1, -p, 0], [1, -p, 0], [0, -1, p], [0, 1, p],
                  [0, -1, -p], [0, 1, -p], [p, 0, -1], [p, 0, 1], [-p, 0, -1], [-p, 0, 1]],
                 dtype=np.float64)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9],
                  [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2],
                  [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10],
                  [8, 6, 7], [9, 8, 1]], dtype=np.int64)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    for _ in range(level):
        # one midpoint per undirected edge, shared by its two faces
        e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
        key = np.sort(e, axis=1)
        uniq, inv = np.unique(key, axis=0, return_inverse=True)
        mid = v[uniq[:, 0]] + v[uniq[:, 1]]
        mid /= np.linalg.norm(mid, axis=1, keepdims=True)
        m = len(v) + inv.reshape(3, -1)  # midpoint index of edges 01, 12, 20 per face
        v = np.concatenate([v, mid])
        a, b, c = f[:, 0], f[:, 1], f[:, 2]
        m01, m12, m20 = m[0], m[1], m[2]
        f = np.concatenate([np.stack([a, m01, m20], 1), np.stack([b, m12, m01], 1),
                            np.stack([c, m20, m12], 1), np.stack([m01, m12, m20], 1)])
    return v, f


def box_triangles(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(12, 9) float64: the box's faces, two triangles each, wound outward."""
    c = np.array([[hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1],
                   hi[2] if i & 4 else lo[2]] for i in range(8)])
    # corners of each face in counter-clockwise order seen from outside
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    idx = [t for a, b, cc, d in quads for t in ((a, b, cc), (a, cc, d))]
    return c[np.array(idx)].reshape(12, 9)


def _cross2(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))


def ear_clip(q: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangulate a simple polygon given counter-clockwise in 2-D ((n, 2) float64) by ear
    clipping (Meisters 1975; O'Rourke, Computational Geometry in C, 1.6): repeatedly cut off
    a convex vertex whose triangle holds no other vertex. Returns n - 2 index triples, CCW.
    Degenerate input (collinear runs, self-touching) falls back to cutting the best ear."""
    idx = list(range(len(q)))
    out = []
    while len(idx) > 3:
        n = len(idx)
        best, best_area = None, -np.inf
        for k in range(n):
            a, b, c = idx[k - 1], idx[k], idx[(k + 1) % n]
            area = _cross2(q[a], q[b], q[c])
            if area <= 0:
                continue  # reflex or flat: not an ear
            inside = False
            for j in idx:
                if j in (a, b, c):
                    continue
                p = q[j]
                if (_cross2(q[a], q[b], p) >= 0 and _cross2(q[b], q[c], p) >= 0
                        and _cross2(q[c], q[a], p) >= 0):
                    inside = True
                    break
            if not inside:
                best = k
                break
            if area > best_area:
                best_area, best = area, k
        if best is None:
            best = 0  # all flat: any cut keeps the area (zero)
        k = best
        out.append((idx[k - 1], idx[k], idx[(k + 1) % n]))
        del idx[k]
    out.append((idx[0], idx[1], idx[2]))
    return out


def polygon_triangles(v: np.ndarray, n: np.ndarray) -> np.ndarray:
    """(len(v) - 2, 9) float64: polygon ``v`` ((k, 3), plane normal ``n``) ear-clipped in
    the projection that drops the normal's dominant axis, wound like the normal."""
    ax = int(np.argmax(np.abs(n)))
    a0, a1 = [(1, 2), (2, 0), (0, 1)][ax]
    q = v[:, [a0, a1]]
    # looking down -n the projection is CCW iff the normal's dominant component is positive
    flip = n[ax] < 0
    order = np.arange(len(v))[::-1] if flip else np.arange(len(v))
    tris = ear_clip(q[order])
    # the ears are counter-clockwise in the projection: wound like +axis, so flip them back
    t = np.array([[order[i] for i in (tr[::-1] if flip else tr)] for tr in tris])
    return v[t].reshape(-1, 9)


def plane_quad(p0: np.ndarray, n: np.ndarray, eye: np.ndarray, extent: float) -> np.ndarray:
    """(2, 9) float64: a square of half-side ``extent`` on the plane (p0, n), centred at the
    foot of the eye, wound like n. The clipper cuts it to the view volume."""
    foot = eye - np.dot(eye - p0, n) * n
    t = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    t /= np.linalg.norm(t)
    b = np.cross(n, t)  # (t, b, n) right-handed: t x b = n
    c = [foot + extent * (sx * t + sy * b) for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    return np.array([[*c[0], *c[1], *c[2]], [*c[0], *c[2], *c[3]]])


def plane_extent(bounds: np.ndarray, eye: np.ndarray, planes: np.ndarray) -> float:
    """Half-side of the plane quads: far enough that the quad's edge is below a pixel from
    the horizon (RASTER_PLANE_EXTENT times the scene's size, eye included)."""
    pts = np.concatenate([bounds, eye[None]])
    size = float(np.linalg.norm(pts.max(0) - pts.min(0)))
    h = float(np.max(np.abs(np.sum((eye - planes[:, :3]) * planes[:, 3:], axis=1)))) \
        if len(planes) else 0.0
    return RASTER_PLANE_EXTENT * max(size, h, 1e-3)


def tessellate(packed, eye, sphere_subdiv: int = 5, cull: bool = True) -> TriSoup:
    """The packed scene's primitives as a :class:`TriSoup` (see the module docstring)."""
    S = packed.arrays
    eye = np.asarray(eye, dtype=np.float64)
    kinds, refs = S[L.S_PRIM_KIND], S[L.S_PRIM_REF]
    mats = S[L.S_MAT]
    flags = S[L.S_PRIM_FLAGS]
    P, N, UV, PID = [], [], [], []

    def face_normals(t):
        fn = np.cross(t[:, 3:6] - t[:, 0:3], t[:, 6:9] - t[:, 0:3])
        ln = np.linalg.norm(fn, axis=1, keepdims=True)
        fn = np.where(ln > 0, fn / np.where(ln > 0, ln, 1.0), 0.0)
        return np.tile(fn, 3)

    def add(t, nrm, pid, uv=None):
        P.append(t)
        N.append(nrm)
        UV.append(np.zeros((len(t), 6)) if uv is None else uv)
        PID.append(np.full(len(t), pid, dtype=np.int64) if np.isscalar(pid) else pid)

    # the mesh triangles in one block, in pid order
    tri_pids = np.flatnonzero(kinds == L.TRIANGLE)
    if len(tri_pids):
        r = refs[tri_pids]
        t = S[L.S_TRI][r]
        nrm = face_normals(t)
        smooth = (flags[tri_pids] & L.FLAG_SMOOTH) != 0
        nrm[smooth] = S[L.S_TRI_NORMALS][r[smooth]]
        uv = np.where(((flags[tri_pids] & L.FLAG_UV) != 0)[:, None], S[L.S_TRI_UV][r], 0.0)
        add(t, nrm, tri_pids, uv)
    iv, ifc = icosphere(sphere_subdiv)
    ext = None
    for pid in np.flatnonzero(kinds != L.TRIANGLE):
        k, r = kinds[pid], refs[pid]
        if k == L.SPHERE:
            c, rad = S[L.S_SPH][r, :3], S[L.S_SPH][r, 3]
            un = iv[ifc].reshape(-1, 9)
            add(np.tile(c, 3) + rad * un, un, pid)
        elif k == L.BOX:
            t = box_triangles(S[L.S_BOX][r, :3], S[L.S_BOX][r, 3:])
            add(t, face_normals(t), pid)
        elif k == L.POLYGON:
            a, cnt = S[L.S_POLY_INFO][r]
            n = S[L.S_POLY_PLANE][r, :3]
            t = polygon_triangles(S[L.S_POLY_VERTS][a:a + cnt], n)
            add(t, np.tile(n, (len(t), 3)), pid)
        elif k == L.PLANE:
            if ext is None:
                ext = plane_extent(packed.bounds, eye, S[L.S_PLN])
            n = S[L.S_PLN][r, 3:]
            add(plane_quad(S[L.S_PLN][r, :3], n, eye, ext), np.tile(n, (2, 3)), pid)
    if not P:
        z = np.zeros((0, 9))
        return TriSoup(z, z.copy(), np.zeros((0, 6)), np.zeros(0, np.int64),
                       np.zeros(0, np.int8), np.zeros(0, np.int8))
    pid = np.concatenate(PID)
    mi = S[L.S_PRIM_MAT][pid]
    closed = (flags[pid] & L.FLAG_CLOSED) != 0
    one_sided = mats[mi, L.MAT_TWO_SIDED] == 0
    return TriSoup(P=np.ascontiguousarray(np.concatenate(P)),
                   N=np.ascontiguousarray(np.concatenate(N)),
                   UV=np.ascontiguousarray(np.concatenate(UV)), PID=pid,
                   CULL=(closed & one_sided & cull).astype(np.int8),
                   CAST=(mats[mi, L.MAT_KT] <= 0).astype(np.int8))
