"""The roots of a t^2 + b t + c = 0 in the numerically stable form, for every quadric.

q = -(b + sign(b) sqrt(disc)) / 2, t0 = q / a, t1 = c / q: no cancellation of -b + sqrt(disc)
when b^2 >> 4ac (pbrt-v4 section 6.2.2; Numerical Recipes 5.6). With ``error_model="numpy"``
a == 0 (a cone's ray parallel to a slant line) gives q / a = +-inf and t1 = c / q the one
root of the linear equation b t + c = 0, so the linear case needs no branch of its own.
"""

import math

from scanray._jit import jit


@jit
def stable_roots(a, b, c):
    """(t0, t1), t0 <= t1, the real roots; (inf, inf) when there are none.

    A double root (disc == 0, a tangent ray) is returned twice; q == 0 (b == 0 and c == 0,
    or a == b == 0) has no usable root and gives (inf, inf).
    """
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return math.inf, math.inf
    q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
    if q == 0.0:
        return math.inf, math.inf
    t0 = q / a
    t1 = c / q
    if t0 > t1:
        t0, t1 = t1, t0
    return t0, t1
