"""Shared by the accelerator tests: cast a batch of rays through any accelerator tuple.

Through the kernel compiled for the tuple's kind (``traverse.specialised``), as renders
and ``RayCaster`` run it: the accelerator's queries inlined into the caller.
"""

import numpy as np

from scanray._jit import jit
from scanray.accel.traverse import any_hit, closest_hit, specialised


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
