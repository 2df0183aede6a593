"""Ray-sphere intersection by the quadratic, in the numerically stable form.

|o + t d - c|^2 = r^2  gives  a t^2 + b t + c' = 0 with a = d.d, b = 2 d.(o-c),
c' = |o-c|^2 - r^2. The roots are taken as q = -(b + sign(b) sqrt(disc)) / 2,
t0 = q / a, t1 = c' / q (:mod:`scanray.geometry.quadratic`), which avoids the cancellation
of -b + sqrt(disc) when b^2 >> 4ac (pbrt-v4 section 6.2.2; Numerical Recipes 5.6).
"""

import math

from scanray._jit import jit
from scanray.geometry.quadratic import stable_roots


@jit
def intersect_sphere(cx, cy, cz, r, o, d, tmin, tmax):
    """t of the nearest hit of ray (o, d) with the sphere in (tmin, tmax), else inf.

    From inside the sphere the far root is returned; a tangent ray hits once (disc == 0).
    """
    ox = o[0] - cx
    oy = o[1] - cy
    oz = o[2] - cz
    a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    b = 2.0 * (d[0] * ox + d[1] * oy + d[2] * oz)
    c = ox * ox + oy * oy + oz * oz - r * r
    if a == 0.0:
        return math.inf
    # q == 0 (b == 0 and c == 0: origin on the surface, moving tangentially) gives no root
    t0, t1 = stable_roots(a, b, c)
    if t0 > tmin and t0 < tmax:
        return t0
    if t1 > tmin and t1 < tmax:
        return t1
    return math.inf
