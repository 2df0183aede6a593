"""Helpers shared by the cell-based accelerators (grid, octree): padded primitive boxes and
the ray's parameter interval inside an axis-aligned box.

Why padding makes a cell structure exact. A primitive is put into every cell that its box,
grown by ``pad``, overlaps. If brute force reports a hit at t, the hit point o + t d lies in
the primitive's exact box up to rounding (a few ulps of |o - v0|), hence inside the padded
box with room to spare, hence inside -- or within rounding of -- a cell that holds the
primitive. A traversal that visits every cell the ray crosses up to parameter T, in order of
t, has therefore tested every primitive that has a hit at t <= T. So it may stop after a
cell as soon as the running best t (over every primitive tested, with the tie rule) is <=
that cell's exit t, and its answer is brute force's, ties included: a primitive hit exactly
on the exit face lies within the pad of this cell too.
"""

from __future__ import annotations

import math

import numpy as np

from scanray._jit import jit
from scanray.accel.prims import closer, intersect_prim, is_opaque
from scanray.scene import layout as L
from scanray.scene.pack import prim_bounds
from scanray.tolerances import CELL_PAD_REL


def padded_boxes(packed) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """Boxes of the bounded primitives, grown by the cell pad.

    Returns ``(boxes, pids, lo, hi, pad)``: boxes (n, 6) float64 padded min/max in the order
    of ``S[S_BOUNDED]``; pids (n,) int64 that order; lo, hi (3,) float64 the union of the
    padded boxes (zeros when there are none); pad the margin, CELL_PAD_REL of the larger of
    the scene's diagonal and its largest coordinate magnitude (rounding scales with both).
    """
    S = packed.arrays
    pids = np.ascontiguousarray(S[L.S_BOUNDED], dtype=np.int64)
    boxes = prim_bounds(S)
    if len(boxes) == 0:
        return np.zeros((0, 6)), pids, np.zeros(3), np.zeros(3), 0.0
    lo = boxes[:, :3].min(axis=0)
    hi = boxes[:, 3:].max(axis=0)
    size = max(float(np.linalg.norm(hi - lo)), float(np.abs(boxes).max()))
    pad = CELL_PAD_REL * size if size > 0.0 else CELL_PAD_REL
    boxes = boxes.copy()
    boxes[:, :3] -= pad
    boxes[:, 3:] += pad
    return np.ascontiguousarray(boxes), pids, lo - pad, hi + pad, pad


@jit
def clip_to_box(lo0, lo1, lo2, hi0, hi1, hi2, o, d, inv, tmin, tmax):
    """(t0, t1): the ray's parameter interval inside the closed box, clipped to
    [tmin, tmax]; t0 > t1 when it misses.

    Each slab's entry and exit are (plane - o) * inv, the same expression the traversals
    use for cell faces, so the interval and the cell sequence agree bit for bit. A zero
    direction component keeps the slab only if the origin lies within it.
    """
    t0 = tmin
    t1 = tmax
    for a in range(3):
        if a == 0:
            lo, hi = lo0, hi0
        elif a == 1:
            lo, hi = lo1, hi1
        else:
            lo, hi = lo2, hi2
        if d[a] == 0.0:
            if o[a] < lo or o[a] > hi:
                return math.inf, -math.inf
            continue
        ta = (lo - o[a]) * inv[a]
        tb = (hi - o[a]) * inv[a]
        if ta > tb:
            ta, tb = tb, ta
        if ta > t0:
            t0 = ta
        if tb < t1:
            t1 = tb
    return t0, t1


@jit
def skip_tested(prims, pa, pb, pid):
    """Mailbox by merge: advance ``pa`` through the previous cell's sorted list
    ``prims[pa:pb]`` up to ``pid``; returns (new pa, whether pid is in that list).

    Both cells list their primitives in increasing pid order, so one forward pass over the
    previous list answers "already tested?" for every primitive of the current cell.
    """
    while pa < pb and prims[pa] < pid:
        pa += 1
    return pa, pa < pb and prims[pa] == pid


@jit(inline="always")
def enter_root(n_prims, lo0, lo1, lo2, hi0, hi1, hi2, o, d, tmin, tmax):
    """The walk's prologue: (entered, inv, t0, t1) for ray (o, d) and the root box.

    ``entered`` is False when there is nothing to walk -- no primitives in the structure,
    a zero direction, or a ray that misses the root box within [tmin, tmax]; else inv is
    1 / d per axis and (t0, t1) the ray's interval inside the box (:func:`clip_to_box`)."""
    if n_prims == 0 or (d[0] == 0.0 and d[1] == 0.0 and d[2] == 0.0):
        return False, (0.0, 0.0, 0.0), math.inf, -math.inf
    inv = (1.0 / d[0], 1.0 / d[1], 1.0 / d[2])
    t0, t1 = clip_to_box(lo0, lo1, lo2, hi0, hi1, hi2, o, d, inv, tmin, tmax)
    return t0 <= t1, inv, t0, t1


@jit(inline="always")
def test_cell(S, prims, a, b, pa, pb, o, d, tmin, tmax, cull, any_mode, opaque_only, cnt,
              best_t, best_pid, best_u, best_v):
    """Test the primitives ``prims[a:b]`` of one cell (or leaf) that the previous one,
    ``prims[pa:pb]``, did not hold (:func:`skip_tested`).

    Closest mode keeps the best (t, pid, u, v) by the tie rule (accel/prims.py ``closer``);
    with ``any_mode`` the first primitive hit (opaque ones only if ``opaque_only``) ends
    the search. Returns (found, t, pid, u, v): found is True only for an any-mode blocker,
    whose (t, pid, 0, 0) the walk returns as it is; else the running best."""
    for m in range(a, b):
        pid = prims[m]
        pa, seen = skip_tested(prims, pa, pb, pid)
        if seen:
            continue
        if any_mode:
            if opaque_only and not is_opaque(S, pid):
                continue
            t, _, _ = intersect_prim(S, pid, o, d, tmin, tmax, False, cnt)
            if t < math.inf:
                return True, t, pid, 0.0, 0.0
        else:
            t, u, v = intersect_prim(S, pid, o, d, tmin, tmax, cull, cnt)
            if t < math.inf and closer(t, pid, best_t, best_pid):
                best_t, best_pid, best_u, best_v = t, pid, u, v
    return False, best_t, best_pid, best_u, best_v
