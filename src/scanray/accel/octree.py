"""``octree``: PLACEHOLDER delegating to brute force until the real structure lands."""

from scanray._jit import jit
from scanray.accel import OCTREE, brute


def build(packed, **options) -> tuple:
    return brute.empty_accel(OCTREE)


@jit
def closest(A, S, o, d, tmin, tmax, cull, cnt):
    return brute.closest(A, S, o, d, tmin, tmax, cull, cnt)


@jit
def any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt):
    return brute.any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt)
