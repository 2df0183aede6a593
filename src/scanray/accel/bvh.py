"""``bvh``: a 4-wide bounding volume hierarchy of axis-aligned boxes (binned SAH, collapsed
from a binary tree, flattened, compact).

Built in two steps: :func:`scanray.accel.bvh_build.build_kernel` makes a binary SAH tree
and :func:`scanray.accel.bvh_build.collapse4` pulls each node's grandchildren up until it
has four children (the largest-area inner child is opened first; Dammertz et al. 2008,
"Shallow Bounding Volume Hierarchies for Fast SIMD Ray Tracing of Incoherent Rays";
Wald et al. 2014, Embree). A node stores its four child boxes as float32
struct-of-arrays (all min x, then all min y, ...), so the four slab tests read contiguous
lanes; the slab arithmetic itself stays float64. A walk tests the four children, pushes the
farther hit ones with their entry t and goes on with the nearest (pbrt-v4 section 7.3,
ordered by entry distance rather than by direction sign: it also orders siblings that the
split plane does not separate), skipping any entry t strictly greater than the closest hit
so far (the tie rule of :mod:`scanray.accel` needs the "strictly"). Unbounded primitives
(planes) are kept outside the tree and always tested. The two queries are inlined into
their callers by :mod:`scanray.accel.traverse`, like every accelerator's: a call passes the
scene tuple of ~20 arrays by value.

Every accelerator tuple has the same array types (float64 2-D, int64 2-D, int64 1-D, ...),
so that the integrator compiles once whatever accelerator a render picks. The compact
arrays are therefore stored in the bytes of those types and viewed as what they are inside
the queries (``ndarray.view``, free):

- ``A[1]`` nodes : (m, 16) float64, 128 bytes a node starting on a 64-byte boundary (two
  cache lines, one fetch per visit), holding as float32 (columns 0..23 of the (m, 32)
  float32 view) the four child boxes: column ``4 k + c`` is bound k (min x, y, z, max x,
  y, z) of child slot c, grown by BVH_PAD_REL and rounded outward to float32
  (:func:`outward_f32`), an empty slot the empty box (+inf, -inf); and as int32 (columns
  24..29 of the (m, 32) int32 view) the children: columns 24 + c, child c's node row, or
  its first record in ``recs`` when it is a leaf; columns 28 and 29, the leaf sizes of
  slots (0, 1) and (2, 3) in 16 bits each (0: an inner child or an empty slot). Node 0 is
  the root.
- ``A[2]`` recs  : (n, 2) int64 holding (n, 4) int32 leaf records, one a bounded primitive
  in leaf order: its pid, then for a triangle the rows of its three vertices in the
  scene's vertex table, for a sphere SPHERE_RECORD and its row in ``A[3]`` (-1 for any
  other kind). A triangle test then reads its record and the vertices, instead of the
  record, the pid's kind and row, the triangle's row and the vertices: two dependent
  loads fewer, each an L2 or L3 miss for incoherent rays (Embree's leaves hold the
  triangles' vertices themselves, Wald et al. 2014; indices keep the arithmetic on the
  very same float64 vertices and cost 12 bytes)
- ``A[3]``       : (4 k,) int64 holding the k spheres' (centre, radius) float64 rows in
  leaf order, copied from the scene's: a sphere test reads its record and its row, the
  rows of a leaf's spheres side by side, instead of the pid's kind, row and then the
  sphere (spheres-100,000: the trace 3-6 % faster; 32 bytes a sphere)
- ``A[4]`` fp    : (8,) float64, build seconds, box padding used, the root's box (min xyz,
  max xyz, float64): a ray that misses it (most primary rays of a small object) is done
  after one slab test instead of four
- ``A[5]`` ip    : (5,) int64, depth, leaves, leaf_size, bins, binary nodes

Memory: 128 bytes a 4-wide node, about 0.27 of them a triangle, plus a 16-byte record a
primitive (the binary tree of float64 boxes took 64 bytes a node, 1.08 nodes a triangle).
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np

from scanray._jit import jit, one_at_a_time
from scanray._stack import stack_f64, stack_i64
from scanray.accel import BVH
from scanray.accel.bvh_build import (
    MAX_DEPTH,
    build_kernel,
    build_kernel_parallel,
    collapse4,
    prim_boxes,
)
from scanray.accel.bvh_simd import prefetch_row, slab4
from scanray.accel.prims import (
    any_unbounded,
    closer,
    closest_unbounded,
    intersect_prim,
    intersect_sphere_prim,
    intersect_triangle_prim,
    is_opaque,
)
from scanray.errors import SceneError
from scanray.scene import layout as L
from scanray.stats import NODES
from scanray.tolerances import BVH_PAD_REL, SLAB_ROBUST

DEFAULTS = {"leaf_size": 4, "bins": 16, "traversal_cost": 1.0}
#: Traversal stack entries: a visit pushes at most three children, one visit per level.
STACK = 3 * MAX_DEPTH + 4
#: Child slots a node.
WIDTH = 4
#: A leaf record's second column for a sphere (its third: the sphere's row in ``A[3]``)
SPHERE_RECORD = -2
#: Primitives from which the binary tree is built on every thread; below it one thread
#: builds it (a parallel build's serial top and its setup cost more than they save).
PARALLEL_MIN = 32_768
#: The parallel build's top is built down to ranges of n / PARALLEL_TASKS records or fewer,
#: which the threads then share.
PARALLEL_TASKS = 8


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


def outward_f32(boxes: np.ndarray) -> np.ndarray:
    """(m, 2 w) float64 boxes, w min columns then w max columns, as float32 boxes that
    contain them: each bound rounded to nearest, then stepped one ulp outward where
    rounding moved it inward. A node box only decides which leaves are tested, so a larger
    one never changes a hit, only its cost. (One jitted pass: NumPy's took 18 ms of the
    0.1 s build of 100,000 spheres.)"""
    out = np.empty(boxes.shape, np.float32)
    _outward_f32(np.ascontiguousarray(boxes, dtype=np.float64), out)
    return out


@jit
def _outward_f32(boxes, out):
    w = boxes.shape[1] // 2
    down = np.float32(-np.inf)
    up = np.float32(np.inf)
    for i in range(boxes.shape[0]):
        for k in range(2 * w):
            x = boxes[i, k]
            f = np.float32(x)  # nearest; beyond float32's range +-inf, still containing
            if k < w:
                if np.float64(f) > x:
                    f = np.nextafter(f, down)
            elif np.float64(f) < x:
                f = np.nextafter(f, up)
            out[i, k] = f


@jit
def _pad_boxes(boxes, rel):
    """Grow every box by rel times the largest coordinate magnitude; returns that pad."""
    big = 0.0
    for i in range(boxes.shape[0]):
        for k in range(6):
            big = max(big, abs(boxes[i, k]))
    pad = rel * big
    for i in range(boxes.shape[0]):
        for k in range(3):
            boxes[i, k] -= pad
            boxes[i, 3 + k] += pad
    return pad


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
        box32 = np.zeros((0, 24), np.float32)
        kids = np.zeros((0, 6), np.int32)
        order = np.zeros(0, np.int64)
        depth = m2 = 0
        pad = 0.0
        root = np.zeros(6)
    else:
        boxes = prim_boxes(S)
        pad = _pad_boxes(boxes, BVH_PAD_REL)
        # (boxes end partitioned in leaf order: no longer needed)
        fa, ia, order, _ = binary_tree(boxes, int(o["bins"]), int(o["leaf_size"]),
                                       float(o["traversal_cost"]))
        del boxes
        m2 = len(fa)
        root = fa[0].copy()
        box64, kids, depth = collapse4(fa, ia)
        del fa, ia
        box32 = outward_f32(box64)
        del box64
    recs, spheres = leaf_records(S, pids[order])
    seconds = time.perf_counter() - t0
    leaves = int(np.count_nonzero(leaf_sizes(kids)))
    fp = np.array([seconds, pad, *root])
    ip = np.array([depth, leaves, o["leaf_size"], o["bins"], m2], np.int64)
    return (np.int64(BVH), node_rows(box32, kids), recs.view(np.int64),
            spheres.ravel().view(np.int64), fp, ip)


def binary_tree(boxes: np.ndarray, bins: int, leaf_size: int, trav_cost: float) -> tuple:
    """:func:`scanray.accel.bvh_build.build_kernel`'s tree, built on every thread for
    PARALLEL_MIN primitives or more (``build_kernel_parallel``: the same tree, its nodes
    numbered in another order, which :func:`collapse4` does not see)."""
    n = len(boxes)
    if n < PARALLEL_MIN or numba.get_num_threads() < 2:
        return build_kernel(boxes, bins, leaf_size, trav_cost)
    with one_at_a_time():  # subtrees differ in size
        return build_kernel_parallel(boxes, bins, leaf_size, trav_cost,
                                     max(n // PARALLEL_TASKS, PARALLEL_MIN // 16))


def leaf_records(S: tuple, pids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(n, 4) int32 leaf records of ``pids`` (leaf order): pid, and a triangle's three
    vertex rows, a sphere's SPHERE_RECORD and row in the spheres kept, or -1; and the
    spheres kept, (k, 4) float64 centre and radius in leaf order (module doc)."""
    kind = S[L.S_PRIM_KIND]
    n_sph = _count_spheres(kind, pids)
    recs = np.empty((len(pids), 4), np.int32)
    spheres = np.empty((n_sph, 4))
    _leaf_records(kind, S[L.S_PRIM_REF], S[L.S_TRI], S[L.S_SPH], pids, recs, spheres)
    return recs, spheres


