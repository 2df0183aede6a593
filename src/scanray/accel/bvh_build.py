"""Top-down binned SAH build of a bounding volume hierarchy, as one Numba kernel.

Wald, "On fast Construction of SAH-based Bounding Volume Hierarchies" (IEEE RT 2007):
at each node the primitives' centroids are dropped into ``bins`` equal slots along each
axis; the surface area heuristic (MacDonald & Booth 1990)

    cost(split) = C_trav + (A(L) N(L) + A(R) N(R)) / A(node)       (C_isect = 1)

is evaluated at the bin boundaries, and the node's range of primitive records is
partitioned in place about the cheapest one. Every level is O(N), so the build is
O(N log N). The children's boxes come straight from the bins and their centroid bounds
from the partition pass, so each node reads its records twice (bin, partition).

Nodes are written in depth-first order with the two children of a node always adjacent
(``right == left + 1``): a traversal reads both child boxes from one 96-byte stretch.

Leaves: a node of at most ``leaf_size`` primitives becomes a leaf when the SAH finds no
split cheaper than testing them all. A node whose centroids all coincide cannot be binned;
it is halved by position (any split is valid, only its quality varies). Below
``sah_depth`` levels the same halving is used, which bounds the depth of any tree by
``sah_depth + log2(N)`` so that a fixed traversal stack always suffices.

On more than one thread, :func:`build_kernel_parallel` builds the same tree (Wald 2007,
section 4.3: the top levels on one thread, then independent subtrees): the splits down to
ranges of a given size on one thread, then those subtrees shared out, each partitioning
its own stretch of the records in place and numbering its nodes in a stretch of its own,
which are closed up at the end. Every split is the one a single thread chooses (it depends
only on the range's records), so the trees differ only in how their nodes are numbered.
1.04M triangles: 0.84-0.91 s on one thread, 0.62-0.69 s on two; 100,000 spheres 61-70 ms
against 49-59 ms (the top levels, the widest, stay on one thread). The node stretches
are sized for the worst case (2 c - 2 rows for c records), and closing them up writes
pages a one-thread build leaves untouched: ~22 B a triangle more of peak memory at 1M
triangles, nothing more kept.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from scanray._jit import jit
from scanray.geometry.axial import axial_extent
from scanray.scene import layout as L

#: Depth at which the builder stops using the SAH and halves ranges instead.
SAH_DEPTH = 64
#: Largest depth any tree may reach: SAH_DEPTH plus halving 2^63 primitives.
MAX_DEPTH = SAH_DEPTH + 64


@jit
def _half_area(x0, y0, z0, x1, y1, z1):
    dx = x1 - x0
    dy = y1 - y0
    dz = z1 - z0
    return dx * dy + dy * dz + dz * dx


@jit(nrt=True, parallel=True)
def prim_boxes(S):
    """(n_bounded, 6) float64 min/max boxes of the bounded primitives in S[S_BOUNDED] order.

    The same boxes as ``scene.pack.prim_bounds`` (the plain reading the tests hold it
    to), in one jitted pass over the primitives, shared out between the threads: the NumPy
    version took 0.55 s of a million-triangle build here.
    """
    bnd = S[L.S_BOUNDED]
    kind = S[L.S_PRIM_KIND]
    ref = S[L.S_PRIM_REF]
    out = np.empty((bnd.shape[0], 6))
    for k in prange(bnd.shape[0]):
        pid = bnd[k]
        r = ref[pid]
        kd = kind[pid]
        for a in range(3):
            if kd == L.TRIANGLE:
                tri = S[L.S_TRI]
                vt = S[L.S_VERTS]
                x0 = vt[tri[r, 0], a]
                x1 = vt[tri[r, 1], a]
                x2 = vt[tri[r, 2], a]
                lo = min(x0, x1, x2)
                hi = max(x0, x1, x2)
            elif kd == L.SPHERE:
                sph = S[L.S_SPH]
                lo = sph[r, a] - sph[r, 3]
                hi = sph[r, a] + sph[r, 3]
            elif kd == L.POLYGON:
                verts = S[L.S_POLY_VERTS]
                first = S[L.S_POLY_INFO][r, 0]
                lo = math.inf
                hi = -math.inf
                for j in range(first, first + S[L.S_POLY_INFO][r, 1]):
                    lo = min(lo, verts[j, a])
                    hi = max(hi, verts[j, a])
            elif kd == L.CYLINDER:
                cyl = S[L.S_CYL]
                lo, hi = axial_extent(cyl[r, L.CYL_BASE + a], cyl[r, L.CYL_AXIS + a],
                                      cyl[r, L.CYL_HEIGHT], cyl[r, L.CYL_RADIUS],
                                      cyl[r, L.CYL_RADIUS])
            elif kd == L.CONE:
                cone = S[L.S_CONE]
                lo, hi = axial_extent(cone[r, L.CONE_BASE + a], cone[r, L.CONE_AXIS + a],
                                      cone[r, L.CONE_HEIGHT], cone[r, L.CONE_R0],
                                      cone[r, L.CONE_R1])
            elif kd == L.DISC:
                disc = S[L.S_DISC]
                lo, hi = axial_extent(disc[r, L.DISC_CENTER + a], disc[r, L.DISC_NORMAL + a],
                                      0.0, disc[r, L.DISC_RADIUS], disc[r, L.DISC_RADIUS])
            else:
                lo = S[L.S_BOX][r, a]
                hi = S[L.S_BOX][r, a + 3]
            out[k, a] = lo
            out[k, a + 3] = hi
    return out


@jit(inline="always")
def _grow(bin_box, bin_cnt, r, x0, y0, z0, x1, y1, z1):
    """Add a primitive box to bin row r."""
    bin_cnt[r] += 1
    bin_box[r, 0] = min(bin_box[r, 0], x0)
    bin_box[r, 1] = min(bin_box[r, 1], y0)
    bin_box[r, 2] = min(bin_box[r, 2], z0)
    bin_box[r, 3] = max(bin_box[r, 3], x1)
    bin_box[r, 4] = max(bin_box[r, 4], y1)
    bin_box[r, 5] = max(bin_box[r, 5], z1)


@jit
def _range_bounds(bx, s, e, out_box, out_cb):
    """Box of rows s..e-1 of ``bx`` into out_box (6,), bounds of their lo+hi into out_cb."""
    for k in range(3):
        out_box[k] = math.inf
        out_box[k + 3] = -math.inf
        out_cb[k] = math.inf
        out_cb[k + 3] = -math.inf
    for i in range(s, e):
        for k in range(3):
            lo = bx[i, k]
            hi = bx[i, k + 3]
            c = lo + hi
            if lo < out_box[k]:
                out_box[k] = lo
            if hi > out_box[k + 3]:
                out_box[k + 3] = hi
            if c < out_cb[k]:
                out_cb[k] = c
            if c > out_cb[k + 3]:
                out_cb[k + 3] = c


@jit(nrt=True)
def _build_range(bx, order, node_box, node_ia, root, s0, e0, depth0, cb0, first_free, bins,
                 leaf_size, trav_cost, emit_below, out_task, out_cb):
    """Build the subtree of records [s0, e0) below node ``root`` (its box already in
    ``node_box``), at depth ``depth0``, ``cb0`` the bounds of those records' centroids
    (lo + hi, as :func:`_range_bounds` gives them); new nodes are numbered from
    ``first_free``. With ``emit_below`` > 0 a range of at most that many records is not
    built but written to ``out_task`` (node, first, end, depth) and ``out_cb`` for later.

    Returns (next free node, deepest level built, tasks written)."""
    # per-axis bins: box (6), count; the SAH sweep's right-side areas
    bin_box = np.empty((3 * bins, 6))  # row a * bins + b: bin b of axis a
    bin_cnt = np.empty(3 * bins, np.int64)
    right_area = np.empty(bins)
    tmp_box = np.empty(6)

    # task stack: node, first record, end record, depth; centroid bounds of the range
    t_node = np.empty(MAX_DEPTH + 2, np.int64)
    t_s = np.empty(MAX_DEPTH + 2, np.int64)
    t_e = np.empty(MAX_DEPTH + 2, np.int64)
    t_d = np.empty(MAX_DEPTH + 2, np.int64)
    t_cb = np.empty((MAX_DEPTH + 2, 6))
    t_node[0] = root
    t_s[0] = s0
    t_e[0] = e0
    t_d[0] = depth0
    t_cb[0, :] = cb0
    sp = 1
    n_nodes = first_free
    max_depth = depth0
    n_out = 0
    cb = np.empty(6)
    lcb = np.empty(6)
    rcb = np.empty(6)
    while sp > 0:
        # --- pop a task; a single primitive is a leaf
        sp -= 1
        node = t_node[sp]
        s = t_s[sp]
        e = t_e[sp]
        depth = t_d[sp]
        cb[:] = t_cb[sp]
        count = e - s
        if count <= emit_below:
            # a subtree for another thread (build_kernel_parallel)
            out_task[n_out, 0] = node
            out_task[n_out, 1] = s
            out_task[n_out, 2] = e
            out_task[n_out, 3] = depth
            out_cb[n_out, :] = cb
            n_out += 1
            continue
        if depth > max_depth:
            max_depth = depth
        if count == 1:
            node_ia[node, 0] = s
            node_ia[node, 1] = 1
            continue

        # --- binning over every axis with a spread of centroids
        best_cost = math.inf
        best_axis = -1
        best_split = 0
        binnable = (cb[0] < cb[3]) or (cb[1] < cb[4]) or (cb[2] < cb[5])
        if binnable and depth < SAH_DEPTH:
            # small nodes take fewer bins: the per-node cost of clearing and sweeping the
            # bins would otherwise dominate the many nodes near the leaves
            nb = min(bins, max(4, count))
            for a in range(3):
                for r in range(a * bins, a * bins + nb):
                    bin_cnt[r] = 0
                    for k in range(3):
                        bin_box[r, k] = math.inf
                        bin_box[r, k + 3] = -math.inf
            s0 = nb / (cb[3] - cb[0]) if cb[3] > cb[0] else 0.0
            s1 = nb / (cb[4] - cb[1]) if cb[4] > cb[1] else 0.0
            s2 = nb / (cb[5] - cb[2]) if cb[5] > cb[2] else 0.0
            for i in range(s, e):
                x0 = bx[i, 0]
                y0 = bx[i, 1]
                z0 = bx[i, 2]
                x1 = bx[i, 3]
                y1 = bx[i, 4]
                z1 = bx[i, 5]
                bx_ = min(int((x0 + x1 - cb[0]) * s0), nb - 1)
                by_ = min(int((y0 + y1 - cb[1]) * s1), nb - 1) + bins
                bz_ = min(int((z0 + z1 - cb[2]) * s2), nb - 1) + 2 * bins
                _grow(bin_box, bin_cnt, bx_, x0, y0, z0, x1, y1, z1)
                _grow(bin_box, bin_cnt, by_, x0, y0, z0, x1, y1, z1)
                _grow(bin_box, bin_cnt, bz_, x0, y0, z0, x1, y1, z1)
            # --- SAH sweep: right-to-left areas, then left-to-right costs
            inv_area = 1.0 / max(_half_area(node_box[node, 0], node_box[node, 1],
                                            node_box[node, 2], node_box[node, 3],
                                            node_box[node, 4], node_box[node, 5]), 1e-300)
            for a in range(3):
                if cb[a] >= cb[a + 3]:
                    continue
                r0 = math.inf
                r1 = math.inf
                r2 = math.inf
                r3 = -math.inf
                r4 = -math.inf
                r5 = -math.inf
                for b in range(nb - 1, 0, -1):
                    r = a * bins + b
                    r0 = min(r0, bin_box[r, 0])
                    r1 = min(r1, bin_box[r, 1])
                    r2 = min(r2, bin_box[r, 2])
                    r3 = max(r3, bin_box[r, 3])
                    r4 = max(r4, bin_box[r, 4])
                    r5 = max(r5, bin_box[r, 5])
                    right_area[b] = _half_area(r0, r1, r2, r3, r4, r5)
                l0 = math.inf
                l1 = math.inf
                l2 = math.inf
                l3 = -math.inf
                l4 = -math.inf
                l5 = -math.inf
                nl = 0
                for b in range(nb - 1):
                    r = a * bins + b
                    l0 = min(l0, bin_box[r, 0])
                    l1 = min(l1, bin_box[r, 1])
                    l2 = min(l2, bin_box[r, 2])
                    l3 = max(l3, bin_box[r, 3])
                    l4 = max(l4, bin_box[r, 4])
                    l5 = max(l5, bin_box[r, 5])
                    nl += bin_cnt[r]
                    nr = count - nl
                    if nl == 0 or nr == 0:
                        continue
                    cost = trav_cost + (_half_area(l0, l1, l2, l3, l4, l5) * nl
                                        + right_area[b + 1] * nr) * inv_area
                    if cost < best_cost:
                        best_cost = cost
                        best_axis = a
                        best_split = b + 1

        # --- a leaf when the SAH prices it below the best split, or no split exists
        if best_axis >= 0 and count <= leaf_size and count <= best_cost:
            node_ia[node, 0] = s
            node_ia[node, 1] = count
            continue
        if best_axis < 0 and count <= leaf_size:
            node_ia[node, 0] = s
            node_ia[node, 1] = count
            continue

        # --- an inner node: two children, made from the split below
        left = n_nodes
        n_nodes += 2
        node_ia[node, 0] = left
        node_ia[node, 1] = 0
        if best_axis >= 0:
            # --- partition the records about the chosen bin boundary
            a = best_axis
            nb = min(bins, max(4, count))
            sc = nb / (cb[a + 3] - cb[a])
            ca = cb[a]
            for k in range(3):
                lcb[k] = math.inf
                lcb[k + 3] = -math.inf
                rcb[k] = math.inf
                rcb[k + 3] = -math.inf
            i = s
            j = e
            while i < j:
                b = int((bx[i, a] + bx[i, a + 3] - ca) * sc)
                if b >= nb:
                    b = nb - 1
                if b < best_split:
                    for k in range(3):
                        c = bx[i, k] + bx[i, k + 3]
                        lcb[k] = min(lcb[k], c)
                        lcb[k + 3] = max(lcb[k + 3], c)
                    i += 1
                else:
                    j -= 1
                    for k in range(6):
                        tmp = bx[i, k]
                        bx[i, k] = bx[j, k]
                        bx[j, k] = tmp
                    ti = order[i]
                    order[i] = order[j]
                    order[j] = ti
                    for k in range(3):
                        c = bx[j, k] + bx[j, k + 3]
                        rcb[k] = min(rcb[k], c)
                        rcb[k + 3] = max(rcb[k + 3], c)
            mid = i
            # children's boxes: unions of their bins
            for k in range(3):
                node_box[left, k] = math.inf
                node_box[left, k + 3] = -math.inf
                node_box[left + 1, k] = math.inf
                node_box[left + 1, k + 3] = -math.inf
            for b in range(nb):
                c = left if b < best_split else left + 1
                r = a * bins + b
                if bin_cnt[r] == 0:
                    continue
                for k in range(3):
                    node_box[c, k] = min(node_box[c, k], bin_box[r, k])
                    node_box[c, k + 3] = max(node_box[c, k + 3], bin_box[r, k + 3])
        else:
            # --- no usable SAH split: halve the range by position
            mid = s + count // 2
            _range_bounds(bx, s, mid, tmp_box, lcb)
            node_box[left, :] = tmp_box
            _range_bounds(bx, mid, e, tmp_box, rcb)
            node_box[left + 1, :] = tmp_box

        # right child waits on the stack, left child next (depth first)
        t_node[sp] = left + 1
        t_s[sp] = mid
        t_e[sp] = e
        t_d[sp] = depth + 1
        t_cb[sp, :] = rcb
        sp += 1
        t_node[sp] = left
        t_s[sp] = s
        t_e[sp] = mid
        t_d[sp] = depth + 1
        t_cb[sp, :] = lcb
        sp += 1

    return n_nodes, max_depth, n_out


@jit(nrt=True)
def build_kernel(boxes, bins, leaf_size, trav_cost):
    """Build the hierarchy over ``boxes``, on one thread.

    boxes     : (n, 6) float64, min xyz, max xyz of every primitive (n >= 1); its rows are
                partitioned in place (they end in leaf order), so that a build of n
                primitives does not hold a second copy
    bins      : int, SAH bins per axis
    leaf_size : int, most primitives a leaf may hold when a split is possible
    trav_cost : float, cost of a node visit relative to one primitive test

    Returns ``(node_box (m, 6) float64, node_ia (m, 2) int64, order (n,) int64, depth)``:
    ``node_ia[i] = (first child, 0)`` for an inner node, ``(first record, count)`` for a
    leaf; ``order[r]`` is the row of ``boxes`` that ended at record r (leaf order).
    """
    n = boxes.shape[0]
    node_box, node_ia, order, cb = _root(boxes)
    none_t = np.empty((0, 4), np.int64)
    none_cb = np.empty((0, 6))
    n_nodes, max_depth, _ = _build_range(boxes, order, node_box, node_ia, 0, 0, n, 1, cb, 1,
                                         bins, leaf_size, trav_cost, 0, none_t, none_cb)
    # views, not copies: the caller only reads them once (collapse4) and lets them go
    return node_box[:n_nodes], node_ia[:n_nodes], order, max_depth


@jit(nrt=True)
def _root(boxes):
    """Node arrays for a tree over ``boxes`` (2 n - 1 rows, the most a binary tree of n
    leaves has), the root's box in row 0, the identity order, and the root's centroid
    bounds."""
    n = boxes.shape[0]
    cap = 2 * n - 1
    node_box = np.empty((cap, 6))
    node_ia = np.zeros((cap, 2), np.int64)
    tmp_box = np.empty(6)
    cb = np.empty(6)
    _range_bounds(boxes, 0, n, tmp_box, cb)
    node_box[0, :] = tmp_box
    return node_box, node_ia, np.arange(n), cb


@jit(nrt=True, parallel=True)
def build_kernel_parallel(boxes, bins, leaf_size, trav_cost, task_size):
    """:func:`build_kernel`'s tree (the same nodes, numbered in another order) built on
    every thread: the top of the tree on one, down to ranges of at most ``task_size``
    records, then those subtrees shared out, largest first (each partitions its own
    stretch of the records and writes nodes in a stretch of its own), then the stretches
    closed up. Same arguments and results as :func:`build_kernel`."""
    n = boxes.shape[0]
    node_box, node_ia, order, cb = _root(boxes)
    # the ranges of more than task_size records at one depth are disjoint, so fewer than
    # n / task_size of them are split there: at most that many a level, MAX_DEPTH levels,
    # two tasks a split (one task a record at most, for tiny task sizes)
    cap = min(n, 2 * (n // max(task_size, 1)) * MAX_DEPTH + 1)
    out_task = np.empty((cap, 4), np.int64)
    out_cb = np.empty((cap, 6))
    top, max_depth, n_out = _build_range(boxes, order, node_box, node_ia, 0, 0, n, 1, cb, 1,
                                         bins, leaf_size, trav_cost, task_size, out_task,
                                         out_cb)
    # largest first (longest processing time first: the threads end close together), and
    # a stretch of 2 c - 2 node rows for a subtree of c records (a root's box is in already)
    by_size = np.argsort(out_task[:n_out, 1] - out_task[:n_out, 2])
    start = np.empty(n_out, np.int64)
    used = np.empty(n_out, np.int64)
    depth = np.empty(n_out, np.int64)
    nxt = top
    for j in range(n_out):
        k = by_size[j]
        start[k] = nxt
        nxt += 2 * (out_task[k, 2] - out_task[k, 1]) - 2
    none_t = np.empty((0, 4), np.int64)
    none_cb = np.empty((0, 6))
    for j in prange(n_out):
        k = by_size[j]
        end, dk, _ = _build_range(boxes, order, node_box, node_ia, out_task[k, 0],
                                  out_task[k, 1], out_task[k, 2], out_task[k, 3], out_cb[k],
                                  start[k], bins, leaf_size, trav_cost, 0, none_t, none_cb)
        used[k] = end - start[k]
        depth[k] = dk
    # close the stretches up: node rows and child links move down by the gap before them
    n_nodes = top
    for j in range(n_out):
        k = by_size[j]
        shift = start[k] - n_nodes
        root = out_task[k, 0]
        if node_ia[root, 1] == 0:
            node_ia[root, 0] -= shift
        for i in range(start[k], start[k] + used[k]):
            for c in range(6):
                node_box[i - shift, c] = node_box[i, c]
            node_ia[i - shift, 1] = node_ia[i, 1]
            node_ia[i - shift, 0] = node_ia[i, 0] - shift if node_ia[i, 1] == 0 \
                else node_ia[i, 0]
        n_nodes += used[k]
        max_depth = max(max_depth, depth[k])
    return node_box[:n_nodes], node_ia[:n_nodes], order, max_depth


@jit
def _collapse_walk(fa, ia, box, kids, fill, t2, t4, td, cand):
    """The walk of :func:`collapse4`; writes ``box`` and ``kids`` when ``fill``, and returns
    (nodes, depth) of the 4-wide tree either way."""
    t2[0] = 0
    t4[0] = 0
    td[0] = 1
    sp = 1
    n4 = 1
    depth = 1
    while sp > 0:
        sp -= 1
        i2 = t2[sp]
        i4 = t4[sp]
        d = td[sp]
        depth = max(depth, d)
        if ia[i2, 1] > 0:  # a root that is a leaf
            nc = 1
            cand[0] = i2
        else:
            nc = 2
            cand[0] = ia[i2, 0]
            cand[1] = ia[i2, 0] + 1
        while nc < 4:
            best = -1
            best_a = -1.0
            for j in range(nc):
                c = cand[j]
                if ia[c, 1] == 0:
                    a = _half_area(fa[c, 0], fa[c, 1], fa[c, 2], fa[c, 3], fa[c, 4], fa[c, 5])
                    if a > best_a:
                        best_a = a
                        best = j
            if best < 0:
                break
            c = cand[best]
            cand[best] = ia[c, 0]
            cand[nc] = ia[c, 0] + 1
            nc += 1
        size01 = 0
        size23 = 0
        for j in range(nc):
            c = cand[j]
            if fill:
                for k in range(6):
                    box[i4, 4 * k + j] = fa[c, k]
            if ia[c, 1] > 0:
                if fill:
                    kids[i4, j] = ia[c, 0]
                if j < 2:
                    size01 |= ia[c, 1] << (16 * j)
                else:
                    size23 |= ia[c, 1] << (16 * (j - 2))
            else:
                if fill:
                    kids[i4, j] = n4
                t2[sp] = c
                t4[sp] = n4
                td[sp] = d + 1
                sp += 1
                n4 += 1
        if fill:
            kids[i4, 4] = size01
            kids[i4, 5] = size23
    return n4, depth


@jit(nrt=True)
def collapse4(fa, ia):
    """The 4-wide tree of a binary one (``fa``, ``ia`` as :func:`build_kernel` returns them).

    Each 4-wide node starts from a binary node's two children and, while it has fewer than
    four, replaces its inner child of largest surface area by that child's two children
    (Dammertz et al. 2008; Wald et al. 2014). Every binary leaf stays a leaf, so the
    records, their order and the tests per ray are unchanged; only the visits shrink. One
    walk counts the nodes and a second fills them, so nothing is allocated beyond them.

    Returns ``(box (m4, 24) float64, kids (m4, 6) int32, depth)`` laid out as the node rows
    of :mod:`scanray.accel.bvh` (box still float64, not rounded).
    """
    # a walk pops one node and pushes at most four: 3 entries a level at most
    t2 = np.empty(3 * MAX_DEPTH + 4, np.int64)
    t4 = np.empty(3 * MAX_DEPTH + 4, np.int64)
    td = np.empty(3 * MAX_DEPTH + 4, np.int64)
    cand = np.empty(4, np.int64)
    box = np.empty((0, 24))
    kids = np.zeros((0, 6), np.int32)
    n4, _ = _collapse_walk(fa, ia, box, kids, False, t2, t4, td, cand)
    box = np.empty((n4, 24))
    box[:, :12] = math.inf
    box[:, 12:] = -math.inf
    kids = np.zeros((n4, 6), np.int32)
    kids[:, :4] = -1
    _, depth = _collapse_walk(fa, ia, box, kids, True, t2, t4, td, cand)
    return box, kids, depth
