"""Ray packets through the 4-wide BVH: the closest hits and the shadow tests of up to 64
coherent rays (an 8 x 8 block of camera rays, or the shadow rays from their hits to one
light) in one walk.

A packet walks the tree once for all its rays, carrying a 64-bit mask of the rays still
in each subtree: a node's four children are each tested against every live ray at once
(:func:`scanray.accel.packet_simd.slab_lanes`, eight rays a vector operation), a child is
pushed with the mask of the rays that hit it, and a leaf tests its primitives for those
rays only (Wald, Slusallek, Benthin and Wagner 2001; Wald et al. 2014, Embree's packet
kernels). Where the rays of a walk share the upper levels of the tree, as the camera rays
of a block do when the primitives are small against the gaps between them, each node is
fetched and decided once for all of them: spheres-100,000 visits 0.5 nodes a camera ray
as a packet against 20 as single rays, and its camera rays take half the time (one
thread, docs/accel.md).

The answers are each ray's own, bit for bit: every lane takes the steps of
:func:`scanray.accel.bvh.closest` (``any_hit``) for its ray: the same planes first, the
same slab arithmetic, a child skipped for a ray only when its entry lies strictly beyond
that ray's closest hit, and the same primitive routine and tie rule at the leaves, so
each ray gets the exact closest hit whatever order the packet walks in. The near plane of
each axis depends on the sign of the ray's direction; rays of one packet that differ in
signs walk as separate packets, one a combination of signs (camera rays: nearly always
one).

Counters: a packet's visit to a node counts once in ``nodes_visited`` (that is the work
done); intersection tests count per ray, as always.
"""

from __future__ import annotations

import math

import numpy as np
from numba.cpython.unsafe.tuple import tuple_setitem

from scanray._jit import jit
from scanray._stack import stack_f64, stack_i64
from scanray.accel.bvh import STACK, _ray_setup, leaf_blocker, leaf_closest, leaf_views
from scanray.accel.packet_simd import (
    LANES,
    ROW_D,
    ROW_FAR,
    ROW_INV,
    ROW_O,
    ROW_T,
    ROW_U,
    ROW_V,
    lowest_bit,
    slab_lanes,
)
from scanray.accel.prims import any_unbounded, closest_unbounded
from scanray.scene import layout as L
from scanray.stats import NODES

_ONE = np.uint64(1)


@jit(inline="always")
def lane_ray(R, p):
    """(origin, direction) of lane ``p`` of the ray buffer ``R``."""
    return ((R[ROW_O * LANES + p], R[(ROW_O + 1) * LANES + p], R[(ROW_O + 2) * LANES + p]),
            (R[ROW_D * LANES + p], R[(ROW_D + 1) * LANES + p], R[(ROW_D + 2) * LANES + p]))


@jit(inline="always")
def _setup(R, live, code):
    """Fill the inverse-direction rows of the rays of ``live``; ``code[p]``: ray p's
    near-plane columns as one number (nx + 32 ny + 1024 nz, bvh._ray_setup)."""
    m = live
    while m != 0:
        p = lowest_bit(m)
        m &= m - _ONE
        _, d = lane_ray(R, p)
        ix, iy, iz, jx, jy, jz, nx, ny, nz, _, _, _ = _ray_setup(d)
        R[ROW_INV * LANES + p] = ix
        R[(ROW_INV + 1) * LANES + p] = iy
        R[(ROW_INV + 2) * LANES + p] = iz
        R[ROW_FAR * LANES + p] = jx
        R[(ROW_FAR + 1) * LANES + p] = jy
        R[(ROW_FAR + 2) * LANES + p] = jz
        code[p] = nx + 32 * ny + 1024 * nz


@jit(inline="always")
def _same_signs(live, code):
    """The rays of ``live`` whose near-plane columns are those of its lowest ray, and
    those columns (nx, ny, nz)."""
    c = code[lowest_bit(live)]
    m = np.uint64(0)
    rest = live
    while rest != 0:
        p = lowest_bit(rest)
        rest &= rest - _ONE
        if code[p] == c:
            m |= _ONE << np.uint64(p)
    return m, c & 31, (c >> 5) & 31, c >> 10