@jit
def _count_spheres(kind, pids):
    n = 0
    for p in pids:
        if kind[p] == L.SPHERE:
            n += 1
    return n


@jit
def _leaf_records(kind, ref, tri, sph, pids, recs, spheres):
    j = 0
    for k in range(pids.shape[0]):
        p = pids[k]
        r = ref[p]
        recs[k, 0] = p
        recs[k, 1] = -1
        recs[k, 2] = -1
        recs[k, 3] = -1
        if kind[p] == L.TRIANGLE:
            recs[k, 1] = tri[r, 0]
            recs[k, 2] = tri[r, 1]
            recs[k, 3] = tri[r, 2]
        elif kind[p] == L.SPHERE:
            recs[k, 1] = SPHERE_RECORD
            recs[k, 2] = j
            for c in range(4):
                spheres[j, c] = sph[r, c]
            j += 1


def node_rows(box32: np.ndarray, kids: np.ndarray) -> np.ndarray:
    """Boxes (m, 24) float32 and children (m, 6) int32 in one (m, 16) float64 array whose
    rows start on 64-byte boundaries (see the module doc)."""
    m = len(box32)
    buf = np.zeros(m * 16 + 8)
    skip = (-buf.ctypes.data % 64) // 8
    rows = buf[skip:skip + m * 16].reshape(m, 16)
    rows.view(np.float32)[:, :24] = box32
    rows.view(np.int32)[:, 24:30] = kids
    return rows


