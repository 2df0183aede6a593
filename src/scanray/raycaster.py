"""Ray casting against a triangle mesh: arrays of rays in, arrays of hits out.

The public face of the accelerators for users who want hits, not images (trimesh's
``intersects_first`` / ``intersects_any``, Embree's ``rtcIntersect`` / ``rtcOccluded``)::

    caster = RayCaster(vertices, faces, accel="bvh")
    t, prim = caster.closest(origins, directions)      # inf / -1 where missed
    blocked = caster.occluded(origins, directions, tmax)

Every face is one primitive and ``prim`` indexes ``faces`` as given. t is in units of the
given direction (the hit point is ``o + t d``, directions need not be unit). Rays run in
parallel (``prange`` over blocks of rays, each block with its own counter row); on a BVH a
block's rays are walked in one flat loop of visits (:func:`_bvh_rays`).

The batch kernels :func:`closest_batch` and :func:`occluded_batch` take any packed scene and
accelerator tuple; the tests use them to hold every accelerator to brute force.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from scanray import stats
from scanray._jit import jit
from scanray._stack import stack_f64, stack_i64
from scanray.accel import BVH, KINDS, bvh, traverse
from scanray.accel.bvh import STACK
from scanray.accel.traverse import any_hit, closest_hit, specialised
from scanray.errors import SceneError
from scanray.scene.pack import single_mesh

#: Rays per parallel work item (and per counter row).
BLOCK = 256


@jit
def _ray(O, D, tmin, tmax, i):
    """Ray i of a batch, (origin, direction, tmin, tmax): an input of one row is shared by
    every ray. Left to LLVM to inline: Numba's IR inlining of it into the prange bodies
    trips the parfor array analysis (Numba 0.68: "Dimension mismatch")."""
    io = i if O.shape[0] > 1 else 0
    jd = i if D.shape[0] > 1 else 0
    return ((O[io, 0], O[io, 1], O[io, 2]), (D[jd, 0], D[jd, 1], D[jd, 2]),
            tmin[i if tmin.shape[0] > 1 else 0], tmax[i if tmax.shape[0] > 1 else 0])


@jit(parallel=True)
def closest_batch(A, S, O, D, tmin, tmax, cull, t_out, pid_out, u_out, v_out, C):
    """Closest hits of rays ``O[i] + t D[i]`` with t in (tmin[i], tmax[i]).

    O, D       : (n, 3) or (1, 3) float64 origins, directions (one row: shared by all)
    tmin, tmax : (n,) or (1,) float64
    t_out, pid_out, u_out, v_out : (n,) outputs: t (inf where missed), pid (-1),
                                   barycentrics u, v
    C          : (ceil(n / BLOCK), N_COUNTERS) int64 counter rows, one per block
    """
    n = t_out.shape[0]
    for blk in prange(C.shape[0]):
        c = C[blk]
        for i in range(blk * BLOCK, min(n, (blk + 1) * BLOCK)):
            o, d, lo, hi = _ray(O, D, tmin, tmax, i)
            # the dispatch and the accelerator's walk are inlined: no call passes the scene tuple
            t, pid, u, v = closest_hit(A, S, o, d, lo, hi, cull, c)
            t_out[i] = t
            pid_out[i] = pid
            u_out[i] = u
            v_out[i] = v


@jit(inline="always")
def _next_ray(A, S, O, D, tmin, tmax, cull, t_out, pid_out, u_out, v_out, c, rec, sph, st_node,
              st_t, nxt, end, w):
    """One visit of the walk ``w`` of :func:`_bvh_rays` (``(live, ray, o, d, lo, hi, R, cur,
    sp, best_t, best_pid, best_u, best_v)``); once it is done, its hit written out and
    the walk of the next ray of [nxt, end) that meets the root begun (rays that do not
    are answered on the way). Returns (nxt, the walk)."""
    live, i, o, d, lo, hi, R, cur, sp, best_t, best_pid, best_u, best_v = w
    if live:
        cur, sp, best_t, best_pid, best_u, best_v, done = bvh.walk_step(
            A, S, rec, sph, st_node, st_t, o, d, R, lo, hi, cull, c, cur, sp, best_t, best_pid,
            best_u, best_v)
        if not done:
            return nxt, (live, i, o, d, lo, hi, R, cur, sp, best_t, best_pid, best_u, best_v)
    while True:
        if i >= 0:
            t_out[i] = best_t if best_pid >= 0 else math.inf
            pid_out[i] = best_pid
            u_out[i] = best_u
            v_out[i] = best_v
        if nxt >= end:
            return nxt, (False, np.int64(-1), o, d, lo, hi, R, cur, sp, best_t, best_pid,
                         best_u, best_v)
        i = nxt
        nxt += 1
        o, d, lo, hi = _ray(O, D, tmin, tmax, i)
        live, R, best_t, best_pid, best_u, best_v = bvh.walk_start(A, S, o, d, lo, hi, cull, c)
        if live:
            return nxt, (live, i, o, d, lo, hi, R, np.int64(0), np.int64(0), best_t, best_pid,
                         best_u, best_v)


@jit
def _bvh_rays(A, S, O, D, tmin, tmax, cull, t_out, pid_out, u_out, v_out, c, first, end):
    """:func:`closest_batch`'s rays [first, end) on the BVH, in one flat loop of visits
    that goes from one ray's last visit straight to the next ray's first (the steps of
    ``bvh.closest``, so the same hits and counts). Measured against the loop of
    ``bvh.closest`` calls (the bunny, one thread, best of 11, in one process): 7 % faster
    on incoherent rays and 14 % on primary rays, 9 % on two threads."""
    rec, sph = bvh.leaf_views(A)
    st_node = stack_i64(STACK)
    st_t = stack_f64(STACK)
    z3 = (0.0, 0.0, 0.0)
    w = (False, np.int64(-1), z3, z3, 0.0, 0.0, bvh._ray_setup(z3), np.int64(0), np.int64(0),
         0.0, np.int64(-1), 0.0, 0.0)
    nxt = np.int64(first)
    while True:  # the first call begins the first walk; a walk not live: no rays are left
        nxt, w = _next_ray(A, S, O, D, tmin, tmax, cull, t_out, pid_out, u_out, v_out, c, rec,
                           sph, st_node, st_t, nxt, end, w)
        if not w[0]:
            break


@jit(parallel=True)
def closest_batch_bvh(A, S, O, D, tmin, tmax, cull, t_out, pid_out, u_out, v_out, C):
    """:func:`closest_batch` for a BVH (``A[0] == BVH``), its blocks walked by
    :func:`_bvh_rays`."""
    n = t_out.shape[0]
    for blk in prange(C.shape[0]):
        _bvh_rays(A, S, O, D, tmin, tmax, cull, t_out, pid_out, u_out, v_out, C[blk],
                  blk * BLOCK, min(n, (blk + 1) * BLOCK))


@jit(parallel=True)
def occluded_batch(A, S, O, D, tmin, tmax, opaque_only, B, C):
    """B[i] = True where some primitive lies on ray i within (tmin[i], tmax[i]); arguments
    as :func:`closest_batch`."""
    n = B.shape[0]
    for blk in prange(C.shape[0]):
        c = C[blk]
        for i in range(blk * BLOCK, min(n, (blk + 1) * BLOCK)):
            o, d, lo, hi = _ray(O, D, tmin, tmax, i)
            pid = any_hit(A, S, o, d, lo, hi, opaque_only, c)
            B[i] = pid >= 0


@jit
def _first_bad(X, nonzero):
    """Index of the first row of X ((n, 3) float64) with a NaN / inf (or, if ``nonzero``,
    all zeros), else -1: one pass instead of NumPy's several temporaries."""
    for i in range(X.shape[0]):
        x = X[i, 0]
        y = X[i, 1]
        z = X[i, 2]
        if not (abs(x) < math.inf and abs(y) < math.inf and abs(z) < math.inf):
            return i
        if nonzero and x == 0.0 and y == 0.0 and z == 0.0:
            return i
    return -1


