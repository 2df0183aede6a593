"""The one accelerator interface the integrator calls, and the kernels specialised per
accelerator.

``closest_hit`` / ``any_hit`` dispatch on the tag ``A[0]`` at run time (pbrt's TaggedPointer
idea), so the integrator is written once. A kernel compiled with them holds all five
accelerators; the first render compiled all of them whatever it used (105 s of CPU for the
default scene on the 2-core machine of benchmarks/RESULTS.md, ~39 s of it the grid, octree,
bounding spheres and brute force).

:func:`specialised` gives a kernel compiled for one accelerator only: a copy of the kernel,
and of every jitted function on its way to ``closest_hit`` / ``any_hit``, whose calls to
those two go straight to that accelerator's queries: copies of them named for the kind
(``closest__bvh``), compiled once and inlined by LLVM at each call (``jit(inline="llvm")``,
:mod:`scanray._llvm_inline`). Each copy is named for its kind (``render_tile__bvh``)
and so has its own entries in Numba's on-disk cache. No jitted function is passed to a
cached kernel (which misses the cache in every new process, see DESIGN.md). Choosing by
type instead (one tuple class per kind and ``numba.extending.overload``) was measured and
dropped: an overload compiles each inlined query once more on its own and types it twice,
which doubled the compile time of every inlined query (docs/architecture.md).

Packets (``closest_packet`` / ``any_packet``: up to 64 rays in one walk,
:mod:`scanray.accel.bvh_packet`) are the BVH's alone; the copies for the other kinds get
stubs that say they walked nothing, and a function of use only with packets is replaced
in their copies by its stub (:func:`packets_only`), so they compile none of it.

One inlining rule for every accelerator: the specialised kernels inline the queries of
whichever kind they are for (no call passes the scene tuple, ~65 ns a call, see _jit.py),
and the run-time dispatch calls all of them (grid, octree, bvh ... alike), so the
accelerator benchmarks compare equal call costs.
"""

import numpy as np
from numba import config
from numba.core.dispatcher import Dispatcher

from scanray._jit import jit, renamed, with_globals
from scanray.accel import (
    BSPHERE,
    BVH,
    GRID,
    KINDS,
    NAMES,
    OCTREE,
    brute,
    bsphere,
    bvh,
    bvh_packet,
    grid,
    module,
    octree,
)

_MODULES = {tag: module(name) for name, tag in KINDS.items()}
_NAMES = {v: k for k, v in KINDS.items()}


@jit(inline="always")
def closest_hit(A, S, o, d, tmin, tmax, cull, cnt):
    """(t, pid, u, v) of the closest hit of ray (o, d) in (tmin, tmax); pid -1, t inf if none.

    ``cull``: skip back faces of closed surfaces (primary rays). ``cnt``: counter row.
    """
    kind = A[0]
    if kind == BVH:
        return bvh.closest(A, S, o, d, tmin, tmax, cull, cnt)
    if kind == GRID:
        return grid.closest(A, S, o, d, tmin, tmax, cull, cnt)
    if kind == OCTREE:
        return octree.closest(A, S, o, d, tmin, tmax, cull, cnt)
    if kind == BSPHERE:
        return bsphere.closest(A, S, o, d, tmin, tmax, cull, cnt)
    return brute.closest(A, S, o, d, tmin, tmax, cull, cnt)


@jit(inline="always")
def any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt):
    """pid of a primitive hit in (tmin, tmax), or -1: shadow rays, first blocker wins.

    ``opaque_only``: ignore transmissive primitives (kt > 0); filtered shadows handle them.
    """
    kind = A[0]
    if kind == BVH:
        return bvh.any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt)
    if kind == GRID:
        return grid.any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt)
    if kind == OCTREE:
        return octree.any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt)
    if kind == BSPHERE:
        return bsphere.any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt)
    return brute.any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt)


@jit
def _no_closest_packet(A, S, R, pid, live, tmin, tmax, cull, cnt):
    """:func:`closest_packet` of an accelerator that walks no packets."""
    return False


@jit
def _no_any_packet(A, S, R, live, tmin, opaque_only, cnt):
    """:func:`any_packet` of an accelerator that walks no packets."""
    return False, np.uint64(0)


@jit
def _bvh_closest_packet(A, S, R, pid, live, tmin, tmax, cull, cnt):
    """:func:`closest_packet` of the BVH."""
    bvh_packet.closest(A, S, R, pid, live, tmin, tmax, cull, cnt)
    return True


@jit
def _bvh_any_packet(A, S, R, live, tmin, opaque_only, cnt):
    """:func:`any_packet` of the BVH."""
    return True, bvh_packet.any_hit(A, S, R, live, tmin, opaque_only, cnt)


