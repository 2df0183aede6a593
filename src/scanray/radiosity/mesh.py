"""The scene as radiosity elements: primitives -> patches -> elements.

Cohen, Greenberg, Immel & Brock 1986 ("An efficient radiosity approach for realistic image
synthesis"): light is *shot* from patches, whose hemicube places the radiance of the whole
patch at its centre, and *gathered* at the smaller elements a patch is split into, so the
shading is as fine as the elements while the hemicubes drawn stay as few as the patches.

Everything is a triangle first, as the rasteriser sees it (raster/tessellate.py: polygons
ear-clipped, boxes as 12 triangles, spheres as icospheres); planes, which radiosity cannot
mesh, become squares of twice the scene's size under its centre. Each triangle of longest
edge ``l`` is split regularly into ``m^2`` patches, ``m = ceil(l / (k * patch_size))``, and
each patch into ``k^2`` elements (``k = elements_per_patch``), so no element edge exceeds
``patch_size``.

Sides: a surface lit on both sides carries two sets of elements, one facing each way (the
back copy wound the other way round), so light on one side of a wall never shows on the
other. Closed surfaces (spheres, boxes, closed meshes) and one-sided materials
(``two_sided = false``) get their front only: an open one-sided surface is then seen, lit and
in the way from its front side alone, as a back-face-culled surface in the rasteriser (the
Cornell box's walls, wound inward in the published data, need no outside).

Elements, struct of arrays, sorted by patch:

    P     : (ne, 9) float64  vertices v0, v1, v2, wound so that (v1-v0) x (v2-v0) is the side
    normal: (ne, 3) float64  unit normal of the lit side
    area  : (ne,) float64
    rho   : (ne, 3) float64  diffuse reflectance kd * C (C at the centroid)
    emit  : (ne, 3) float64  emitted radiance (the material's ``emission``)
    patch : (ne,) int64      the patch it belongs to
    pid   : (ne,) int64      the packed primitive it came from
    back  : (ne,) bool       the back copy of a two-sided surface (lit from its other side)
    key   : (ne, 3) int64    vertex index of each corner among the shared display vertices
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scanray.raster.tessellate import plane_quad, tessellate
from scanray.scene import layout as L

#: icosphere levels of spheres are capped here (1280 triangles)
MAX_SPHERE_LEVEL = 4
#: the default patch_size: this fraction of the scene's bounding-box diagonal
PATCH_SIZE_FRACTION = 1.0 / 24.0


@dataclass
class RadMesh:
    P: np.ndarray
    normal: np.ndarray
    area: np.ndarray
    rho: np.ndarray
    emit: np.ndarray
    patch: np.ndarray
    pid: np.ndarray
    key: np.ndarray
    n_vertices: int
    patch_first: np.ndarray  # (np + 1,) int64: elements of patch p are first[p]:first[p+1]
    patch_area: np.ndarray  # (np,) float64
    patch_centre: np.ndarray  # (np, 3) float64
    patch_normal: np.ndarray  # (np, 3) float64
    patch_P: np.ndarray  # (np, 9) float64 the patch triangles
    size: float  # the scene's bounding-box diagonal
    patch_size: float
    back: np.ndarray | None = None  # (ne,) bool, see the module docstring (None: all front)

    @property
    def n(self) -> int:
        return len(self.area)

    @property
    def n_patches(self) -> int:
        return len(self.patch_area)


def subdivision(m: int) -> np.ndarray:
    """(m^2, 3, 3) float64 barycentric weights of the corners of the m^2 triangles of a
    regular split of a triangle (each row of a corner: weights of v0, v1, v2), wound like
    the triangle."""
    out = []
    for i in range(m):
        for j in range(m - i):
            a = (i, j)
            out.append((a, (i + 1, j), (i, j + 1)))
            if j < m - 1 - i:
                out.append(((i + 1, j), (i + 1, j + 1), (i, j + 1)))
    w = np.array([[[1 - (i + j) / m, i / m, j / m] for i, j in t] for t in out])
    return w


def split(T: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split every triangle ``T[i]`` ((n, 9)) into ``m[i]^2`` (regular, wound alike);
    returns the pieces (sum m^2, 9) and the row of T each came from."""
    pieces, parent = [], []
    for mm in np.unique(m):
        sel = np.flatnonzero(m == mm)
        w = subdivision(int(mm))  # (s, 3, 3)
        v = T[sel].reshape(-1, 3, 3)  # (k, 3 corners, xyz)
        pieces.append(np.einsum("sab,kbc->ksac", w, v).reshape(-1, 9))
        parent.append(np.repeat(sel, len(w)))
    order = np.argsort(np.concatenate(parent), kind="stable")
    return np.concatenate(pieces)[order], np.concatenate(parent)[order]