@jit(inline="always")
def _middle(m):
    """The lane of the middle set bit of ``m`` (m != 0)."""
    n = 0
    rest = m
    while rest != 0:
        rest &= rest - _ONE
        n += 1
    rest = m
    for _ in range(n // 2):
        rest &= rest - _ONE
    return lowest_bit(rest)


@jit(inline="always")
def _children(nodes32, kids32, cur, nx, ny, nz):
    """Node ``cur``'s four child boxes as float64, each its near planes then its far
    planes (the far column of an axis is the other half of the node row, bvh module doc),
    and their walk codes (bvh_simd.slab4's)."""
    box = nodes32[cur]
    fx = 12 - nx
    fy = 20 - ny
    fz = 28 - nz
    codes = (np.int64(0), np.int64(0), np.int64(0), np.int64(0))
    for c in range(4):
        kid = np.int64(kids32[cur, 24 + c])
        size = (np.int64(kids32[cur, 28 + (c >> 1)]) >> (16 * (c & 1))) & 0xFFFF
        codes = tuple_setitem(codes, c, kid if size == 0 else -1 - (kid * 65536 + size))
    bounds = (np.float64(box[nx]), np.float64(box[ny]), np.float64(box[nz]),
              np.float64(box[fx]), np.float64(box[fy]), np.float64(box[fz]),
              np.float64(box[nx + 1]), np.float64(box[ny + 1]), np.float64(box[nz + 1]),
              np.float64(box[fx + 1]), np.float64(box[fy + 1]), np.float64(box[fz + 1]),
              np.float64(box[nx + 2]), np.float64(box[ny + 2]), np.float64(box[nz + 2]),
              np.float64(box[fx + 2]), np.float64(box[fy + 2]), np.float64(box[fz + 2]),
              np.float64(box[nx + 3]), np.float64(box[ny + 3]), np.float64(box[nz + 3]),
              np.float64(box[fx + 3]), np.float64(box[fy + 3]), np.float64(box[fz + 3]))
    return bounds, codes


@jit(inline="always")
def _walk_closest(A, S, R, pid, group, nx, ny, nz, tmin, tmax, cull, cnt):
    """The closest hits of the rays of ``group`` (one sign combination) below the root,
    folded into R's ROW_T / ROW_U / ROW_V rows and ``pid``. Children are walked nearest
    first by the entry distance of the group's middle ray (an order only: any order
    gives every ray its exact closest hit)."""
    nodes32 = A[1].view(np.float32)
    kids32 = A[1].view(np.int32)
    rec, sph = leaf_views(A)
    q = _middle(group)
    qo, _ = lane_ray(R, q)
    qix = R[ROW_INV * LANES + q]
    qiy = R[(ROW_INV + 1) * LANES + q]
    qiz = R[(ROW_INV + 2) * LANES + q]
    st_node = stack_i64(STACK)
    st_mask = stack_i64(STACK)
    st_t = stack_f64(STACK)
    sp = 0
    cur = np.int64(0)
    live = group
    visited = 0
    while True:
        if cur >= 0:
            visited += 1
            base = sp
            bounds, codes = _children(nodes32, kids32, cur, nx, ny, nz)
            masks = slab_lanes(R, live, bounds, tmin)
            for c in range(4):
                m = masks[c]
                if m != 0:
                    code = codes[c]
                    t0 = max((bounds[6 * c] - qo[0]) * qix, (bounds[6 * c + 1] - qo[1]) * qiy,
                             (bounds[6 * c + 2] - qo[2]) * qiz)
                    k = sp
                    while k > base and st_t[k - 1] <= t0:
                        st_t[k] = st_t[k - 1]
                        st_node[k] = st_node[k - 1]
                        st_mask[k] = st_mask[k - 1]
                        k -= 1
                    st_t[k] = t0
                    st_node[k] = code
                    st_mask[k] = np.int64(m)
                    sp += 1
        else:
            rays = live
            while rays != 0:
                p = lowest_bit(rays)
                rays &= rays - _ONE
                o, d = lane_ray(R, p)
                t, pid[p], u, v = leaf_closest(S, rec, sph, cur, o, d, tmin, tmax, cull, cnt,
                                               R[ROW_T * LANES + p], pid[p],
                                               R[ROW_U * LANES + p], R[ROW_V * LANES + p])
                R[ROW_T * LANES + p] = t
                R[ROW_U * LANES + p] = u
                R[ROW_V * LANES + p] = v
        if sp == 0:
            break
        sp -= 1
        cur = st_node[sp]
        live = np.uint64(st_mask[sp])
    cnt[NODES] += visited


@jit
def closest(A, S, R, pid, live, tmin, tmax, cull, cnt):
    """The closest hits in (tmin, tmax) of the rays of ``live`` (uint64 mask of lanes)
    whose origins and directions fill ``R``'s first six rows: t in R's ROW_T row (inf
    where missed), barycentrics in ROW_U / ROW_V, pid in ``pid`` ((LANES,) int64, -1
    where missed). Each is :func:`scanray.accel.bvh.closest`'s answer for that ray."""
    code = stack_i64(LANES)
    m = live
    while m != 0:
        p = lowest_bit(m)
        m &= m - _ONE
        o, d = lane_ray(R, p)
        t, k, u, v = tmax, -1, 0.0, 0.0
        if S[L.S_UNBOUNDED].shape[0] > 0:
            t, k, u, v = closest_unbounded(S, o, d, tmin, tmax, cull, cnt, t, k, u, v)
        R[ROW_T * LANES + p] = t
        R[ROW_U * LANES + p] = u
        R[ROW_V * LANES + p] = v
        pid[p] = k
    if A[1].shape[0] > 0 and live != 0:
        _setup(R, live, code)
        rest = live
        while rest != 0:
            group, nx, ny, nz = _same_signs(rest, code)
            rest &= ~group
            _walk_closest(A, S, R, pid, group, nx, ny, nz, tmin, tmax, cull, cnt)
    m = live
    while m != 0:
        p = lowest_bit(m)
        m &= m - _ONE
        if pid[p] < 0:
            R[ROW_T * LANES + p] = math.inf


@jit(inline="always")
def _walk_any(A, S, R, group, nx, ny, nz, tmin, opaque_only, cnt):
    """The rays of ``group`` (one sign combination) that some primitive of the tree
    blocks within (tmin, R[ROW_T]), as a mask; a ray found blocked leaves the walk."""
    nodes32 = A[1].view(np.float32)
    kids32 = A[1].view(np.int32)
    rec, sph = leaf_views(A)
    st_node = stack_i64(STACK)
    st_mask = stack_i64(STACK)
    sp = 0
    cur = np.int64(0)
    live = group
    blocked = np.uint64(0)
    visited = 0
    while True:
        live &= ~blocked
        if live != 0:
            if cur >= 0:
                visited += 1
                bounds, codes = _children(nodes32, kids32, cur, nx, ny, nz)
                masks = slab_lanes(R, live, bounds, tmin)
                for c in range(4):
                    m = masks[c]
                    if m != 0:
                        st_node[sp] = codes[c]
                        st_mask[sp] = np.int64(m)
                        sp += 1
            else:
                rays = live
                while rays != 0:
                    p = lowest_bit(rays)
                    rays &= rays - _ONE
                    o, d = lane_ray(R, p)
                    if leaf_blocker(S, rec, sph, cur, o, d, tmin, R[ROW_T * LANES + p],
                                    opaque_only, cnt) >= 0:
                        blocked |= _ONE << np.uint64(p)
        if sp == 0 or blocked == group:
            break
        sp -= 1
        cur = st_node[sp]
        live = np.uint64(st_mask[sp])
    cnt[NODES] += visited
    return blocked


@jit
def any_hit(A, S, R, live, tmin, opaque_only, cnt):
    """Mask of the rays of ``live`` that some primitive blocks within (tmin, R[ROW_T])
    (opaque ones only if asked): for each ray, whether :func:`scanray.accel.bvh.any_hit`
    finds a blocker. Origins and directions as for :func:`closest`."""
    blocked = np.uint64(0)
    if S[L.S_UNBOUNDED].shape[0] > 0:
        m = live
        while m != 0:
            p = lowest_bit(m)
            m &= m - _ONE
            o, d = lane_ray(R, p)
            if any_unbounded(S, o, d, tmin, R[ROW_T * LANES + p], opaque_only, cnt) >= 0:
                blocked |= _ONE << np.uint64(p)
    rest = live & ~blocked
    if A[1].shape[0] > 0 and rest != 0:
        code = stack_i64(LANES)
        _setup(R, rest, code)
        while rest != 0:
            group, nx, ny, nz = _same_signs(rest, code)
            rest &= ~group
            blocked |= _walk_any(A, S, R, group, nx, ny, nz, tmin, opaque_only, cnt)
    return blocked
