"""``none``: every ray against every primitive, the baseline every accelerator must match.

Uses no arrays of ``A``; ``build`` returns an empty accelerator tuple.
"""

from __future__ import annotations

import math

import numpy as np

from scanray._jit import jit
from scanray.accel.prims import (
    any_unbounded,
    closer,
    finish_closest,
    intersect_prim,
    is_opaque,
)
from scanray.scene import layout as L


def empty_accel(kind: int) -> tuple:
    """An accelerator tuple of the common type with nothing in it."""
    return (np.int64(kind), np.zeros((0, 6)), np.zeros((0, 3), np.int64), np.zeros(0, np.int64),
            np.zeros(1), np.zeros(1, np.int64))


def build(packed, **_options) -> tuple:
    from scanray.accel import NONE

    return empty_accel(NONE)


@jit
def closest(A, S, o, d, tmin, tmax, cull, cnt):
    """(t, pid, u, v) of the closest hit over all primitives; pid = -1, t = inf if none."""
    best_t = tmax
    best_pid = -1
    best_u = 0.0
    best_v = 0.0
    bnd = S[L.S_BOUNDED]
    for k in range(bnd.shape[0]):
        pid = bnd[k]
        t, u, v = intersect_prim(S, pid, o, d, tmin, tmax, cull, cnt)
        if t < math.inf and closer(t, pid, best_t, best_pid):
            best_t, best_pid, best_u, best_v = t, pid, u, v
    return finish_closest(S, o, d, tmin, tmax, cull, cnt, best_t, best_pid, best_u, best_v)


@jit
def any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt):
    """pid of some primitive hit in (tmin, tmax) (opaque ones only if asked), else -1."""
    bnd = S[L.S_BOUNDED]
    for k in range(bnd.shape[0]):
        pid = bnd[k]
        if opaque_only and not is_opaque(S, pid):
            continue
        t, _, _ = intersect_prim(S, pid, o, d, tmin, tmax, False, cnt)
        if t < math.inf:
            return pid
    return any_unbounded(S, o, d, tmin, tmax, opaque_only, cnt)