@jit(inline="always")
def closest_packet(A, S, R, pid, live, tmin, tmax, cull, cnt):
    """The closest hits of the rays of a packet (:func:`scanray.accel.bvh_packet.closest`:
    ray buffer ``R``, lanes ``live``) where the accelerator walks packets (the BVH);
    returns whether it did. Where not, the caller traces the rays one by one."""
    if A[0] == BVH:
        return _bvh_closest_packet(A, S, R, pid, live, tmin, tmax, cull, cnt)
    return _no_closest_packet(A, S, R, pid, live, tmin, tmax, cull, cnt)


@jit(inline="always")
def any_packet(A, S, R, live, tmin, opaque_only, cnt):
    """(done, blocked): the shadow tests of a packet's rays
    (:func:`scanray.accel.bvh_packet.any_hit`) where the accelerator walks packets, else
    (False, 0) and the caller traces them one by one."""
    if A[0] == BVH:
        return _bvh_any_packet(A, S, R, live, tmin, opaque_only, cnt)
    return _no_any_packet(A, S, R, live, tmin, opaque_only, cnt)


def build(packed, kind: str = "bvh", **options) -> tuple:
    """Build the accelerator ``kind`` (one of scanray.accel.NAMES) over ``packed``."""
    if kind not in NAMES:
        raise KeyError(f"unknown accelerator {kind!r} (expected one of {', '.join(NAMES)})")
    return module(kind).build(packed, **options)


# ---------------------------------------------------------------- per-accelerator kernels

_QUERIES = {closest_hit: "closest", any_hit: "any_hit", closest_packet: "closest_packet",
            any_packet: "any_packet"}
#: the packet queries of each kind (traverse's own: only the BVH walks packets)
_PACKET_QUERIES = {
    "closest_packet": lambda kind: _bvh_closest_packet if kind == BVH else _no_closest_packet,
    "any_packet": lambda kind: _bvh_any_packet if kind == BVH else _no_any_packet,
}
#: functions of use only where the accelerator walks packets -> what a kind that walks
#: none calls instead (:func:`packets_only`)
_PACKETS_ONLY: dict = {}
_twins: dict = {}  # (kind, query name) -> the query as an inline="llvm" dispatcher
_copies: dict = {}  # (kernel, kind) -> its copy for that kind
_reaches: dict = {}  # kernel -> whether it calls closest_hit / any_hit, maybe indirectly


def packets_only(fn, stub) -> None:
    """Let the copies of the kernels for an accelerator that walks no packets (all but the
    BVH) call ``stub`` (a jitted function with ``fn``'s arguments and results) instead of
    ``fn``, which works on packets only: they then compile none of it (the default
    scene's first render, brute force: 3 s less)."""
    _PACKETS_ONLY[fn] = stub


def specialised(kernel, A):
    """``kernel`` (a jitted function taking the accelerator tuple ``A``), compiled for
    ``A``'s kind only: same arguments, same results (``kernel`` itself under
    NUMBA_DISABLE_JIT)."""
    return for_kind(kernel, int(A[0]))


def for_kind(fn, kind: int):
    """``fn``'s copy for accelerator tag ``kind`` (:func:`specialised`), or ``fn`` itself
    where it does not reach the queries; ``closest_hit`` / ``any_hit`` give that kind's
    query."""
    if config.DISABLE_JIT:
        return fn
    return _copy(fn, kind)


def _jitted_globals(fn):
    """(name, value) of the globals ``fn``'s code reads that are jitted functions."""
    g = fn.py_func.__globals__
    for name in fn.py_func.__code__.co_names:
        v = g.get(name)
        if isinstance(v, Dispatcher):
            yield name, v


def _reaches_queries(fn) -> bool:
    if fn not in _reaches:
        _reaches[fn] = fn in _QUERIES or any(_reaches_queries(v)
                                             for _, v in _jitted_globals(fn))
    return _reaches[fn]


def _copy(fn, kind: int):
    if fn in _QUERIES:
        key = (kind, _QUERIES[fn])
        if key not in _twins:
            name = _QUERIES[fn]
            query = (_PACKET_QUERIES[name](kind) if name in _PACKET_QUERIES
                     else getattr(_MODULES[kind], name))
            # a copy named for the kind: inlined by LLVM into the specialised kernels,
            # while the run-time dispatch keeps calling the query itself
            _twins[key] = jit(inline="llvm")(renamed(query.py_func, _NAMES[kind]))
        return _twins[key]
    if fn in _PACKETS_ONLY and kind != BVH:
        return _PACKETS_ONLY[fn]
    if not _reaches_queries(fn):
        return fn
    if (fn, kind) not in _copies:
        replace = {name: _copy(v, kind) for name, v in _jitted_globals(fn)
                   if _reaches_queries(v)}
        _copies[fn, kind] = with_globals(fn, replace, _NAMES[kind])
    return _copies[fn, kind]
