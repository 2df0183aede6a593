"""``octree``: the scene's bounding cube, split into eight until each cell is small enough;
the leaves a ray crosses are visited front to back.

Glassner (1984), "Space subdivision for fast ray tracing", IEEE CG&A 4(10). A node holding
more than ``max_prims`` primitives is split at its centre unless it is at depth
``octree_depth``, or the split would not pay by the surface-area rule (TRAVERSAL_COST below:
its primitives span most of the node, so splitting copies them instead of separating them),
or the reference budget MAX_REFS is spent. Primitives go
into every child their padded box overlaps (see :mod:`scanray.accel.cells`).

Traversal is stackless, by restart (Glassner's original scheme; Foley & Sugerman 2005,
"KD-tree acceleration structures for a GPU raytracer", for the name kd-restart): from the
current t, descend from the root choosing at every node the child the ray is in at t --
decided by comparing t with the t of the node's three mid-planes, never by computing a
point, so that the leaf's exit t is strictly larger than t and the walk cannot stall --
test the leaf, move t to the leaf's exit, and stop at the first leaf whose exit t is >= the
best hit so far: the closest hit lies inside it. The previous leaf's sorted list is the
mailbox, as in the grid.

Accelerator tuple ``A`` (common type of :mod:`scanray.accel`):

- ``fa`` (nodes, 6) float64: node box min xyz, max xyz; node 0 is the root. A node's eight
  children are consecutive, child c on the high side of axis a when bit a of c is set; the
  children share the parent's mid-plane coordinates exactly (child 0's max is the mid-point).
- ``ia`` (nodes, 3) int64: first child (-1 for a leaf), first entry in ``prims``, count.
- ``prims`` (refs,) int64: pids of every leaf, increasing within a leaf.
- ``fp`` (1,) float64: the pad.
- ``ip`` (3,) int64: max_prims, octree_depth (the options), deepest leaf built.
"""

from __future__ import annotations

import math

import numpy as np

from scanray._jit import jit
from scanray.accel import OCTREE
from scanray.accel.cells import enter_root, padded_boxes, test_cell
from scanray.accel.prims import (
    any_unbounded,
    finish_closest,
)
from scanray.errors import SceneError
from scanray.stats import NODES

#: Default leaf size: a few primitive tests cost about as much as a descent.
MAX_PRIMS = 8
#: Default and largest depth limit (cells of 2^-depth of the scene cube).
OCTREE_DEPTH = 16
MAX_DEPTH = 40
#: Split rule, the surface-area heuristic (Goldsmith & Salmon 1987; MacDonald & Booth 1990):
#: a ray that crosses a cube crosses a given child with probability about 1/4 (their surface
#: ratio), so splitting a node of n primitives whose children hold c references in total
#: costs about TRAVERSAL_COST + c / 4 tests instead of n. Split only when that is smaller:
#: c < 4 (n - TRAVERSAL_COST). Primitives larger than the node land in every child and stop
#: the split, as do coincident ones straddling a mid-plane -- without this rule a pair of
#: coincident triangles under max_prims = 1 would be split down to the depth limit, 4^depth
#: nodes. (A node visit costs about one primitive test here.)
TRAVERSAL_COST = 1.0
#: Reference budget (8 bytes each: 256 MiB; the build's temporaries take a few times more).
#: When a level's splits would exceed it, that level's nodes stay leaves, so pathological
#: scenes get a coarser tree, not an error.
MAX_REFS = 2**25


def _int_option(name: str, value, default: int, lo: int, hi: int) -> int:
    if value is None:
        return default
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or \
            not lo <= int(value) <= hi:
        raise SceneError(f"must be an integer in {lo}..{hi}, got {value!r}", "options", name)
    return int(value)


