"""The two-pass hybrid: a radiosity solution read by the ray tracer at its hits.

    pass 1  radiosity: the view-independent diffuse light of every surface (solve.py)
    pass 2  ray tracing: at each hit the diffuse light is looked up in the solution, and the
            view-dependent terms are traced on top: highlights (with shadow rays), mirror
            reflection and refraction (Wallace, Cohen & Greenberg 1987, "A two-pass solution
            to the rendering equation"; Sillion & Puech 1989)

No light is counted twice: at a hit the solution replaces Whitted's ambient and diffuse
terms (its own point-light, emitter and interreflected diffuse light), and the ray tracer
adds only what radiosity leaves out. The lookup is the radiosity display's own rule
(display.py): the element on the side the ray sees, its three corner radiances interpolated
with the hit's barycentrics in it, so a matte scene renders as ``--renderer radiosity``
does. Light reaching a diffuse surface by way of a mirror (a caustic) is in neither pass.

Finding the element of a hit: a uniform grid of cells over the elements, each cell listing
the elements whose box (grown by the search tolerance) touches it; at a point p the cell's
elements facing the ray are scored by distance to their plane plus distance outside their
edges, and the best within the tolerance wins. The tolerance covers the sagitta of a
tessellated sphere's facets; flat surfaces are meshed in their own plane (distance 0).

Tables (scene/layout.py S_RAD_*, empty when the ray tracer runs on its own):

    S_RAD_TRI   (ne, RAD_N) float64   v0, e1, e2, unit normal of the lit side, edge scale
    S_RAD_VL    (ne, 9) float64       reflected radiance at the three corners (rgb each)
    S_RAD_GRID  (8,) float64          grid origin xyz, 1 / cell size, nx, ny, nz, tolerance
    S_RAD_CELLS (ncells + 1,) int64   CSR offsets into S_RAD_ITEMS
    S_RAD_ITEMS (m,) int32            element indices
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from scanray._jit import jit
from scanray.scene import layout as L

#: cells in the grid at most (8 bytes each)
MAX_CELLS = 2_000_000
#: the search tolerance, as a fraction of the largest element edge
TOLERANCE_REL = 0.25


def with_radiosity(packed, solved):
    """``packed`` with the S_RAD_* tables of ``solved`` (a radiosity.render.Solved)."""
    mesh = solved.solution.mesh
    # the corners the display shows, less emission (a vertex is shared only within one
    # material, so its emission is its elements' own): the reflected radiance
    VL = (solved.VL.astype(np.float64) - mesh.emit[:, None, :]).reshape(-1, 9)
    tri, grid, cells, items = lookup_tables(mesh.P, mesh.normal, mesh.patch_size)
    S = list(packed.arrays)
    S[L.S_RAD_TRI], S[L.S_RAD_VL], S[L.S_RAD_GRID] = tri, np.ascontiguousarray(VL), grid
    S[L.S_RAD_CELLS], S[L.S_RAD_ITEMS] = cells, items
    return dataclasses.replace(packed, arrays=tuple(S))


def lookup_tables(P: np.ndarray, normal: np.ndarray, edge: float) -> tuple:
    """(S_RAD_TRI, S_RAD_GRID, S_RAD_CELLS, S_RAD_ITEMS) of the elements ``P`` ((ne, 9))."""
    ne = len(P)
    tri = np.zeros((ne, L.RAD_N))
    tri[:, L.RAD_V0:L.RAD_V0 + 3] = P[:, 0:3]
    tri[:, L.RAD_E1:L.RAD_E1 + 3] = P[:, 3:6] - P[:, 0:3]
    tri[:, L.RAD_E2:L.RAD_E2 + 3] = P[:, 6:9] - P[:, 0:3]
    tri[:, L.RAD_NORMAL:L.RAD_NORMAL + 3] = normal
    v = P.reshape(-1, 3, 3)
    longest = np.linalg.norm(v - np.roll(v, 1, axis=1), axis=2).max(axis=1)
    tri[:, L.RAD_EDGE] = longest
    tol = TOLERANCE_REL * float(longest.max()) if ne else 0.0
    lo = v.min(axis=1) - tol
    hi = v.max(axis=1) + tol
    origin = lo.min(axis=0) if ne else np.zeros(3)
    extent = (hi.max(axis=0) - origin) if ne else np.ones(3)
    # cells about twice the largest element, fewer if there would be too many
    extent = np.maximum(extent, 1e-9 * max(float(extent.max()), 1e-300))
    cell = max(2.0 * max(edge, float(longest.max()) if ne else 1.0),
               float(np.prod(extent) / MAX_CELLS) ** (1 / 3), 1e-300)
    dims = np.maximum(np.ceil(extent / cell).astype(np.int64), 1)
    grid = np.array([*origin, 1.0 / cell, *dims, tol], np.float64)
    c0 = np.clip(np.floor((lo - origin) / cell).astype(np.int64), 0, dims - 1)
    c1 = np.clip(np.floor((hi - origin) / cell).astype(np.int64), 0, dims - 1)
    cells, items = _bin(c0, c1, dims)
    return np.ascontiguousarray(tri), grid, cells, items


@jit(nrt=True)
def _bin(c0, c1, dims):
    """CSR cell lists of the elements whose cell ranges are c0..c1 (inclusive)."""
    nx, ny, nz = dims[0], dims[1], dims[2]
    count = np.zeros(nx * ny * nz + 1, np.int64)
    for e in range(c0.shape[0]):
        for i in range(c0[e, 0], c1[e, 0] + 1):
            for j in range(c0[e, 1], c1[e, 1] + 1):
                for k in range(c0[e, 2], c1[e, 2] + 1):
                    count[(k * ny + j) * nx + i + 1] += 1
    for c in range(1, count.shape[0]):
        count[c] += count[c - 1]
    fill = count[:-1].copy()
    items = np.empty(count[-1], np.int32)
    for e in range(c0.shape[0]):
        for i in range(c0[e, 0], c1[e, 0] + 1):
            for j in range(c0[e, 1], c1[e, 1] + 1):
                for k in range(c0[e, 2], c1[e, 2] + 1):
                    c = (k * ny + j) * nx + i
                    items[fill[c]] = e
                    fill[c] += 1
    return count, items


@jit
def radiosity_at(S, p, d):
    """(found, reflected radiance rgb) of the solution at the hit point p of a ray going d:
    the element seen there (facing against d), interpolated from its corners."""
    T = S[L.S_RAD_TRI]
    G = S[L.S_RAD_GRID]
    cells = S[L.S_RAD_CELLS]
    items = S[L.S_RAD_ITEMS]
    inv = G[3]
    nx, ny, nz = int(G[4]), int(G[5]), int(G[6])
    tol = G[7]
    i = min(max(int(math.floor((p[0] - G[0]) * inv)), 0), nx - 1)
    j = min(max(int(math.floor((p[1] - G[1]) * inv)), 0), ny - 1)
    k = min(max(int(math.floor((p[2] - G[2]) * inv)), 0), nz - 1)
    c = (k * ny + j) * nx + i
    best = -1
    best_score = math.inf
    b1_best = 0.0
    b2_best = 0.0
    for a in range(cells[c], cells[c + 1]):
        e = items[a]
        nxe = T[e, L.RAD_NORMAL]
        nye = T[e, L.RAD_NORMAL + 1]
        nze = T[e, L.RAD_NORMAL + 2]
        if nxe * d[0] + nye * d[1] + nze * d[2] >= 0.0:
            continue  # its lit side faces away from the ray
        wx = p[0] - T[e, L.RAD_V0]
        wy = p[1] - T[e, L.RAD_V0 + 1]
        wz = p[2] - T[e, L.RAD_V0 + 2]
        h = wx * nxe + wy * nye + wz * nze
        if abs(h) > tol:
            continue
        # barycentrics of p's projection on the element's plane
        e1x, e1y, e1z = T[e, L.RAD_E1], T[e, L.RAD_E1 + 1], T[e, L.RAD_E1 + 2]
        e2x, e2y, e2z = T[e, L.RAD_E2], T[e, L.RAD_E2 + 1], T[e, L.RAD_E2 + 2]
        d00 = e1x * e1x + e1y * e1y + e1z * e1z
        d01 = e1x * e2x + e1y * e2y + e1z * e2z
        d11 = e2x * e2x + e2y * e2y + e2z * e2z
        d20 = wx * e1x + wy * e1y + wz * e1z
        d21 = wx * e2x + wy * e2y + wz * e2z
        den = d00 * d11 - d01 * d01
        if den <= 0.0:
            continue
        b1 = (d11 * d20 - d01 * d21) / den
        b2 = (d00 * d21 - d01 * d20) / den
        out = max(0.0, -b1, -b2, b1 + b2 - 1.0) * T[e, L.RAD_EDGE]
        score = abs(h) + out
        if score < best_score:
            best_score = score
            best = e
            b1_best = b1
            b2_best = b2
    if best < 0 or best_score > tol:
        return False, (0.0, 0.0, 0.0)
    # clamp to the element (a point just past an edge takes the edge's value)
    b1 = max(b1_best, 0.0)
    b2 = max(b2_best, 0.0)
    s = b1 + b2
    if s > 1.0:
        b1 /= s
        b2 /= s
    b0 = 1.0 - b1 - b2
    V = S[L.S_RAD_VL]
    return True, (b0 * V[best, 0] + b1 * V[best, 3] + b2 * V[best, 6],
                  b0 * V[best, 1] + b1 * V[best, 4] + b2 * V[best, 7],
                  b0 * V[best, 2] + b1 * V[best, 5] + b2 * V[best, 8])
