"""``bvh``: a bounding volume hierarchy of axis-aligned boxes (binned SAH, flattened).

Built by :func:`scanray.accel.bvh_build.build_kernel`; walked with a fixed stack, nearer
child first, skipping any node whose entry t is strictly greater than the closest hit so
far (pbrt-v4 section 7.3; the tie rule of :mod:`scanray.accel` needs the "strictly").
Unbounded primitives (planes) are kept outside the tree and always tested. The two
queries are inlined into their callers by :mod:`scanray.accel.traverse`, like every
accelerator's: a call passes the scene tuple of ~20 arrays by value, measured at ~45 ns of
a ~140 ns primary ray on the bunny.

What the accelerator tuple holds (m nodes, n bounded primitives):

- ``A[1]`` fa    : (m, 6) float64, node boxes (min xyz, max xyz), grown by BVH_PAD_REL;
  node 0 is the root, the children of an inner node are adjacent rows ``l`` and ``l + 1``
- ``A[2]`` ia    : (m, 2) int64, ``(l, 0)`` for an inner node with children l, l + 1;
  ``(first, count)`` for a leaf holding ``prims[first:first + count]``
- ``A[3]`` prims : (n,) int64, pids of the bounded primitives in leaf order
- ``A[4]`` fp    : (2,) float64, build seconds, box padding used
- ``A[5]`` ip    : (4,) int64, depth, leaves, leaf_size, bins
"""

from __future__ import annotations

import math
import time

import numpy as np

from scanray._jit import jit
from scanray._stack import stack_f64, stack_i64
from scanray.accel import BVH
from scanray.accel.bvh_build import MAX_DEPTH, build_kernel, prim_boxes
from scanray.accel.prims import (
    any_unbounded,
    closer,
    closest_unbounded,
    intersect_prim,
    is_opaque,
)
from scanray.errors import SceneError
from scanray.scene import layout as L
from scanray.stats import NODES
from scanray.tolerances import BVH_PAD_REL, SLAB_ROBUST

DEFAULTS = {"leaf_size": 4, "bins": 16, "traversal_cost": 1.0}
#: Traversal stack entries: a walk pushes at most one node per level.
STACK = 128
assert MAX_DEPTH <= STACK


def _options(options: dict) -> dict:
    """The BVH's own options, checked; options of the other accelerators are ignored
    (the caller passes every accelerator option to every build; option names are checked
    once, in scanray.options)."""
    o = dict(DEFAULTS, **{k: v for k, v in options.items() if k in DEFAULTS})
    for key, lo, hi in (("leaf_size", 1, 255), ("bins", 2, 256)):
        v = o[key]
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
            raise SceneError(f"must be an integer in [{lo}, {hi}], got {v!r}",
                             field=f"accel.bvh.{key}")
    c = o["traversal_cost"]
    if isinstance(c, bool) or not isinstance(c, (int, float)) or not (0.0 <= c < math.inf):
        raise SceneError(f"must be a finite number >= 0, got {c!r}",
                         field="accel.bvh.traversal_cost")
    return o


def build(packed, **options) -> tuple:
    """The BVH of ``packed`` (a PackedScene).

    options: ``leaf_size`` (default 4), most primitives in a leaf while a split is possible;
    ``bins`` (16), SAH bins per axis; ``traversal_cost`` (1.0), a node visit's cost in
    primitive tests. Bad values raise SceneError.
    """
    o = _options(options)
    t0 = time.perf_counter()
    S = packed.arrays
    pids = S[L.S_BOUNDED]
    if len(pids) == 0:
        fa = np.zeros((0, 6))
        ia = np.zeros((0, 2), np.int64)
        prims = np.zeros(0, np.int64)
        depth = 0
        pad = 0.0
    else:
        boxes = prim_boxes(S)
        pad = BVH_PAD_REL * float(np.abs(boxes).max())
        boxes[:, :3] -= pad
        boxes[:, 3:] += pad
        fa, ia, order, depth = build_kernel(boxes, int(o["bins"]), int(o["leaf_size"]),
                                            float(o["traversal_cost"]))
        prims = np.ascontiguousarray(pids[order])
    seconds = time.perf_counter() - t0
    leaves = int(np.count_nonzero(ia[:, 1])) if len(ia) else 0
    fp = np.array([seconds, pad])
    ip = np.array([depth, leaves, o["leaf_size"], o["bins"]], np.int64)
    return (np.int64(BVH), fa, ia, prims, fp, ip)


