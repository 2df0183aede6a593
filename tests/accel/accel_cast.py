"""Shared by the accelerator tests: cast a batch of rays through any accelerator tuple.

Through the kernel compiled for the tuple's kind (``traverse.specialised``), as renders
and ``RayCaster`` run it: the accelerator's queries inlined into the caller.
"""

import numpy as np

from scanray._jit import jit
from scanray.accel.packet_simd import BUFFER, LANES, ROW_D, ROW_O, ROW_T
from scanray.accel.traverse import any_hit, any_packet, closest_hit, closest_packet, specialised


@jit(nrt=True)
def _cast(A, S, O, D, tmin, tmax, cull, opaque_only, cnt):
    """Closest hit and any-hit of rays O[i] + t D[i], t in (tmin[i], tmax[i]).

    O, D : (n, 3) float64. Returns t (n,) float64 (inf where missed), pid (n,) int64
    (-1 where missed) and blocker (n,) int64 (-1 where unblocked).
    """
    n = O.shape[0]
    t = np.empty(n)
    pid = np.empty(n, np.int64)
    blk = np.empty(n, np.int64)
    for i in range(n):
        o = (O[i, 0], O[i, 1], O[i, 2])
        d = (D[i, 0], D[i, 1], D[i, 2])
        t[i], pid[i], _, _ = closest_hit(A, S, o, d, tmin[i], tmax[i], cull, cnt)
        blk[i] = any_hit(A, S, o, d, tmin[i], tmax[i], opaque_only, cnt)
    return t, pid, blk


def cast(A, S, O, D, tmin, tmax, cull, opaque_only, cnt):
    """:func:`_cast` compiled for ``A``'s kind."""
    return specialised(_cast, A)(A, S, O, D, tmin, tmax, cull, opaque_only, cnt)


@jit(nrt=True)
def _cast_packets(A, S, O, D, lanes, tmin, tmax, cull, opaque_only, cnt):
    """:func:`_cast` through the packet queries: rays O[i], D[i] in packets of LANES,
    ray i in lane lanes[i] of its packet (lanes a permutation of part of 0..LANES-1 per
    packet, so that lanes are left out and rays sit in any lane), all with the same
    (tmin, ...) and closest hits within (tmin, inf), shadow tests within (tmin, tmax[i]).
    Returns t, pid, blocked (bool) and whether the accelerator walked packets."""
    n = O.shape[0]
    t = np.empty(n)
    pid = np.empty(n, np.int64)
    blk = np.zeros(n, np.bool_)
    R = np.zeros(BUFFER)
    lp = np.empty(LANES, np.int64)
    done = True
    i = 0
    while i < n:
        live = np.uint64(0)
        j = i
        while j < n and (j == i or lanes[j] > lanes[j - 1]):
            p = lanes[j]
            for k in range(3):
                R[(ROW_O + k) * LANES + p] = O[j, k]
                R[(ROW_D + k) * LANES + p] = D[j, k]
            live |= np.uint64(1) << np.uint64(p)
            j += 1
        done = closest_packet(A, S, R, lp, live, tmin, np.inf, cull, cnt) and done
        for k in range(i, j):
            t[k] = R[ROW_T * LANES + lanes[k]]
            pid[k] = lp[lanes[k]]
            R[ROW_T * LANES + lanes[k]] = tmax[k]
        ok, blocked = any_packet(A, S, R, live, tmin, opaque_only, cnt)
        done = done and ok
        for k in range(i, j):
            blk[k] = blocked >> np.uint64(lanes[k]) & np.uint64(1) != 0
        i = j
    return t, pid, blk, done


def cast_packets(A, S, O, D, lanes, tmin, tmax, cull, opaque_only, cnt):
    """:func:`_cast_packets` compiled for ``A``'s kind."""
    return specialised(_cast_packets, A)(A, S, O, D, lanes, tmin, tmax, cull, opaque_only,
                                         cnt)
