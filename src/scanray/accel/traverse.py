"""The one accelerator interface the integrator calls, dispatched on the tag ``A[0]``."""

from scanray._jit import jit
from scanray.accel import (
    BSPHERE,
    BVH,
    GRID,
    NAMES,
    OCTREE,
    brute,
    bsphere,
    bvh,
    grid,
    module,
    octree,
)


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


def build(packed, kind: str = "bvh", **options) -> tuple:
    """Build the accelerator ``kind`` (one of scanray.accel.NAMES) over ``packed``."""
    if kind not in NAMES:
        raise KeyError(f"unknown accelerator {kind!r} (expected one of {', '.join(NAMES)})")
    return module(kind).build(packed, **options)