def describe(A: tuple) -> dict:
    """Statistics of a built BVH for ``scanray info``: nodes, leaves, depth, bytes, seconds."""
    _, fa, ia, prims, fp, ip = A
    counts = ia[ia[:, 1] > 0, 1] if len(ia) else np.zeros(0, np.int64)
    return {
        "kind": "bvh",
        "nodes": int(len(fa)),
        "leaves": int(ip[1]),
        "depth": int(ip[0]),
        "primitives": int(len(prims)),
        "mean_leaf_size": float(counts.mean()) if len(counts) else 0.0,
        "max_leaf_size": int(counts.max()) if len(counts) else 0,
        "leaf_size": int(ip[2]),
        "bins": int(ip[3]),
        "memory_bytes": int(sum(a.nbytes for a in A[1:])),
        "build_seconds": float(fp[0]),
        "box_padding": float(fp[1]),
    }


@jit(inline="always")
def _slab(fa, i, ox, oy, oz, ix, iy, iz, nx, ny, nz, tmin, tmax):
    """(entry, exit) of the ray in box ``i`` clipped to [tmin, tmax]; entry > exit: miss.

    ``nx`` is the column of the box's near x plane (0 if ix >= 0 else 3), likewise y, z.
    A NaN slab (origin on a plane, direction parallel to it) fails every comparison and so
    leaves the interval as it was: the ray counts as inside that slab.
    """
    t0 = tmin
    tx0 = (fa[i, nx] - ox) * ix
    ty0 = (fa[i, ny + 1] - oy) * iy
    tz0 = (fa[i, nz + 2] - oz) * iz
    tx1 = (fa[i, 3 - nx] - ox) * ix
    ty1 = (fa[i, 4 - ny] - oy) * iy
    tz1 = (fa[i, 5 - nz] - oz) * iz
    if tx0 > t0:
        t0 = tx0
    if ty0 > t0:
        t0 = ty0
    if tz0 > t0:
        t0 = tz0
    tf = math.inf
    if tx1 < tf:
        tf = tx1
    if ty1 < tf:
        tf = ty1
    if tz1 < tf:
        tf = tz1
    tf += abs(tf) * SLAB_ROBUST
    if tmax < tf:
        tf = tmax
    return t0, tf


@jit(inline="always")
def _ray_setup(d):
    """1/d per axis (a -0.0 component made +0.0 first, so its inverse is +inf) and the
    column offsets of the near planes."""
    ix = 1.0 / (d[0] + 0.0)
    iy = 1.0 / (d[1] + 0.0)
    iz = 1.0 / (d[2] + 0.0)
    nx = 0 if ix >= 0.0 else 3
    ny = 0 if iy >= 0.0 else 3
    nz = 0 if iz >= 0.0 else 3
    return ix, iy, iz, nx, ny, nz


