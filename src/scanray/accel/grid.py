"""``grid``: a uniform grid over the scene's bounds, walked by 3D-DDA.

Amanatides & Woo (1987), "A fast voxel traversal algorithm for ray tracing", Eurographics;
the resolution heuristic of Cleary & Wyvill (1988) / pbrt-v1's GridAccel, in the
"cells = lambda * N" form of Ize et al. (2007), "Grid creation strategies for efficient ray
tracing", IEEE RT'07.

Every bounded primitive goes into every cell its box (grown by the cell pad, see
:mod:`scanray.accel.cells`) overlaps. A ray walks the cells it crosses, in order; the best
hit so far is kept over all primitives tested (tie rule of :mod:`scanray.accel`), and the
walk stops after the first cell whose exit t is >= that best t (proof in ``cells``). A
primitive met again in the next cell is not retested: a primitive's cells along a ray are
consecutive (its cells form an index box and the DDA's indices are monotone per axis), so
"was it in the previous cell" is a complete mailbox, answered by merging two sorted lists.

Accelerator tuple ``A`` (common type of :mod:`scanray.accel`):

- ``fa`` (3, 3) float64: grid min corner, grid max corner, cell size (x, y, z).
- ``ia`` (1, 3) int64: resolution nx, ny, nz; cell (i, j, k) is number i + nx (j + ny k).
- ``prims`` (refs,) int64: pids of every cell, cell after cell, increasing within a cell.
- ``fp`` (2,) float64: the lambda used (nan for an explicit resolution), the pad.
- ``ip`` (cells + 1,) int64: cell c holds ``prims[ip[c]:ip[c + 1]]``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from scanray._jit import jit
from scanray.accel import GRID
from scanray.accel.cells import enter_root, padded_boxes, test_cell
from scanray.accel.prims import (
    any_unbounded,
    finish_closest,
)
from scanray.errors import SceneError
from scanray.stats import NODES

#: Default cells per primitive. Ize et al. (2007) find 2..8 best for uniform grids; the
#: sweep in benchmarks/accel.py (part b) puts the time minimum between 1 and 4 on the bunny
#: and on 10k spheres (tests per ray keep falling with lambda, cells per ray keep rising).
GRID_LAMBDA = 4.0
#: Largest resolution along one axis, and largest cell count (offsets are int64: 8 bytes a
#: cell, 256 MiB at this cap).
MAX_AXIS = 4096
MAX_CELLS = 2**25
#: Reference budget (8 bytes each: 512 MiB). Many huge overlapping primitives and a large
#: lambda can exceed it: the heuristic then halves lambda until the grid fits; an explicit
#: resolution that does not fit is an error.
MAX_REFS = 2**26


def _lambda_option(value) -> float:
    if value is None:
        return GRID_LAMBDA
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise SceneError(f"must be a number > 0, got {value!r}", "options", "grid_lambda")
    lam = float(value)
    if not (math.isfinite(lam) and lam > 0.0):
        raise SceneError(f"must be a number > 0, got {value!r}", "options", "grid_lambda")
    return lam


def _resolution_option(value) -> np.ndarray | None:
    """None, an int n (n x n x n), three ints, or the text "n" / "nx,ny,nz" / "nxXnyXnz"."""
    if value is None:
        return None
    bad = SceneError(f"expected a positive integer or three of them (nx, ny, nz) each at "
                     f"most {MAX_AXIS}, with at most {MAX_CELLS} cells, got {value!r}",
                     "options", "grid_resolution")
    if isinstance(value, str):
        parts = value.replace("x", ",").replace("X", ",").split(",")
        try:
            items = [int(p.strip()) for p in parts]
        except ValueError:
            raise bad from None
    elif isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        items = [int(value)]
    elif isinstance(value, Sequence) or isinstance(value, np.ndarray):
        items = list(value)
        if not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in items):
            raise bad
        items = [int(v) for v in items]
    else:
        raise bad
    if len(items) == 1:
        items = items * 3
    if len(items) != 3 or not all(1 <= v <= MAX_AXIS for v in items) or \
            items[0] * items[1] * items[2] > MAX_CELLS:
        raise bad
    return np.array(items, dtype=np.int64)


def heuristic_resolution(extent: np.ndarray, n: int, lam: float) -> np.ndarray:
    """Cells as close to cubes as the bounds allow, about ``lam * n`` of them.

    extent : (3,) float64 grid size. An axis too thin for one cube-sized cell gets one cell
    and the others share the budget (so flat scenes get a fine 2-D grid, not a sliver).
    Returns (3,) int64, each in 1..MAX_AXIS, product <= MAX_CELLS.
    """
    target = lam * max(n, 1)
    res = np.ones(3, dtype=np.int64)
    active = extent > 0.0
    while active.any():
        k = int(active.sum())
        s = (target / float(np.prod(extent[active]))) ** (1.0 / k)
        r = extent * s
        thin = active & (r < 1.0)
        if thin.any():
            active &= ~thin
            continue
        res[active] = np.maximum(1, np.rint(r[active])).astype(np.int64)
        break
    res = np.minimum(res, MAX_AXIS)
    while int(np.prod(res)) > MAX_CELLS:
        res = np.maximum(1, res * 0.9).astype(np.int64)
    return res


@jit
def _index_range(bmin, bmax, lo, cw, n):
    """Inclusive range of cell indices along one axis that [bmin, bmax] overlaps."""
    i0 = int(math.floor((bmin - lo) / cw))
    i1 = int(math.floor((bmax - lo) / cw))
    return min(max(i0, 0), n - 1), min(max(i1, 0), n - 1)


@jit(nrt=True)
def count_cells(boxes, lo, cw, res):
    """Pass 1: references per cell. Returns (cells,) int64."""
    nx, ny = res[0], res[1]
    counts = np.zeros(res[0] * res[1] * res[2], np.int64)
    for p in range(boxes.shape[0]):
        i0, i1 = _index_range(boxes[p, 0], boxes[p, 3], lo[0], cw[0], res[0])
        j0, j1 = _index_range(boxes[p, 1], boxes[p, 4], lo[1], cw[1], res[1])
        k0, k1 = _index_range(boxes[p, 2], boxes[p, 5], lo[2], cw[2], res[2])
        for k in range(k0, k1 + 1):
            for j in range(j0, j1 + 1):
                for i in range(i0, i1 + 1):
                    counts[i + nx * (j + ny * k)] += 1
    return counts


@jit(nrt=True)
def fill_cells(boxes, pids, lo, cw, res, offsets):
    """Pass 2 (after the prefix sum ``offsets``): the pids of every cell, in pid order."""
    nx, ny = res[0], res[1]
    out = np.empty(offsets[-1], np.int64)
    cursor = offsets[:-1].copy()
    for p in range(boxes.shape[0]):
        i0, i1 = _index_range(boxes[p, 0], boxes[p, 3], lo[0], cw[0], res[0])
        j0, j1 = _index_range(boxes[p, 1], boxes[p, 4], lo[1], cw[1], res[1])
        k0, k1 = _index_range(boxes[p, 2], boxes[p, 5], lo[2], cw[2], res[2])
        for k in range(k0, k1 + 1):
            for j in range(j0, j1 + 1):
                for i in range(i0, i1 + 1):
                    c = i + nx * (j + ny * k)
                    out[cursor[c]] = pids[p]
                    cursor[c] += 1
    return out


def build(packed, grid_lambda=None, grid_resolution=None, **_other) -> tuple:
    """The grid over ``packed`` (a PackedScene); options meant for others are ignored.

    grid_lambda : float > 0, cells per primitive for the heuristic (default GRID_LAMBDA).
    grid_resolution : explicit resolution, overrides the heuristic (see _resolution_option).
    """
    lam = _lambda_option(grid_lambda)
    explicit = _resolution_option(grid_resolution)
    boxes, pids, lo, hi, pad = padded_boxes(packed)
    extent = hi - lo
    if len(pids) == 0:
        res = np.ones(3, np.int64)
        extent = np.ones(3)
    elif explicit is not None:
        res = explicit
    else:
        res = heuristic_resolution(extent, len(pids), lam)
    while True:
        cw = np.where(extent > 0.0, extent / res, 1.0)
        counts = count_cells(boxes, lo, cw, res)
        total = int(counts.sum())
        if total <= MAX_REFS or int(np.prod(res)) == 1:
            break
        if explicit is not None:
            raise SceneError(f"a {res[0]}x{res[1]}x{res[2]} grid would hold {total} primitive "
                             f"references (limit {MAX_REFS}); choose a coarser one or use bvh",
                             "options", "grid_resolution")
        lam *= 0.5
        res = heuristic_resolution(extent, len(pids), lam)
    offsets = np.zeros(len(counts) + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    prims = fill_cells(boxes, pids, lo, cw, res, offsets)
    fa = np.ascontiguousarray(np.stack([lo, lo + extent, cw]))
    fp = np.array([math.nan if explicit is not None else lam, pad])
    return (np.int64(GRID), fa, res.reshape(1, 3).copy(), prims, fp, offsets)


def describe(A: tuple) -> dict:
    """Size and shape of a grid, for ``scanray info``."""
    res = [int(x) for x in A[2][0]]
    counts = np.diff(A[5])
    n_prims = len(np.unique(A[3])) if len(A[3]) else 0
    return {
        "kind": "grid", "resolution": res, "cells": int(np.prod(res)),
        "empty_cells": int((counts == 0).sum()), "references": int(len(A[3])),
        "references_per_prim": float(len(A[3]) / n_prims) if n_prims else 0.0,
        "max_prims_in_cell": int(counts.max()) if len(counts) else 0,
        "lambda": None if math.isnan(A[4][0]) else float(A[4][0]),
        "memory_bytes": int(sum(a.nbytes for a in A[1:])),
    }


@jit
def _axis_start(o, d, inv, t0, lo, cw, n):
    """Cell index, step and the t of the next cell face along one axis, from t0."""
    i = int(math.floor((o + t0 * d - lo) / cw)) if d != 0.0 else int(math.floor((o - lo) / cw))
    i = min(max(i, 0), n - 1)
    if d > 0.0:
        return i, 1, (lo + (i + 1) * cw - o) * inv
    if d < 0.0:
        return i, -1, (lo + i * cw - o) * inv
    return i, 0, math.inf


@jit
def _axis_next(i, step, o, inv, lo, cw):
    """t of the far face of cell ``i`` along one axis (recomputed, not accumulated, so
    long walks do not drift)."""
    if step > 0:
        return (lo + (i + 1) * cw - o) * inv
    return (lo + i * cw - o) * inv


@jit(inline="always")
def _walk(A, S, o, d, tmin, tmax, cull, any_mode, opaque_only, cnt):
    """The DDA walk shared by both queries: closest (t, pid, u, v), or with ``any_mode`` the
    first blocker found (pid >= 0) -- pid -1 and t = tmax when nothing is found."""
    fa = A[1]
    res = A[2]
    prims = A[3]
    offs = A[5]
    best_t = tmax
    best_pid = -1
    best_u = 0.0
    best_v = 0.0
    entered, inv, t0, t1 = enter_root(prims.shape[0], fa[0, 0], fa[0, 1], fa[0, 2], fa[1, 0],
                                      fa[1, 1], fa[1, 2], o, d, tmin, tmax)
    if not entered:
        return best_t, best_pid, best_u, best_v
    nx = res[0, 0]
    ny = res[0, 1]
    nz = res[0, 2]
    ix, sx, tx = _axis_start(o[0], d[0], inv[0], t0, fa[0, 0], fa[2, 0], nx)
    iy, sy, ty = _axis_start(o[1], d[1], inv[1], t0, fa[0, 1], fa[2, 1], ny)
    iz, sz, tz = _axis_start(o[2], d[2], inv[2], t0, fa[0, 2], fa[2, 2], nz)
    prev = -1
    while True:
        cnt[NODES] += 1
        cell = ix + nx * (iy + ny * iz)
        pa = 0
        pb = 0
        if prev >= 0:
            pa = offs[prev]
            pb = offs[prev + 1]
        found, best_t, best_pid, best_u, best_v = test_cell(
            S, prims, offs[cell], offs[cell + 1], pa, pb, o, d, tmin, tmax, cull, any_mode,
            opaque_only, cnt, best_t, best_pid, best_u, best_v)
        if found:
            return best_t, best_pid, best_u, best_v
        # leave through the nearest face; stop once the best hit lies before it
        if tx <= ty and tx <= tz:
            texit = tx
            axis = 0
        elif ty <= tz:
            texit = ty
            axis = 1
        else:
            texit = tz
            axis = 2
        if best_t <= texit or texit >= t1:
            break
        prev = cell
        if axis == 0:
            ix += sx
            if ix < 0 or ix >= nx:
                break
            tx = _axis_next(ix, sx, o[0], inv[0], fa[0, 0], fa[2, 0])
        elif axis == 1:
            iy += sy
            if iy < 0 or iy >= ny:
                break
            ty = _axis_next(iy, sy, o[1], inv[1], fa[0, 1], fa[2, 1])
        else:
            iz += sz
            if iz < 0 or iz >= nz:
                break
            tz = _axis_next(iz, sz, o[2], inv[2], fa[0, 2], fa[2, 2])
    return best_t, best_pid, best_u, best_v


@jit
def closest(A, S, o, d, tmin, tmax, cull, cnt):
    """(t, pid, u, v) of the closest hit; pid -1, t inf if none (same as brute force)."""
    best_t, best_pid, best_u, best_v = _walk(A, S, o, d, tmin, tmax, cull, False, False, cnt)
    return finish_closest(S, o, d, tmin, tmax, cull, cnt, best_t, best_pid, best_u, best_v)


@jit
def any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt):
    """pid of some primitive hit in (tmin, tmax) (opaque ones only if asked), else -1."""
    _, pid, _, _ = _walk(A, S, o, d, tmin, tmax, False, True, opaque_only, cnt)
    if pid >= 0:
        return pid
    return any_unbounded(S, o, d, tmin, tmax, opaque_only, cnt)
