"""Everything in the packed scene as a triangle soup the rasteriser can draw.

Triangles are copied as they are; spheres become icospheres (vertices on the sphere, so the
tessellated surface lies inside it by at most the sagitta s_k r, :func:`sagitta`: 0.21 r at
level 0, 2.8e-4 r at level 5, a quarter of that a level finer); cylinders, cones and discs
become rings of 8 * 2**level segments with vertices on their circles (:func:`axial_triangles`,
:func:`disc_triangles`); boxes give 12 triangles;
polygons are ear-clipped (concave ones work); a plane becomes one large quad centred under
the eye, which the homogeneous clipper then cuts to the view volume.

Level of detail (:func:`sphere_levels`): each sphere gets the coarsest icosphere whose sagitta,
seen from the eye at the sphere's nearest distance |c - eye| - r, is under RASTER_LOD_PIXELS
(a quarter) of a pixel, capped at ``sphere_subdiv``; an eye inside or on a sphere gives it the
cap. A far sphere of a few pixels then costs 20..80 triangles instead of 20,480, so scenes of
thousands of spheres fit in memory. Cylinders, cones and discs follow the same rule
(:func:`lod_levels`) with their circles' sagitta (:func:`circle_sagitta`), their larger
radius, and their bounding sphere for the nearest distance. The level is fixed for the eye
given here (once per scene): a frame drawn from a nearer camera, and the shadow maps, see
the same polyhedra. The pixel is the one at the image centre; a pixel at angle phi off the
axis subtends cos^2 phi of that, so there the gap covers up to 1 / cos^2 phi quarter pixels
(0.43 pixel in the corners of a 45-degree 16:9 view).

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
from scanray.scene.pack import corner_attributes, triangle_corners
from scanray.tolerances import RASTER_LOD_PIXELS, RASTER_PLANE_EXTENT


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


@cache
def sagitta(level: int) -> float:
    """Largest gap between the unit sphere and icosphere(level): 1 - the least distance from
    the centre to a face. Every face's vertices lie on the sphere, so the foot of the centre
    on the face's plane is its circumcentre, inside the face because icosphere faces are
    acute: the plane distance is the face's distance. (About 1 - cos(theta/2) for theta the
    largest edge angle, a little more: the circumcentre is deeper than the edge midpoints.)"""
    v, f = icosphere(level)
    t = v[f]
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    d = np.abs(np.sum(n * t[:, 0], axis=1)) / np.linalg.norm(n, axis=1)
    return float(1.0 - d.min())


def lod_levels(size: np.ndarray, near: np.ndarray, pixel_angle: float, max_level: int,
               sag) -> np.ndarray:
    """(n,) int64: the smallest level k <= max_level with sag(k) size / near <
    RASTER_LOD_PIXELS * pixel_angle, else max_level (also where near <= 0).

    size : (n,) float64, the length the unit sagitta sag(k) scales by (a radius)
    near : (n,) float64, the nearest the surface comes to the eye
    sag  : level -> the gap between the unit shape and its level-k tessellation"""
    # angle per unit sagitta; inf where the eye is inside or on the shape
    with np.errstate(divide="ignore"):
        rel = np.where(near > 0, size / np.where(near > 0, near, 1.0), np.inf)
    limit = RASTER_LOD_PIXELS * pixel_angle
    level = np.full(len(size), max_level, dtype=np.int64)
    todo = np.ones(len(size), dtype=bool)
    for k in range(max_level):
        if not todo.any():
            break
        ok = todo & (sag(k) * rel < limit)
        level[ok] = k
        todo &= ~ok
    return level


def sphere_levels(centres: np.ndarray, radii: np.ndarray, eye: np.ndarray,
                  pixel_angle: float, max_level: int) -> np.ndarray:
    """(ns,) int64 icosphere level of each sphere: the smallest k <= max_level with
    s_k r / (|c - eye| - r) < RASTER_LOD_PIXELS * pixel_angle, else max_level.

    centres : (ns, 3) float64, radii : (ns,) float64, eye : (3,) float64
    pixel_angle : radians a pixel subtends at the image centre, 2 tan(fov/2) / height

    s_k r is the sagitta in scene units, |c - eye| - r the nearest the surface comes to the
    eye: their ratio bounds the angle the gap subtends (small-angle). An eye inside or on the
    sphere (nearest distance <= 0) gets max_level, as does one so near that no level is
    fine enough. Sagittas are computed only for the levels that end up used."""
    centres = np.asarray(centres, dtype=np.float64).reshape(-1, 3)
    radii = np.asarray(radii, dtype=np.float64).reshape(-1)
    near = np.linalg.norm(centres - eye, axis=1) - radii
    return lod_levels(radii, near, pixel_angle, max_level, sagitta)


def circle_segments(level: int) -> int:
    """Segments of a cylinder's, cone's or disc's circles at LOD ``level``: 8 * 2**level
    (level 5, the default cap, gives 256: a sagitta of 7.5e-5 r, finer than level-5
    icospheres' 2.8e-4 r)."""
    return 8 * 2 ** level


def circle_sagitta(level: int) -> float:
    """Gap between the unit circle and its inscribed circle_segments(level)-gon, 1 - cos(pi/n):
    every vertex lies on the circle, so the tessellated surface lies inside the true one."""
    return float(1.0 - np.cos(np.pi / circle_segments(level)))


def _ring(centre, e1, e2, r, phi):
    """(m, n + 1, 3) points centre + r (cos phi e1 + sin phi e2) and the unit radials."""
    rad = np.cos(phi)[None, :, None] * e1[:, None] + np.sin(phi)[None, :, None] * e2[:, None]
    return centre[:, None] + r[:, None, None] * rad, rad


def _tris(a, b, c):
    """(m, n, 9) triangles from three (m, n, 3) corner arrays."""
    return np.concatenate([a, b, c], axis=2)


def axial_triangles(base, axis, ref, h, r0, r1, capped, level):
    """Cylinders and cones (cylinders: r0 == r1) of one LOD level as (P, N, UV, shape):
    (k, 9) positions, (k, 9) unit shading normals, (k, 6) uv and (k,) int64 the row in the
    inputs each triangle came from; base, axis (unit), ref (m, 3), h, r0, r1 (m,) float64,
    capped (m,) bool.

    The side is n quads between the end rings (dropped halves where a radius is 0, the apex),
    normals the cone's gradient (geometry/cone.py), uv (phi / 2 pi, z / h); caps are fans
    with normals -axis and +axis, uv as discs. All wound outward."""
    n = circle_segments(level)
    phi = 2.0 * np.pi * np.arange(n + 1) / n
    e2 = np.cross(axis, ref)
    top = base + h[:, None] * axis
    B, rad = _ring(base, ref, e2, r0, phi)
    T, _ = _ring(top, ref, e2, r1, phi)
    k = ((r1 - r0) / h)[:, None, None]
    nrm = rad - k * axis[:, None]
    nrm /= np.linalg.norm(nrm, axis=2, keepdims=True)
    m = len(base)
    u = np.broadcast_to(phi / (2.0 * np.pi), (m, n + 1))
    j0, j1 = slice(0, n), slice(1, n + 1)

    def uvs(ua, va, ub, vb, uc, vc):
        return np.stack([ua, va, ub, vb, uc, vc], axis=2)

    zero, one = np.zeros((m, n)), np.ones((m, n))
    parts = [  # (P, N, UV, which shapes have it)
        (_tris(B[:, j0], B[:, j1], T[:, j1]), _tris(nrm[:, j0], nrm[:, j1], nrm[:, j1]),
         uvs(u[:, j0], zero, u[:, j1], zero, u[:, j1], one), r0 > 0),
        (_tris(B[:, j0], T[:, j1], T[:, j0]), _tris(nrm[:, j0], nrm[:, j1], nrm[:, j0]),
         uvs(u[:, j0], zero, u[:, j1], one, u[:, j0], one), r1 > 0)]
    um = (u[:, j0] + u[:, j1]) * 0.5  # the fan centre's u: its segment's middle
    for centre, ring, r, sign in ((base, B, r0, -1.0), (top, T, r1, 1.0)):
        c = np.broadcast_to(centre[:, None], (m, n, 3))
        a, b = (ring[:, j1], ring[:, j0]) if sign < 0 else (ring[:, j0], ring[:, j1])
        ua, ub = (u[:, j1], u[:, j0]) if sign < 0 else (u[:, j0], u[:, j1])
        cn = np.broadcast_to(sign * axis[:, None], (m, n, 3))
        parts.append((_tris(c, a, b), _tris(cn, cn, cn), uvs(um, one, ua, zero, ub, zero),
                      capped & (r > 0)))
    return _gather(parts, n)


def disc_triangles(centre, normal, ref, r, hole, level):
    """Discs (annuli where hole > 0) of one LOD level as (P, N, UV, shape), like
    :func:`axial_triangles`; wound like the normal, uv (phi / 2 pi, (r - rho) / (r - hole))."""
    n = circle_segments(level)
    phi = 2.0 * np.pi * np.arange(n + 1) / n
    e2 = np.cross(normal, ref)
    O, _ = _ring(centre, ref, e2, r, phi)
    inner, _ = _ring(centre, ref, e2, hole, phi)
    m = len(centre)
    u = np.broadcast_to(phi / (2.0 * np.pi), (m, n + 1))
    j0, j1 = slice(0, n), slice(1, n + 1)
    nn = np.broadcast_to(normal[:, None], (m, n, 3))
    nrm = _tris(nn, nn, nn)
    zero, one = np.zeros((m, n)), np.ones((m, n))
    parts = [
        (_tris(inner[:, j0], O[:, j0], O[:, j1]), nrm,
         np.stack([u[:, j0], one, u[:, j0], zero, u[:, j1], zero], axis=2), np.ones(m, bool)),
        (_tris(inner[:, j0], O[:, j1], inner[:, j1]), nrm,
         np.stack([u[:, j0], one, u[:, j1], zero, u[:, j1], one], axis=2), hole > 0)]
    return _gather(parts, n)


def _gather(parts, n):
    """Concatenate the parts' triangles of the shapes that have them (shape by shape)."""
    P, N, UV, ROW = [], [], [], []
    for p, nrm, uv, have in parts:
        P.append(p[have].reshape(-1, 9))
        N.append(nrm[have].reshape(-1, 9))
        UV.append(uv[have].reshape(-1, 6))
        ROW.append(np.repeat(np.flatnonzero(have), n))
    return np.concatenate(P), np.concatenate(N), np.concatenate(UV), np.concatenate(ROW)


def sphere_triangles(centres: np.ndarray, radii: np.ndarray, level: int
                     ) -> tuple[np.ndarray, np.ndarray]:
    """(ns * 20 * 4**level, 9) float64 positions and unit normals of icospheres of one level
    around each sphere (centres (ns, 3), radii (ns,)), sphere by sphere: the template is
    built once and scaled and moved by broadcasting."""
    iv, ifc = icosphere(level)
    un = iv[ifc].reshape(1, -1, 9)
    p = np.tile(centres, 3)[:, None, :] + radii[:, None, None] * un
    return p.reshape(-1, 9), np.broadcast_to(un, p.shape).reshape(-1, 9)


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


def _axial_soup(S, kind, pids, eye, pixel_angle, max_level):
    """(P, N, UV, PID) of the cylinders, cones or discs ``pids`` (all of ``kind``), each at
    the coarsest level whose circles' sagitta is under RASTER_LOD_PIXELS of a pixel seen
    from its nearest point (:func:`lod_levels`, the spheres' rule; the nearest point is
    bounded by the bounding sphere), or all at ``max_level`` without ``pixel_angle``."""
    from scanray.geometry.axial import axial_spheres
    from scanray.scene.pack import axial_params

    ref = S[L.S_PRIM_REF][pids]
    base, axis, h, r0, r1 = axial_params(S, kind, ref)
    if pixel_angle is None:
        levels = np.full(len(pids), max_level, dtype=np.int64)
    else:
        bs = axial_spheres(base, axis, h, r0, r1)
        near = np.linalg.norm(bs[:, :3] - eye, axis=1) - bs[:, 3]
        levels = lod_levels(np.maximum(r0, r1), near, pixel_angle, max_level, circle_sagitta)
    table, refcol = {L.CYLINDER: (S[L.S_CYL], L.CYL_REF), L.CONE: (S[L.S_CONE], L.CONE_REF),
                     L.DISC: (S[L.S_DISC], L.DISC_REF)}[kind]
    rows = table[ref]
    refs = rows[:, refcol:refcol + 3]
    out = []
    for lv in np.unique(levels):
        sel = np.flatnonzero(levels == lv)
        if kind == L.DISC:
            p, nrm, uv, row = disc_triangles(base[sel], axis[sel], refs[sel], r0[sel],
                                             rows[sel, L.DISC_HOLE], int(lv))
        else:
            capcol = L.CYL_CAPPED if kind == L.CYLINDER else L.CONE_CAPPED
            p, nrm, uv, row = axial_triangles(base[sel], axis[sel], refs[sel], h[sel], r0[sel],
                                              r1[sel], rows[sel, capcol] != 0.0, int(lv))
        out.append((p, nrm, uv, pids[sel][row]))
    return tuple(np.concatenate([o[i] for o in out]) for i in range(4))


def tessellate(packed, eye, sphere_subdiv: int = 5, cull: bool = True,
               pixel_angle: float | None = None, only: np.ndarray | None = None) -> TriSoup:
    """The packed scene's primitives as a :class:`TriSoup` (see the module docstring).

    sphere_subdiv : icosphere level of every sphere, or with ``pixel_angle`` the finest
    pixel_angle   : radians a pixel subtends (2 tan(fov/2) / height); given, each sphere's
                    level comes from :func:`sphere_levels`; None: all at ``sphere_subdiv``
    only          : (n,) bool over pids, the primitives to tessellate; None: all"""
    S = packed.arrays
    eye = np.asarray(eye, dtype=np.float64)
    kinds, refs = S[L.S_PRIM_KIND], S[L.S_PRIM_REF]
    if only is not None:
        kinds = np.where(only, kinds, -1)  # -1: no kind, so left out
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
        t = triangle_corners(S, r)
        nrm = face_normals(t)
        smooth = (flags[tri_pids] & L.FLAG_SMOOTH) != 0
        if smooth.any():
            nrm[smooth] = corner_attributes(S, tri_pids[smooth], 0)
        uv = np.zeros((len(t), 6))
        has_uv = (flags[tri_pids] & L.FLAG_UV) != 0
        if has_uv.any():
            uv[has_uv] = corner_attributes(S, tri_pids[has_uv], 1)
        add(t, nrm, tri_pids, uv)
    # the spheres, one block per level, in pid order within a level
    sph_pids = np.flatnonzero(kinds == L.SPHERE)
    if len(sph_pids):
        sph = S[L.S_SPH][refs[sph_pids]]
        if pixel_angle is None:
            levels = np.full(len(sph_pids), sphere_subdiv, dtype=np.int64)
        else:
            levels = sphere_levels(sph[:, :3], sph[:, 3], eye, pixel_angle, sphere_subdiv)
        for lv in np.unique(levels):
            sel = levels == lv
            t, nrm = sphere_triangles(sph[sel, :3], sph[sel, 3], int(lv))
            add(t, nrm, np.repeat(sph_pids[sel], 20 * 4 ** int(lv)))
    # cylinders, cones and discs, one block per kind and level
    for kind in (L.CYLINDER, L.CONE, L.DISC):
        pids = np.flatnonzero(kinds == kind)
        if len(pids):
            t, nrm, uv, tp = _axial_soup(S, kind, pids, eye, pixel_angle, sphere_subdiv)
            add(t, nrm, tp, uv)
    ext = None
    for pid in np.flatnonzero((kinds == L.PLANE) | (kinds == L.POLYGON) | (kinds == L.BOX)):
        k, r = kinds[pid], refs[pid]
        if k == L.BOX:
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
                   CAST=(mats[mi, L.MAT_PASSES] <= 0).astype(np.int8))