@jit
def closest(A, S, o, d, tmin, tmax, cull, cnt):
    """(t, pid, u, v) of the closest hit of (o, d) in (tmin, tmax); pid -1, t inf if none.

    Same answer as brute force for every ray: the same primitive routine gives the same t,
    a node is skipped only when its entry t is strictly beyond the best hit, and
    :func:`closer` breaks ties by pid whatever the visiting order.
    """
    best_t = tmax
    best_pid = -1
    best_u = 0.0
    best_v = 0.0
    # planes first: a near floor or wall tightens best_t for the whole walk. (The guard
    # skips a call that LLVM does not inline and that passes the whole scene tuple.)
    if S[L.S_UNBOUNDED].shape[0] > 0:
        best_t, best_pid, best_u, best_v = closest_unbounded(S, o, d, tmin, tmax, cull, cnt,
                                                             best_t, best_pid, best_u, best_v)
    fa = A[1]
    ia = A[2]
    prims = A[3]
    if fa.shape[0] > 0:
        ox = o[0]
        oy = o[1]
        oz = o[2]
        ix, iy, iz, nx, ny, nz = _ray_setup(d)
        t0, t1 = _slab(fa, 0, ox, oy, oz, ix, iy, iz, nx, ny, nz, tmin, best_t)
        if t0 <= t1:
            st_node = stack_i64(STACK)
            st_t = stack_f64(STACK)
            sp = 0
            # (first, count) of the node being visited: a child's row of ia is read
            # together with its box, so no load waits on the previous one
            first = ia[0, 0]
            count = ia[0, 1]
            visited = 0
            while True:
                visited += 1
                if count > 0:
                    for k in range(first, first + count):
                        pid = prims[k]
                        t, u, v = intersect_prim(S, pid, o, d, tmin, tmax, cull, cnt)
                        if t < math.inf and closer(t, pid, best_t, best_pid):
                            best_t = t
                            best_pid = pid
                            best_u = u
                            best_v = v
                else:
                    la = ia[first, 0]
                    lc = ia[first, 1]
                    ra = ia[first + 1, 0]
                    rc = ia[first + 1, 1]
                    a0, a1 = _slab(fa, first, ox, oy, oz, ix, iy, iz, nx, ny, nz, tmin, best_t)
                    b0, b1 = _slab(fa, first + 1, ox, oy, oz, ix, iy, iz, nx, ny, nz, tmin,
                                   best_t)
                    hit_a = a0 <= a1
                    hit_b = b0 <= b1
                    if hit_a and hit_b:
                        # nearer child now, the other on the stack with its entry t
                        if b0 < a0:
                            st_node[sp] = first
                            st_t[sp] = a0
                            first = ra
                            count = rc
                        else:
                            st_node[sp] = first + 1
                            st_t[sp] = b0
                            first = la
                            count = lc
                        sp += 1
                        continue
                    if hit_a:
                        first = la
                        count = lc
                        continue
                    if hit_b:
                        first = ra
                        count = rc
                        continue
                # pop the next node still worth visiting
                node = -1
                while sp > 0:
                    sp -= 1
                    if st_t[sp] <= best_t:
                        node = st_node[sp]
                        break
                if node < 0:
                    break
                first = ia[node, 0]
                count = ia[node, 1]
            cnt[NODES] += visited
    if best_pid < 0:
        best_t = math.inf
    return best_t, best_pid, best_u, best_v


@jit
def any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt):
    """pid of some primitive hit in (tmin, tmax) (opaque ones only if asked), else -1.

    Stops at the first blocker found; which one that is depends on the visiting order.
    """
    if S[L.S_UNBOUNDED].shape[0] > 0:
        pid = any_unbounded(S, o, d, tmin, tmax, opaque_only, cnt)
        if pid >= 0:
            return pid
    fa = A[1]
    ia = A[2]
    prims = A[3]
    if fa.shape[0] == 0:
        return -1
    ox = o[0]
    oy = o[1]
    oz = o[2]
    ix, iy, iz, nx, ny, nz = _ray_setup(d)
    t0, t1 = _slab(fa, 0, ox, oy, oz, ix, iy, iz, nx, ny, nz, tmin, tmax)
    if not t0 <= t1:
        return -1
    st_node = stack_i64(STACK)
    sp = 0
    node = 0
    while True:
        cnt[NODES] += 1
        first = ia[node, 0]
        count = ia[node, 1]
        if count > 0:
            for k in range(first, first + count):
                pid = prims[k]
                if opaque_only and not is_opaque(S, pid):
                    continue
                t, _, _ = intersect_prim(S, pid, o, d, tmin, tmax, False, cnt)
                if t < math.inf:
                    return pid
        else:
            a0, a1 = _slab(fa, first, ox, oy, oz, ix, iy, iz, nx, ny, nz, tmin, tmax)
            b0, b1 = _slab(fa, first + 1, ox, oy, oz, ix, iy, iz, nx, ny, nz, tmin, tmax)
            hit_a = a0 <= a1
            hit_b = b0 <= b1
            if hit_a and hit_b:
                if b0 < a0:
                    st_node[sp] = first
                    node = first + 1
                else:
                    st_node[sp] = first + 1
                    node = first
                sp += 1
                continue
            if hit_a:
                node = first
                continue
            if hit_b:
                node = first + 1
                continue
        if sp == 0:
            return -1
        sp -= 1
        node = st_node[sp]