def leaf_sizes(kids: np.ndarray) -> np.ndarray:
    """(m, 4) int: the leaf size of every child slot (0 for inner children and empty
    slots) from the (m, 6) int32 ``kids`` table."""
    k = kids[:, 4:6].astype(np.int64)
    return np.stack([k[:, 0] & 0xFFFF, k[:, 0] >> 16 & 0xFFFF,
                     k[:, 1] & 0xFFFF, k[:, 1] >> 16 & 0xFFFF], axis=1)


def unpack(A: tuple) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The BVH's arrays as what they are: boxes (m, 6, 4) float32 (bound, child slot),
    child targets (m, 4) int32, leaf sizes (m, 4), pids (n,) int32 in leaf order."""
    box = A[1].view(np.float32)[:, :24].reshape(-1, 6, WIDTH)
    kids = A[1].view(np.int32)[:, 24:30]
    prims = A[2].view(np.int32)[:, 0]
    return box, kids[:, :WIDTH], leaf_sizes(kids), prims


def describe(A: tuple) -> dict:
    """Statistics of a built BVH for ``scanray info``: nodes, leaves, depth, bytes, seconds."""
    _, _, sizes, prims = unpack(A)
    fp, ip = A[4], A[5]
    counts = sizes[sizes > 0]
    return {
        "kind": "bvh",
        "nodes": int(len(sizes)),
        "width": WIDTH,
        "binary_nodes": int(ip[4]),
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
def _ray_setup(d):
    """1/d per axis (a -0.0 component made +0.0 first, so its inverse is +inf) for the near
    planes, the same scaled by 1 + SLAB_ROBUST for the far ones (so that rounding never
    puts an exit before the entry of a box the ray grazes, tolerances.py), and the columns
    of the four children's near planes and far planes per axis (module doc)."""
    ix = 1.0 / (d[0] + 0.0)
    iy = 1.0 / (d[1] + 0.0)
    iz = 1.0 / (d[2] + 0.0)
    nx = 0 if ix >= 0.0 else 12
    ny = 4 if iy >= 0.0 else 16
    nz = 8 if iz >= 0.0 else 20
    s = 1.0 + SLAB_ROBUST
    return ix, iy, iz, ix * s, iy * s, iz * s, nx, ny, nz, 12 - nx, 20 - ny, 28 - nz