def _areas_normals(T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    c = np.cross(T[:, 3:6] - T[:, 0:3], T[:, 6:9] - T[:, 0:3])
    ln = np.linalg.norm(c, axis=1)
    return 0.5 * ln, c / np.where(ln > 0, ln, 1.0)[:, None]


def _longest_edge(T: np.ndarray) -> np.ndarray:
    v = T.reshape(-1, 3, 3)
    return np.max(np.linalg.norm(v - np.roll(v, 1, axis=1), axis=2), axis=1)


def _colour(S: tuple, mi: np.ndarray, centroid: np.ndarray) -> np.ndarray:
    """Surface colour C of material rows ``mi`` at the element centroids: solid colours and
    the 3-D checker exactly; a texture by its mean texel (elements carry no uv)."""
    M = S[L.S_MAT]
    c = M[mi, L.MAT_COLOR:L.MAT_COLOR + 3].copy()
    pat = M[mi, L.MAT_PATTERN]
    chk = pat == L.PATTERN_CHECKER
    if chk.any():
        from scanray.shading.pattern import CHECKER_BIAS

        s = M[mi[chk], L.MAT_SCALE][:, None]
        k = np.floor(centroid[chk] / s + CHECKER_BIAS).sum(axis=1).astype(np.int64) & 1
        c2 = M[mi[chk], L.MAT_COLOR2:L.MAT_COLOR2 + 3]
        c[chk] = np.where(k[:, None] == 1, c2, c[chk])
    tex = pat == L.PATTERN_TEXTURE
    for r in np.unique(mi[tex]):
        ti = int(M[r, L.MAT_TEXTURE])
        if ti >= 0:
            a, w, h, _ = S[L.S_TEX_INFO][ti]
            c[mi == r] = S[L.S_TEX_TEXELS][a:a + w * h].mean(axis=0)
    return c


def default_patch_size(packed) -> float:
    size = float(np.linalg.norm(packed.bounds[1] - packed.bounds[0]))
    return max(size, 1e-9) * PATCH_SIZE_FRACTION


def sphere_level(radius: float, edge: float) -> int:
    """The coarsest icosphere level whose edges (about 1.05 r / 2^level) are under ``edge``,
    capped at MAX_SPHERE_LEVEL."""
    lv = 0
    while lv < MAX_SPHERE_LEVEL and 1.05 * radius / 2 ** lv > edge:
        lv += 1
    return lv


def build_mesh(packed, patch_size: float | None = None, elements_per_patch: int = 2) -> RadMesh:
    """Mesh ``packed`` (a scene.pack.PackedScene) into patches and elements."""
    S = packed.arrays
    size = float(np.linalg.norm(packed.bounds[1] - packed.bounds[0]))
    ps = default_patch_size(packed) if patch_size is None else float(patch_size)
    k = int(elements_per_patch)
    centre = 0.5 * (packed.bounds[0] + packed.bounds[1])
    sph = S[L.S_SPH]
    level = sphere_level(float(sph[:, 3].max()), k * ps) if len(sph) else 0
    soup = tessellate(packed, centre, level, cull=False)
    T, pid = soup.P, soup.PID
    kinds = S[L.S_PRIM_KIND][pid]
    planes = kinds == L.PLANE
    if planes.any():
        # an unbounded plane as a square twice the scene's size under its centre
        keep = ~planes
        quads, qpid = [], []
        for p in np.unique(pid[planes]):
            row = S[L.S_PLN][S[L.S_PRIM_REF][p]]
            quads.append(plane_quad(row[:3], row[3:], centre, max(size, 1e-9)))
            qpid += [p, p]
        T = np.concatenate([T[keep]] + quads)
        pid = np.concatenate([pid[keep], np.array(qpid, np.int64)])
    area, _ = _areas_normals(T)
    good = area > 1e-14 * max(size, 1e-9) ** 2
    T, pid = T[good], pid[good]
    # sides: the front of everything; the back of two-sided surfaces that are not closed
    M = S[L.S_MAT]
    mi = S[L.S_PRIM_MAT][pid]
    closed = (S[L.S_PRIM_FLAGS][pid] & L.FLAG_CLOSED) != 0
    back = np.flatnonzero(~closed & (M[mi, L.MAT_TWO_SIDED] != 0))
    flipped = T[back][:, [0, 1, 2, 6, 7, 8, 3, 4, 5]]
    T = np.concatenate([T, flipped])
    tri_pid = np.concatenate([pid, pid[back]])
    is_back = np.concatenate([np.zeros(len(pid), bool), np.ones(len(back), bool)])
    # patches, then elements (both sorted by their parent)
    m = np.maximum(np.ceil(_longest_edge(T) / (k * ps) - 1e-9), 1).astype(np.int64)
    PT, ptri = split(T, m)
    ET, epatch = split(PT, np.full(len(PT), k, np.int64))
    earea, enormal = _areas_normals(ET)
    epid = tri_pid[ptri[epatch]]
    eback = is_back[ptri[epatch]]
    emi = S[L.S_PRIM_MAT][epid]
    centroid = (ET[:, 0:3] + ET[:, 3:6] + ET[:, 6:9]) / 3.0
    rho = M[emi, L.MAT_KD][:, None] * _colour(S, emi, centroid)
    emit = M[emi, L.MAT_EMISSION:L.MAT_EMISSION + 3].copy()
    parea, pnormal = _areas_normals(PT)
    pcentre = (PT[:, 0:3] + PT[:, 3:6] + PT[:, 6:9]) / 3.0
    first = np.searchsorted(epatch, np.arange(len(PT) + 1))
    key, nv = vertex_keys(ET, enormal, emi, epid, eback, S, size)
    return RadMesh(P=np.ascontiguousarray(ET), normal=enormal, area=earea, rho=rho, emit=emit,
                   patch=epatch, pid=epid, key=key, n_vertices=nv, patch_first=first,
                   patch_area=parea, patch_centre=pcentre, patch_normal=pnormal,
                   patch_P=np.ascontiguousarray(PT), size=size,
                   patch_size=ps, back=eback)


def vertex_keys(ET, normal, mi, pid, back, S, size) -> tuple[np.ndarray, int]:
    """Shared display vertices: corners at the same place, of the same material, on the same
    side of the same smooth surface (a sphere, a smooth mesh) or of coplanar flat ones, are
    one vertex; creases, material edges (an emitter in a ceiling) and the two sides of a wall
    stay apart. Returns (ne, 3) int64 vertex indices and the vertex count."""
    q = max(size, 1e-9) * 1e-7  # positions within this are one point
    pos = np.round(ET.reshape(-1, 3) / q).astype(np.int64)
    smooth = (S[L.S_PRIM_KIND][pid] == L.SPHERE) | ((S[L.S_PRIM_FLAGS][pid] & L.FLAG_SMOOTH) != 0)
    group = np.where(smooth[:, None],
                     np.stack([-1 - S[L.S_PRIM_OBJ][pid], back.astype(np.int64),
                               np.zeros_like(pid)], axis=1),
                     np.round(normal * 1e4).astype(np.int64))
    rows = np.concatenate([pos, np.repeat(np.concatenate([group, mi[:, None]], axis=1), 3,
                                          axis=0)], axis=1)
    _, inv = np.unique(rows, axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    return inv.reshape(-1, 3).astype(np.int64), int(inv.max()) + 1 if len(inv) else 0

