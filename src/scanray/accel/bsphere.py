"""``bsphere``: every bounded primitive behind a tight bounding sphere.

Whitted (1980) bounded each object by a sphere: the cheap ray-sphere test runs first and
the real intersection only where it passes (counted in BOUND_TESTS / BOUND_HITS). Spheres
are their own bound and are tested directly. The spheres come from
:mod:`scanray.geometry.bsphere` (minimal enclosing spheres; a box's circumsphere). The
closest-hit query narrows the bound test to the best t found so far, so primitives behind
an already-found hit cost only the bound test.

Accelerator tuple ``A`` (common type of :mod:`scanray.accel`):

- ``fa`` (nb, 4) float64: bounding sphere (centre xyz, radius) of every bounded primitive.
- ``ia`` (nb, 1) int64: 1 where the primitive is a sphere (its own bound), else 0.
- ``prims`` (nb,) int64: the pids, in the order of ``S[S_BOUNDED]`` (same rows as fa).
- ``fp`` (1,), ``ip`` (1,): unused.
"""

from __future__ import annotations

import math

import numpy as np

from scanray._jit import jit
from scanray.accel import BSPHERE
from scanray.accel.prims import (
    any_unbounded,
    closer,
    finish_closest,
    intersect_prim,
    is_opaque,
)
from scanray.geometry.axial import axial_spheres
from scanray.geometry.bsphere import (
    box_spheres,
    polygon_spheres,
    ray_hits_bsphere,
    triangle_spheres,
)
from scanray.scene import layout as L
from scanray.scene.pack import axial_params, triangle_corners
from scanray.stats import BOUND_HITS, BOUND_TESTS


def bounding_spheres(S: tuple) -> np.ndarray:
    """(nb, 4) float64 bounding sphere of every bounded primitive, in S_BOUNDED order."""
    bnd = S[L.S_BOUNDED]
    kind = S[L.S_PRIM_KIND][bnd]
    ref = S[L.S_PRIM_REF][bnd]
    out = np.zeros((len(bnd), 4))
    sel = kind == L.SPHERE
    out[sel] = S[L.S_SPH][ref[sel]]
    sel = kind == L.TRIANGLE
    if sel.any():
        out[sel] = triangle_spheres(triangle_corners(S, ref[sel]))
    sel = kind == L.BOX
    if sel.any():
        out[sel] = box_spheres(S[L.S_BOX][ref[sel]])
    for k in (L.CYLINDER, L.CONE, L.DISC):
        sel = kind == k
        if sel.any():
            out[sel] = axial_spheres(*axial_params(S, k, ref[sel]))
    sel = kind == L.POLYGON
    if sel.any():
        out[sel] = polygon_spheres(S[L.S_POLY_VERTS], S[L.S_POLY_INFO],
                                   S[L.S_POLY_PLANE])[ref[sel]]
    return out


def build(packed, **_other) -> tuple:
    """Bounding spheres of ``packed`` (a PackedScene); takes no options of its own."""
    S = packed.arrays
    bnd = np.ascontiguousarray(S[L.S_BOUNDED], dtype=np.int64)
    own = (S[L.S_PRIM_KIND][bnd] == L.SPHERE).astype(np.int64).reshape(-1, 1)
    return (np.int64(BSPHERE), np.ascontiguousarray(bounding_spheres(S)), own, bnd,
            np.zeros(1), np.zeros(1, np.int64))


def describe(A: tuple) -> dict:
    """Size of the sphere table, for ``scanray info``."""
    own = int(A[2][:, 0].sum()) if len(A[2]) else 0
    return {"kind": "bsphere", "bounding_spheres": int(len(A[3]) - own),
            "spheres_tested_directly": own,
            "memory_bytes": int(sum(a.nbytes for a in A[1:]))}


@jit
def closest(A, S, o, d, tmin, tmax, cull, cnt):
    """(t, pid, u, v) of the closest hit; pid -1, t inf if none (same as brute force)."""
    fa = A[1]
    own = A[2]
    prims = A[3]
    best_t = tmax
    best_pid = -1
    best_u = 0.0
    best_v = 0.0
    for k in range(prims.shape[0]):
        if own[k, 0] == 0:
            cnt[BOUND_TESTS] += 1
            # a hit tying the best t may still win on pid: hence "<= best_t" in the bound
            if not ray_hits_bsphere(fa[k, 0], fa[k, 1], fa[k, 2], fa[k, 3], o, d, tmin,
                                    best_t):
                continue
            cnt[BOUND_HITS] += 1
        pid = prims[k]
        t, u, v = intersect_prim(S, pid, o, d, tmin, tmax, cull, cnt)
        if t < math.inf and closer(t, pid, best_t, best_pid):
            best_t, best_pid, best_u, best_v = t, pid, u, v
    return finish_closest(S, o, d, tmin, tmax, cull, cnt, best_t, best_pid, best_u, best_v)


@jit
def any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt):
    """pid of some primitive hit in (tmin, tmax) (opaque ones only if asked), else -1."""
    fa = A[1]
    own = A[2]
    prims = A[3]
    for k in range(prims.shape[0]):
        pid = prims[k]
        if opaque_only and not is_opaque(S, pid):
            continue
        if own[k, 0] == 0:
            cnt[BOUND_TESTS] += 1
            if not ray_hits_bsphere(fa[k, 0], fa[k, 1], fa[k, 2], fa[k, 3], o, d, tmin, tmax):
                continue
            cnt[BOUND_HITS] += 1
        t, _, _ = intersect_prim(S, pid, o, d, tmin, tmax, False, cnt)
        if t < math.inf:
            return pid
    return any_unbounded(S, o, d, tmin, tmax, opaque_only, cnt)
