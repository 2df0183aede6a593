"""Ray-cone intersection: a truncated cone about an axis as a quadric, closed by two discs
when capped (pbrt-v4 6.3-6.5, with the axis in world space instead of an object frame).

Measure z from the base along the unit axis a and split a ray's origin offset w = o - base
and direction d into axial parts (w_z, d_z) and perpendicular parts (w_p, d_p). The radius
grows linearly, rho(z) = r0 + k z with k = (r1 - r0) / height, so the side is

    |w_p + t d_p|^2 = (rho_w + k d_z t)^2,    rho_w = r0 + k w_z,

a t^2 + b t + c = 0 with a = d_p.d_p - k^2 d_z^2, b = 2 (d_p.w_p - k d_z rho_w),
c = w_p.w_p - rho_w^2, solved in the stable form (:mod:`scanray.geometry.quadratic`); a root
counts when 0 <= z <= height (to within RIM_SLACK_REL, see below), which also drops the
cone's mirror nappe beyond the apex. A
cylinder is k = 0 (:mod:`scanray.geometry.cylinder`), for which these are its own terms
exactly. The caps are discs of radius r0 at the base (normal -a) and r1 at the cap end
(normal +a), absent where a radius is 0 (the apex). The side's z range and the caps' radii
are both widened by RIM_SLACK_REL of the ray's offset and the shape's size, so a ray through
a rim meets the side or a cap even when rounding puts it a hair outside both.

Phase one returns the part hit (layout.PART_*) as the hit's u; :func:`cone_surface` turns
it into the normal and pbrt's texture coordinates: u = phi / 2 pi about the axis from the
reference direction, v = z / height on the side; the caps as discs
(:mod:`scanray.geometry.disc`).
"""

import math

from scanray._jit import jit
from scanray.geometry.disc import azimuth, hit_disc
from scanray.geometry.quadratic import stable_roots
from scanray.geometry.vec import dot, madd, normalize, sub
from scanray.scene import layout as L
from scanray.tolerances import RIM_SLACK_REL


@jit
def hit_cone(bx, by, bz, ax, ay, az, h, r0, r1, capped, o, d, tmin, tmax):
    """(t, part) of the nearest hit of ray (o, d) in (tmin, tmax); t = inf where missed.

    base b, unit axis a, height h > 0, radii r0, r1 >= 0 (not both 0); ``capped``: closed by
    the end discs. part: PART_SIDE, PART_BASE or PART_CAP, as a float (the hit's u). From
    inside (an open cone, or a capped one) the exit is returned; a tangent ray hits once.
    """
    wx = o[0] - bx
    wy = o[1] - by
    wz = o[2] - bz
    w_z = wx * ax + wy * ay + wz * az
    d_z = d[0] * ax + d[1] * ay + d[2] * az
    # perpendicular parts, formed explicitly: |w|^2 - w_z^2 would cancel for far origins
    wpx = wx - w_z * ax
    wpy = wy - w_z * ay
    wpz = wz - w_z * az
    dpx = d[0] - d_z * ax
    dpy = d[1] - d_z * ay
    dpz = d[2] - d_z * az
    k = (r1 - r0) / h
    rho_w = r0 + k * w_z
    qa = dpx * dpx + dpy * dpy + dpz * dpz - k * k * d_z * d_z
    qb = 2.0 * (dpx * wpx + dpy * wpy + dpz * wpz - k * d_z * rho_w)
    qc = wpx * wpx + wpy * wpy + wpz * wpz - rho_w * rho_w
    t0, t1 = stable_roots(qa, qb, qc)
    # the side's z range and the caps' radii are widened by more than the rounding they
    # carry, so that a ray through a rim is never missed by both the side (z a hair
    # outside) and the cap (rho a hair outside): a ray ill-conditioned for one (nearly
    # tangent to the side, or grazing the cap's plane) is well-conditioned for the other
    slack = RIM_SLACK_REL * (abs(wx) + abs(wy) + abs(wz) + h + r0 + r1)
    best = math.inf
    part = float(L.PART_SIDE)
    if t0 > tmin and t0 < tmax:
        z = w_z + t0 * d_z
        if z >= -slack and z <= h + slack:
            best = t0
    if best == math.inf and t1 > tmin and t1 < tmax:
        z = w_z + t1 * d_z
        if z >= -slack and z <= h + slack:
            best = t1
    if capped:
        # a cap counts only when strictly nearer than the side's hit: at the rim the side wins
        lim = min(best, tmax)
        if r0 > 0.0:
            t = hit_disc(bx, by, bz, -ax, -ay, -az, r0 + slack, 0.0, o, d, tmin, lim)
            if t < lim:
                best = t
                lim = t
                part = float(L.PART_BASE)
        if r1 > 0.0:
            t = hit_disc(bx + h * ax, by + h * ay, bz + h * az, ax, ay, az, r1 + slack, 0.0,
                         o, d, tmin, lim)
            if t < lim:
                best = t
                part = float(L.PART_CAP)
    return best, part


@jit
def cone_surface(b, a, ref, h, r0, r1, p, part):
    """(unit outward normal, uv) at the point p of part ``part`` (see the module docstring).

    b, a, ref: base, unit axis, unit reference direction as tuples. On the side the normal is
    the gradient of |q_p| - rho(z), (n_r - k a) / |n_r - k a| for n_r the radial unit
    vector; at an apex (q_p = 0) n_r is taken along ref.
    """
    q = sub(p, b)
    if part == L.PART_BASE or part == L.PART_CAP:
        if part == L.PART_BASE:
            n = (-a[0], -a[1], -a[2])
            r = r0
        else:
            n = a
            r = r1
            q = sub(p, madd(b, a, h))
        rho = math.sqrt(dot(q, q))
        return n, (azimuth(q, a, ref) / (2.0 * math.pi), (r - rho) / r)
    z = dot(q, a)
    qp = (q[0] - z * a[0], q[1] - z * a[1], q[2] - z * a[2])
    rho = math.sqrt(dot(qp, qp))
    if rho > 0.0:
        nr = (qp[0] / rho, qp[1] / rho, qp[2] / rho)
    else:
        nr = ref
    k = (r1 - r0) / h
    n = normalize((nr[0] - k * a[0], nr[1] - k * a[1], nr[2] - k * a[2]))
    return n, (azimuth(q, a, ref) / (2.0 * math.pi), z / h)


@jit
def intersect_cone(cone, i, o, d, tmin, tmax):
    """(t, part) of (o, d) with cone row ``i`` of ``cone`` ((n, CONE_N) float64)."""
    b = L.CONE_BASE
    a = L.CONE_AXIS
    return hit_cone(cone[i, b], cone[i, b + 1], cone[i, b + 2], cone[i, a], cone[i, a + 1],
                    cone[i, a + 2], cone[i, L.CONE_HEIGHT], cone[i, L.CONE_R0],
                    cone[i, L.CONE_R1], cone[i, L.CONE_CAPPED] != 0.0, o, d, tmin, tmax)


@jit
def cone_row_surface(cone, i, p, part):
    """(unit outward normal, uv) of cone row ``i`` at its point p on part ``part``."""
    b = L.CONE_BASE
    a = L.CONE_AXIS
    f = L.CONE_REF
    return cone_surface((cone[i, b], cone[i, b + 1], cone[i, b + 2]),
                        (cone[i, a], cone[i, a + 1], cone[i, a + 2]),
                        (cone[i, f], cone[i, f + 1], cone[i, f + 2]),
                        cone[i, L.CONE_HEIGHT], cone[i, L.CONE_R0], cone[i, L.CONE_R1], p, part)