@jit(inline="always")
def _interval(tx0, ty0, tz0, tx1, ty1, tz1, tmin, tmax):
    """The slabs' near and far plane distances to (entry, exit), clipped to [tmin, tmax];
    the far distances come from the inverse direction scaled by 1 + SLAB_ROBUST (Ize 2013,
    :func:`_ray_setup`) so a hit on a box face is never lost; entry > exit: miss. A NaN
    slab (origin on a plane, direction parallel to it) fails every comparison and so
    leaves the interval as it was: the ray counts as inside that slab. The child boxes of
    a node take the same steps four lanes at a time (:func:`scanray.accel.bvh_simd.slab4`).
    """
    t0 = tx0 if tx0 > tmin else tmin
    t0 = ty0 if ty0 > t0 else t0
    t0 = tz0 if tz0 > t0 else t0
    tf = tx1 if tx1 < math.inf else math.inf
    tf = ty1 if ty1 < tf else tf
    tf = tz1 if tz1 < tf else tf
    tf = tmax if tmax < tf else tf
    return t0, tf


@jit(inline="always")
def _root_slab(fp, ox, oy, oz, ix, iy, iz, jx, jy, jz, tmin, tmax):
    """(entry, exit) of the ray in the root's float64 box ``fp[2:8]``, clipped to
    [tmin, tmax], by the rules of :func:`_interval`."""
    tx0 = ((fp[2] if ix >= 0.0 else fp[5]) - ox) * ix
    ty0 = ((fp[3] if iy >= 0.0 else fp[6]) - oy) * iy
    tz0 = ((fp[4] if iz >= 0.0 else fp[7]) - oz) * iz
    tx1 = ((fp[5] if ix >= 0.0 else fp[2]) - ox) * jx
    ty1 = ((fp[6] if iy >= 0.0 else fp[3]) - oy) * jy
    tz1 = ((fp[7] if iz >= 0.0 else fp[4]) - oz) * jz
    return _interval(tx0, ty0, tz0, tx1, ty1, tz1, tmin, tmax)


@jit(inline="llvm")
def _test_record(S, rec, sph, k, o, d, tmin, tmax, cull, cnt):
    """``(t, u, v)`` of the ray with the primitive of leaf record ``k``: a triangle from the
    vertex rows the record keeps, a sphere from the spheres kept in leaf order ``sph``
    ((k, 4)), any other kind through its pid (module doc). Compiled once and inlined by
    LLVM in the four walks that test leaves (single rays and packets, closest and any)."""
    j = rec[k, 1]
    if j >= 0:
        return intersect_triangle_prim(S, rec[k, 0], j, rec[k, 2], rec[k, 3], o, d, tmin,
                                       tmax, cull, cnt)
    if j == SPHERE_RECORD:
        return intersect_sphere_prim(sph, rec[k, 2], o, d, tmin, tmax, cnt)
    return intersect_prim(S, rec[k, 0], o, d, tmin, tmax, cull, cnt)