def _blocks(n: int) -> np.ndarray:
    return stats.new(max(1, -(-n // BLOCK)))


def _float_array(name: str, a, tail: tuple[int, ...] | None) -> np.ndarray:
    try:
        arr = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected an array of numbers, got {type(a).__name__}") \
            from None
    if tail is not None and arr.shape[-len(tail):] != tail:
        raise ValueError(f"{name}: expected shape (..., {', '.join(map(str, tail))}), "
                         f"got {arr.shape}")
    return arr


def _rows(name: str, arr: np.ndarray, nonzero: bool = False) -> np.ndarray:
    """(k, 3) C-contiguous float64 rows of ``arr``, checked finite (and non-zero)."""
    rows = np.ascontiguousarray(arr.reshape(-1, 3))
    bad = _first_bad(rows, nonzero) if len(rows) else -1
    if bad >= 0:
        what = "NaN or infinite values" if not np.isfinite(rows[bad]).all() else \
            "a zero direction (every direction must be non-zero)"
        raise ValueError(f"{name}: contains {what} (row {bad})")
    return rows


class RayCaster:
    """Closest-hit and any-hit queries against one triangle mesh.

    vertices : (nv, 3) float, finite
    faces    : (nf, 3) int, vertex indices in [0, nv)
    accel    : one of ``scanray.accel.KINDS`` (``bvh``, ``grid``, ``octree``, ``bsphere``,
               ``none`` = brute force)
    options  : passed to the accelerator's build (e.g. ``leaf_size``, ``bins`` for bvh)
    """

    def __init__(self, vertices, faces, accel: str = "bvh", **options) -> None:
        v = _float_array("vertices", vertices, (3,))
        if v.ndim != 2:
            raise ValueError(f"vertices: expected shape (n, 3), got {v.shape}")
        if not np.isfinite(v).all():
            raise ValueError("vertices: contains NaN or infinite values")
        f = np.asarray(faces)
        if f.ndim != 2 or f.shape[1] != 3:
            raise ValueError(f"faces: expected shape (n, 3), got {f.shape}")
        if f.size and not np.issubdtype(f.dtype, np.integer):
            raise ValueError(f"faces: expected integer vertex indices, got dtype {f.dtype}")
        f = f.astype(np.int64)
        if f.size and (f.min() < 0 or f.max() >= len(v)):
            bad = int(f.min()) if f.min() < 0 else int(f.max())
            raise ValueError(f"faces: vertex index {bad} out of range [0, {len(v)})")
        if accel not in KINDS:
            raise SceneError(f"unknown accelerator {accel!r} (expected one of "
                             f"{', '.join(KINDS)})", field="accel")
        self.accel = accel
        self.n_faces = len(f)
        self._packed = single_mesh(v, f)
        self._A = traverse.build(self._packed, kind=accel, **options)
        #: counters of the last query (see scanray.stats.to_dict)
        self.counters = stats.new(1)

    @property
    def accelerator(self) -> tuple:
        """The accelerator tuple (see scanray.accel)."""
        return self._A

    def _rays(self, origins, directions, tmin, tmax):
        """Checked rays: (shape, O, D, tmin, tmax), each either one row shared by every ray
        or one row per ray (the kernels broadcast a single row without copying it)."""
        o = _float_array("origins", origins, (3,))
        d = _float_array("directions", directions, (3,))
        try:
            shape = np.broadcast_shapes(o.shape[:-1], d.shape[:-1])
        except ValueError:
            raise ValueError(f"origins {o.shape} and directions {d.shape} do not broadcast") \
                from None
        n = int(np.prod(shape))
        rows = []
        for name, a in (("origins", o), ("directions", d)):
            if a.shape[:-1] != shape and a[..., 0].size != 1:
                a = np.broadcast_to(a, shape + (3,))
            rows.append(_rows(name, a, nonzero=name == "directions"))
        lims = []
        for name, val in (("tmin", tmin), ("tmax", tmax)):
            a = np.asarray(val, dtype=np.float64)
            if np.isnan(a).any():
                raise ValueError(f"{name}: contains NaN")
            try:
                b = np.broadcast_to(a, shape)
            except ValueError:
                raise ValueError(f"{name}: shape {a.shape} does not broadcast to the rays' "
                                 f"{shape}") from None
            lims.append(np.ascontiguousarray(a.reshape(1) if a.size == 1 else b.reshape(-1)))
        return shape, n, rows[0], rows[1], lims[0], lims[1]

    def closest(self, origins, directions, tmin=0.0, tmax=math.inf, return_uv: bool = False):
        """First hit along each ray ``o + t d``, t in (tmin, tmax).

        origins, directions : (..., 3) float, broadcast against each other; directions
                              non-zero, any length (t is in units of the given direction)
        tmin, tmax          : float or array broadcast to the rays' shape ``(...)``

        Returns ``t`` ((...) float64, inf where missed) and ``prim`` ((...) int64, index into
        ``faces``, -1 where missed); with ``return_uv`` also the barycentrics ``u``, ``v`` of
        the hit (weights of the face's second and third vertex; 0 where missed).
        """
        shape, n, o, d, lo, hi = self._rays(origins, directions, tmin, tmax)
        t = np.empty(n)
        p = np.empty(n, np.int64)
        u = np.empty(n)
        v = np.empty(n)
        c = _blocks(n)
        if n:
            kernel = closest_batch_bvh if self._A[0] == BVH else \
                specialised(closest_batch, self._A)
            kernel(self._A, self._packed.arrays, o, d, lo, hi, False, t, p, u, v, c)
        self.counters = c
        if return_uv:
            return t.reshape(shape), p.reshape(shape), u.reshape(shape), v.reshape(shape)
        return t.reshape(shape), p.reshape(shape)

    def occluded(self, origins, directions, tmax=math.inf, tmin=0.0) -> np.ndarray:
        """(...) bool: True where any face lies on the ray within (tmin, tmax).

        Same arguments as :meth:`closest`; stops at the first blocker found, so it is
        cheaper than a closest-hit query (shadow rays: tmax = distance to the light).
        """
        shape, n, o, d, lo, hi = self._rays(origins, directions, tmin, tmax)
        b = np.empty(n, np.bool_)
        c = _blocks(n)
        if n:
            specialised(occluded_batch, self._A)(self._A, self._packed.arrays, o, d, lo, hi,
                                                 False, b, c)
        self.counters = c
        return b.reshape(shape)

    def stats(self) -> dict:
        """Counters of the last query, named (rays not counted: see scanray.stats)."""
        return stats.to_dict(self.counters)
