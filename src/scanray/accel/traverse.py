"""The one accelerator interface the integrator calls, dispatched on the tag ``A[0]``."""

from scanray._jit import jit
from scanray.accel import brute


@jit
def closest_hit(A, S, o, d, tmin, tmax, cull, cnt):
    """(t, pid, u, v) of the closest hit of ray (o, d) in (tmin, tmax); pid -1 if none."""
    return brute.closest(A, S, o, d, tmin, tmax, cull, cnt)


@jit
def any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt):
    """pid of a primitive hit in (tmin, tmax), or -1: shadow rays, first blocker wins."""
    return brute.any_hit(A, S, o, d, tmin, tmax, opaque_only, cnt)