@jit(inline="always")
def leaf_views(A):
    """The leaf records ``A[2]`` as (n, 4) int32 and the spheres kept ``A[3]`` as (k, 4)
    float64 (module doc), as the walks read them."""
    return A[2].view(np.int32), A[3].view(np.float64).reshape(-1, 4)


@jit(inline="always")
def leaf_closest(S, rec, sph, code, o, d, tmin, tmax, cull, cnt, best_t, best_pid, best_u,
                 best_v):
    """The running closest hit (t, pid, u, v) with the primitives of the leaf of walk code
    ``code`` (< 0: records [first, first + count), bvh_simd.slab4) folded in, by the tie
    rule (:func:`closer`)."""
    leaf = -1 - code
    first = leaf >> 16
    for k in range(first, first + (leaf & 0xFFFF)):
        pid = rec[k, 0]
        t, u, v = _test_record(S, rec, sph, k, o, d, tmin, tmax, cull, cnt)
        if t < math.inf and closer(t, pid, best_t, best_pid):
            best_t = t
            best_pid = pid
            best_u = u
            best_v = v
    return best_t, best_pid, best_u, best_v


@jit(inline="always")
def leaf_blocker(S, rec, sph, code, o, d, tmin, tmax, opaque_only, cnt):
    """pid of the first primitive of the leaf of walk code ``code`` that the ray hits in
    (tmin, tmax) (opaque ones only if asked), else -1."""
    leaf = -1 - code
    first = leaf >> 16
    for k in range(first, first + (leaf & 0xFFFF)):
        pid = rec[k, 0]
        if opaque_only and not is_opaque(S, pid):
            continue
        t, _, _ = _test_record(S, rec, sph, k, o, d, tmin, tmax, False, cnt)
        if t < math.inf:
            return pid
    return -1


@jit(inline="always")
def walk_start(A, S, o, d, tmin, tmax, cull, cnt):
    """The start of a closest-hit walk: ``(live, R, best_t, best_pid, best_u, best_v)``, the
    running hit after the planes (first: a near floor or wall tightens best_t for the whole
    walk), ``R`` the ray's :func:`_ray_setup` and ``live`` whether the root is to be
    visited (the ray meets the root's box before best_t)."""
    best_t = tmax
    best_pid = -1
    best_u = 0.0
    best_v = 0.0
    # (the guard skips a call that LLVM does not inline and that passes the whole scene)
    if S[L.S_UNBOUNDED].shape[0] > 0:
        best_t, best_pid, best_u, best_v = closest_unbounded(S, o, d, tmin, tmax, cull, cnt,
                                                             best_t, best_pid, best_u, best_v)
    R = _ray_setup(d)
    ix, iy, iz, jx, jy, jz, _, _, _, _, _, _ = R
    r0, r1 = _root_slab(A[4], o[0], o[1], o[2], ix, iy, iz, jx, jy, jz, tmin, best_t)
    return A[1].shape[0] > 0 and r0 <= r1, R, best_t, best_pid, best_u, best_v


