"""Ray-box intersection by slabs (Kay & Kajiya 1986; Williams et al. 2005 for the
inverse-direction form). With ``error_model="numpy"`` a zero direction component gives
inv = +-inf and the slab test still works for origins off the slab planes.
"""

import math

from scanray._jit import jit


@jit
def slab_interval(bmin0, bmin1, bmin2, bmax0, bmax1, bmax2, o, inv, tmin, tmax):
    """(t_near, t_far) of the ray inside the box clipped to [tmin, tmax]; near > far: miss.

    ``inv`` is (1/dx, 1/dy, 1/dz). NaN from 0*inf (origin on a slab plane, direction
    parallel) is absorbed by the min/max order so that such rays count as inside.
    """
    t0 = tmin
    t1 = tmax
    for k in range(3):
        if k == 0:
            lo, hi, ok, ik = bmin0, bmax0, o[0], inv[0]
        elif k == 1:
            lo, hi, ok, ik = bmin1, bmax1, o[1], inv[1]
        else:
            lo, hi, ok, ik = bmin2, bmax2, o[2], inv[2]
        ta = (lo - ok) * ik
        tb = (hi - ok) * ik
        if ta > tb:
            ta, tb = tb, ta
        # comparisons with NaN are false, so a NaN slab leaves the interval unchanged
        if ta > t0:
            t0 = ta
        if tb < t1:
            t1 = tb
    return t0, t1


@jit
def intersect_box(box, i, o, d, tmin, tmax):
    """t of the nearest hit of (o, d) with the solid box row ``i`` ((n, 6): min, max).

    From inside the box the exit point is returned (the box is a closed surface).
    """
    inv = (1.0 / d[0], 1.0 / d[1], 1.0 / d[2])
    t0, t1 = slab_interval(box[i, 0], box[i, 1], box[i, 2], box[i, 3], box[i, 4], box[i, 5],
                           o, inv, -math.inf, math.inf)
    if t0 > t1:
        return math.inf
    if t0 > tmin and t0 < tmax:
        return t0
    if t1 > tmin and t1 < tmax:
        return t1
    return math.inf


@jit
def box_normal(box, i, p):
    """Outward normal of the box face nearest to the point p on its surface."""
    best = math.inf
    axis = 0
    sign = 1.0
    for k in range(3):
        dlo = abs(p[k] - box[i, k])
        dhi = abs(p[k] - box[i, 3 + k])
        if dlo < best:
            best, axis, sign = dlo, k, -1.0
        if dhi < best:
            best, axis, sign = dhi, k, 1.0
    if axis == 0:
        return (sign, 0.0, 0.0)
    if axis == 1:
        return (0.0, sign, 0.0)
    return (0.0, 0.0, sign)