def _children_overlap(boxes: np.ndarray, mid: np.ndarray) -> np.ndarray:
    """(k, 8) bool: does padded box k overlap child c of a node split at mid (k, 3)?"""
    low = boxes[:, :3] <= mid
    high = boxes[:, 3:] >= mid
    ov = np.empty((len(boxes), 8), dtype=bool)
    for c in range(8):
        side = [high[:, a] if (c >> a) & 1 else low[:, a] for a in range(3)]
        ov[:, c] = side[0] & side[1] & side[2]
    return ov


def build(packed, max_prims=None, octree_depth=None, **_other) -> tuple:
    """The octree over ``packed`` (a PackedScene), built level by level in NumPy.

    max_prims : int >= 1, leaf size to reach (default MAX_PRIMS).
    octree_depth : int in 0..MAX_DEPTH, depth limit (default OCTREE_DEPTH); the root is 0.
    Options meant for other accelerators are ignored.
    """
    mp = _int_option("max_prims", max_prims, MAX_PRIMS, 1, 2**31 - 1)
    md = _int_option("octree_depth", octree_depth, OCTREE_DEPTH, 0, MAX_DEPTH)
    boxes, pids, lo, hi, pad = padded_boxes(packed)
    centre = (lo + hi) * 0.5
    half = max(float((hi - lo).max()) * 0.5, pad)
    root_lo = np.minimum(centre - half, lo)
    root_hi = np.maximum(centre + half, hi)

    # per level: boxes, first child, leaf start, leaf count of that level's nodes
    lv_box, lv_child, lv_start, lv_count = [], [], [], []
    leaf_chunks = []
    n_leaf_refs = 0
    level_base = 0
    cur_lo = root_lo[None, :]
    cur_hi = root_hi[None, :]
    item_node = np.zeros(len(pids), np.int64)  # node of every (node, prim) pair, in the level
    item_prim = np.arange(len(pids), dtype=np.int64)  # row in boxes; sorted within a node
    depth = 0
    deepest = 0
    while len(cur_lo):
        m = len(cur_lo)
        counts = np.bincount(item_node, minlength=m)
        split = (counts > mp) & (depth < md)
        mid = (cur_lo + cur_hi) * 0.5
        if split.any():
            sel = split[item_node]
            in_node = item_node[sel]
            in_prim = item_prim[sel]
            ov = _children_overlap(boxes[in_prim], mid[in_node])
            copies = np.bincount(in_node, weights=ov.sum(axis=1), minlength=m)
            # the surface-area rule: split only where it lowers the expected tests
            split &= copies < 4.0 * (counts - TRAVERSAL_COST)
            if n_leaf_refs + copies[split].sum() + counts[~split].sum() > MAX_REFS:
                split[:] = False
            else:
                ov[~split[in_node]] = False
                rows, cs = np.nonzero(ov)
                key = in_node[rows] * 8 + cs
        leaf = ~split
        child = np.full(m, -1, np.int64)
        start = np.zeros(m, np.int64)
        leaf_count = np.where(leaf, counts, 0)
        start[leaf] = n_leaf_refs + np.concatenate([[0], np.cumsum(leaf_count[leaf])[:-1]])
        leaf_items = leaf[item_node]
        leaf_chunks.append(pids[item_prim[leaf_items]])
        n_leaf_refs += int(leaf_items.sum())
        if leaf.any():
            deepest = depth
        n_split = int(split.sum())
        next_base = level_base + m
        rank = np.cumsum(split) - 1
        child[split] = next_base + 8 * np.arange(n_split)
        lv_box.append(np.concatenate([cur_lo, cur_hi], axis=1))
        lv_child.append(child)
        lv_start.append(start)
        lv_count.append(leaf_count)
        if n_split == 0:
            break
        # children: the low or high half of every axis, sharing the parent's mid exactly
        ps = np.flatnonzero(split)
        bits = ((np.arange(8)[:, None] >> np.arange(3)[None, :]) & 1).astype(bool)  # (8, 3)
        plo, phi, pmid = cur_lo[ps][:, None, :], cur_hi[ps][:, None, :], mid[ps][:, None, :]
        cur_lo = np.where(bits[None], pmid, plo).reshape(-1, 3)
        cur_hi = np.where(bits[None], phi, pmid).reshape(-1, 3)
        new_node = rank[key // 8] * 8 + cs
        order = np.argsort(new_node, kind="stable")
        item_node = new_node[order]
        item_prim = in_prim[rows][order]
        level_base = next_base
        depth += 1
    fa = np.ascontiguousarray(np.concatenate(lv_box))
    ia = np.ascontiguousarray(np.stack([np.concatenate(lv_child), np.concatenate(lv_start),
                                        np.concatenate(lv_count)], axis=1))
    prims = np.ascontiguousarray(np.concatenate(leaf_chunks)).astype(np.int64)
    return (np.int64(OCTREE), fa, ia, prims, np.array([pad]),
            np.array([mp, md, deepest], np.int64))


def describe(A: tuple) -> dict:
    """Size and shape of an octree, for ``scanray info``."""
    ia = A[2]
    leaf = ia[:, 0] < 0
    return {
        "kind": "octree", "nodes": int(len(ia)), "leaves": int(leaf.sum()),
        "empty_leaves": int((leaf & (ia[:, 2] == 0)).sum()), "depth": int(A[5][2]),
        "max_prims": int(A[5][0]), "octree_depth": int(A[5][1]),
        "max_prims_in_leaf": int(ia[leaf, 2].max()) if leaf.any() else 0,
        "references": int(len(A[3])), "memory_bytes": int(sum(a.nbytes for a in A[1:])),
    }


@jit
def _high_side(t, m, o, d, inv):
    """Is the ray on the high side of the plane x_a = m at parameter t (moving on)?"""
    if d > 0.0:
        return t >= (m - o) * inv
    if d < 0.0:
        return t < (m - o) * inv
    return o >= m


@jit(inline="always")
def _walk(A, S, o, d, tmin, tmax, cull, any_mode, opaque_only, cnt):
    """Leaves front to back: closest (t, pid, u, v), or with ``any_mode`` the first blocker
    found (pid >= 0); pid -1 and t = tmax when nothing is found."""
    fa = A[1]
    ia = A[2]
    prims = A[3]
    best_t = tmax
    best_pid = -1
    best_u = 0.0
    best_v = 0.0
    entered, inv, t0, t1 = enter_root(prims.shape[0], fa[0, 0], fa[0, 1], fa[0, 2], fa[0, 3],
                                      fa[0, 4], fa[0, 5], o, d, tmin, tmax)
    if not entered:
        return best_t, best_pid, best_u, best_v
    t = t0
    prev = -1
    while True:
        # descend to the leaf the ray is in at t
        node = 0
        while True:
            cnt[NODES] += 1
            fc = ia[node, 0]
            if fc < 0:
                break
            c = 0
            if _high_side(t, fa[fc, 3], o[0], d[0], inv[0]):
                c += 1
            if _high_side(t, fa[fc, 4], o[1], d[1], inv[1]):
                c += 2
            if _high_side(t, fa[fc, 5], o[2], d[2], inv[2]):
                c += 4
            node = fc + c
        pa = 0
        pb = 0
        if prev >= 0:
            pa = ia[prev, 1]
            pb = pa + ia[prev, 2]
        a = ia[node, 1]
        found, best_t, best_pid, best_u, best_v = test_cell(
            S, prims, a, a + ia[node, 2], pa, pb, o, d, tmin, tmax, cull, any_mode,
            opaque_only, cnt, best_t, best_pid, best_u, best_v)
        if found:
            return best_t, best_pid, best_u, best_v
        # the leaf's exit: its far face on every axis the ray moves along
        texit = math.inf
        for ax in range(3):
            if d[ax] > 0.0:
                texit = min(texit, (fa[node, 3 + ax] - o[ax]) * inv[ax])
            elif d[ax] < 0.0:
                texit = min(texit, (fa[node, ax] - o[ax]) * inv[ax])
        if best_t <= texit or texit >= t1:
            break
        prev = node
        t = texit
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