@jit(inline="always")
def walk_step(A, S, rec, sph, st_node, st_t, o, d, R, tmin, tmax, cull, cnt, cur, sp, best_t,
              best_pid, best_u, best_v):
    """One visit of a closest-hit walk, counted: node or leaf ``cur`` (a walk code), the
    stack (``st_node``, ``st_t``, ``sp`` entries) and the running hit in; the next
    ``(cur, sp, best_t, best_pid, best_u, best_v, done)`` out, ``done`` when nothing is left
    worth visiting. A node's four slab tests are one vector test, then the children hit,
    nearest entry first: one hit goes straight on (a branch on its slot, predicted:
    bvh_simd's doc); more are pushed kept in order (nearest on top, ties in slot order) and
    the top one taken. After a leaf, the next entry whose entry t is not beyond the best
    hit is popped."""
    cnt[NODES] += 1
    ix, iy, iz, jx, jy, jz, nx, ny, nz, fx, fy, fz = R
    if cur >= 0:
        mask, te, codes = slab4(A[1], cur, nx, ny, nz, fx, fy, fz, o[0], o[1], o[2], ix, iy,
                                iz, jx, jy, jz, tmin, best_t)
        if mask != 0:
            if mask & (mask - 1) == 0:
                if mask == 1:
                    cur = codes[0]
                elif mask == 2:
                    cur = codes[1]
                elif mask == 4:
                    cur = codes[2]
                else:
                    cur = codes[3]
                return cur, sp, best_t, best_pid, best_u, best_v, False
            base = sp
            for c in range(4):
                if mask >> c & 1:
                    t0 = te[c]
                    k = sp
                    while k > base and st_t[k - 1] <= t0:
                        st_t[k] = st_t[k - 1]
                        st_node[k] = st_node[k - 1]
                        k -= 1
                    st_t[k] = t0
                    nxt = codes[c]
                    st_node[k] = nxt
                    sp += 1
                    # on its way while the nearer ones are walked
                    if nxt >= 0:
                        prefetch_row(A[1], nxt, 2)
                    else:
                        prefetch_row(A[2], (-1 - nxt) >> 16, 1)
            sp -= 1
            return st_node[sp], sp, best_t, best_pid, best_u, best_v, False
    else:
        best_t, best_pid, best_u, best_v = leaf_closest(
            S, rec, sph, cur, o, d, tmin, tmax, cull, cnt, best_t, best_pid, best_u, best_v)
    while sp > 0:
        sp -= 1
        if st_t[sp] <= best_t:
            return st_node[sp], sp, best_t, best_pid, best_u, best_v, False
    return cur, sp, best_t, best_pid, best_u, best_v, True


@jit
def closest(A, S, o, d, tmin, tmax, cull, cnt):
    """(t, pid, u, v) of the closest hit of (o, d) in (tmin, tmax); pid -1, t inf if none.

    Same answer as brute force for every ray: the same primitive routine gives the same t,
    a node is skipped only when its entry t is strictly beyond the best hit, and
    :func:`closer` breaks ties by pid whatever the visiting order.
    """
    live, R, best_t, best_pid, best_u, best_v = walk_start(A, S, o, d, tmin, tmax, cull, cnt)
    if live:
        rec, sph = leaf_views(A)
        st_node = stack_i64(STACK)
        st_t = stack_f64(STACK)
        sp = np.int64(0)
        cur = np.int64(0)
        while live:
            cur, sp, best_t, best_pid, best_u, best_v, done = walk_step(
                A, S, rec, sph, st_node, st_t, o, d, R, tmin, tmax, cull, cnt, cur, sp,
                best_t, best_pid, best_u, best_v)
            live = not done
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
    if A[1].shape[0] == 0:
        return -1
    ox = o[0]
    oy = o[1]
    oz = o[2]
    ix, iy, iz, jx, jy, jz, nx, ny, nz, fx, fy, fz = _ray_setup(d)
    r0, r1 = _root_slab(A[4], ox, oy, oz, ix, iy, iz, jx, jy, jz, tmin, tmax)
    if not r0 <= r1:
        return -1
    rec, sph = leaf_views(A)
    st_node = stack_i64(STACK)
    sp = 0
    cur = np.int64(0)
    visited = 0
    blocker = -1
    while True:
        visited += 1
        if cur >= 0:
            # the children hit, in slot order (any order finds a blocker): the last one is
            # walked next, the others wait on the stack (the order of pushing all of them
            # and popping one, without the round trip through memory)
            mask, _, codes = slab4(A[1], cur, nx, ny, nz, fx, fy, fz, ox, oy, oz, ix, iy,
                                      iz, jx, jy, jz, tmin, tmax)
            if mask != 0:
                nxt = np.int64(0)
                have = False
                for c in range(4):
                    if mask >> c & 1:
                        if have:
                            st_node[sp] = nxt
                            sp += 1
                        nxt = codes[c]
                        have = True
                cur = nxt
                continue
        else:
            blocker = leaf_blocker(S, rec, sph, cur, o, d, tmin, tmax, opaque_only, cnt)
            if blocker >= 0:
                break
        if sp == 0:
            break
        sp -= 1
        cur = st_node[sp]
    cnt[NODES] += visited
    return blocker
