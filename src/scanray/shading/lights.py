"""Lights: the direction to a light and its falloff at a point, for both pipelines.

A light row is ``S[S_LIGHTS][li]`` (columns ``LIGHT_*`` in scene/layout.py):

    point        L = (pos - p) / |pos - p|,  dist = |pos - p|,
                 atten = 1 / dist^2 with inverse-square falloff, POV-Ray's fade
                 2 / (1 + (dist / fade_distance)^fade_power) with a fade distance, else 1,
                 times max(0, -L.dir) for a lobed light (an emitter's stand-in in the
                 rasteriser, shading/emitters.py), or POV-Ray's spot factor for a spot
    area         n1 x n2 point lights on a parallelogram about pos (POV-Ray's area_light):
                 the ray tracer takes each, the rasteriser and radiosity's direct light
                 the centre
    directional  L = -dir (dir is the unit way the light travels), dist = inf, atten = 1

(Foley et al. 16.1.5 for the inverse-square term.) A point exactly at a point light
(``dist == 0``) has no direction to it: it gets L = 0 and atten = 0, so the caller's facing
test ``N.L > 0`` fails and the light adds nothing, the same in the ray tracer
(raytrace/integrator.py) and the rasteriser (raster/shade.py).
"""

import math

from scanray._jit import jit
from scanray.raytrace.samples import float_key, hash_uniform
from scanray.scene import layout as L

#: below this a distance's squares lose precision (subnormal): it is measured scaled
TINY_DIST = 1e-150


@jit(inline="always")
def light_at(light, p):
    """(unit vector from p to the light, distance to it, falloff factor) for one light row.

    light : (LIGHT_N,) float64 row of S[S_LIGHTS];  p : 3-tuple, the lit point.
    Returns ((lx, ly, lz), dist, atten): dist is inf for a directional light; at the
    position of a point light ((0, 0, 0), 0.0, 0.0). An area light is taken at its
    centre (the rasteriser's rule; the ray tracer takes each of its lights,
    :func:`light_sample_at`)."""
    if light[L.LIGHT_KIND] != L.LIGHT_POINT:
        return ((-light[L.LIGHT_DIR], -light[L.LIGHT_DIR + 1], -light[L.LIGHT_DIR + 2]),
                math.inf, 1.0)
    return _toward(light, light[L.LIGHT_POS], light[L.LIGHT_POS + 1], light[L.LIGHT_POS + 2],
                   p)


@jit(inline="always")
def light_count(light):
    """How many lights the row stands for: n1 x n2 for an area light, else 1."""
    return int(light[L.LIGHT_AREA_NU]) * int(light[L.LIGHT_AREA_NV])


@jit(inline="always")
def light_sample_at(light, p, k):
    """:func:`light_at` for light k of an area light's n1 x n2 (k = i + n1 j): the grid
    point location + axis1 (i / (n1 - 1) - 1/2) + axis2 (j / (n2 - 1) - 1/2), moved at
    random within its cell when jittered (POV-Ray 3.7 reference 3.4.6.2.1, area_light).
    The jitter is a hash of p and k, the same in every accelerator, tile and worker."""
    nu = int(light[L.LIGHT_AREA_NU])
    nv = int(light[L.LIGHT_AREA_NV])
    if nu * nv == 1 or light[L.LIGHT_KIND] != L.LIGHT_POINT:
        return light_at(light, p)
    i = k % nu
    j = k // nu
    fu = i / (nu - 1) - 0.5 if nu > 1 else 0.0
    fv = j / (nv - 1) - 0.5 if nv > 1 else 0.0
    if light[L.LIGHT_AREA_JITTER] > 0.0:
        a = float_key(p[0]) ^ (float_key(p[1]) * 31)
        b = float_key(p[2])
        if nu > 1:
            fu += (hash_uniform(a, b, 2 * k, 11) - 0.5) / (nu - 1)
        if nv > 1:
            fv += (hash_uniform(a, b, 2 * k + 1, 11) - 0.5) / (nv - 1)
    x = light[L.LIGHT_POS] + fu * light[L.LIGHT_AREA_U] + fv * light[L.LIGHT_AREA_V]
    y = light[L.LIGHT_POS + 1] + fu * light[L.LIGHT_AREA_U + 1] + fv * light[L.LIGHT_AREA_V + 1]
    z = light[L.LIGHT_POS + 2] + fu * light[L.LIGHT_AREA_U + 2] + fv * light[L.LIGHT_AREA_V + 2]
    return _toward(light, x, y, z, p)


@jit(inline="always")
def _toward(light, x, y, z, p):
    """light_at for a point light placed at (x, y, z)."""
    lx = x - p[0]
    ly = y - p[1]
    lz = z - p[2]
    dist = math.sqrt(lx * lx + ly * ly + lz * lz)
    scale = 1.0
    if dist < TINY_DIST:
        # the squares were subnormal (or zero): the way to the light scaled by its largest
        # component, so that its length and direction keep every bit (the distance itself
        # may be subnormal, with fewer)
        scale = max(abs(lx), abs(ly), abs(lz))
        if scale == 0.0:
            return (0.0, 0.0, 0.0), 0.0, 0.0
        lx /= scale
        ly /= scale
        lz /= scale
        dist = math.sqrt(lx * lx + ly * ly + lz * lz)
    far = dist * scale  # the distance (dist itself where it was not scaled)
    if light[L.LIGHT_FALLOFF] > 0.0:
        atten = 1.0 / (far * far)
    elif light[L.LIGHT_FADE_DIST] > 0.0:  # POV-Ray's fade (reference 3.4.6.4.1)
        atten = 2.0 / (1.0 + (far / light[L.LIGHT_FADE_DIST]) ** light[L.LIGHT_FADE_POW])
    else:
        atten = 1.0
    if light[L.LIGHT_LOBE] > 0.0 or light[L.LIGHT_SPOT] > 0.0:
        # cosine of the angle between the light's axis and the way to p
        cos = -(lx * light[L.LIGHT_DIR] + ly * light[L.LIGHT_DIR + 1]
                + lz * light[L.LIGHT_DIR + 2]) / dist
        if light[L.LIGHT_LOBE] > 0.0:  # an emitter's stand-in lights its front only
            atten *= max(cos, 0.0)
        else:
            atten *= spot_factor(light, cos)
    return (lx / dist, ly / dist, lz / dist), far, atten


@jit(inline="always")
def spot_factor(light, cos):
    """POV-Ray's spotlight at cos(angle off its axis): cos^tightness, times a smooth step
    (3t^2 - 2t^3) from 0 at the falloff angle to 1 at the radius angle (POV-Ray 3.7,
    reference 3.4.6.1.2 and lighting.cpp's cubic spline)."""
    if cos <= 0.0:
        return 0.0
    f = cos ** light[L.LIGHT_SPOT_TIGHTNESS] if light[L.LIGHT_SPOT_TIGHTNESS] > 0.0 else 1.0
    lo = light[L.LIGHT_SPOT_COS_FALLOFF]
    hi = light[L.LIGHT_SPOT_COS_RADIUS]
    if cos >= hi:
        return f
    if cos <= lo:
        return 0.0
    t = (cos - lo) / (hi - lo)
    return f * t * t * (3.0 - 2.0 * t)


@jit(inline="always")
def light_color(light, scale):
    """The light's colour Il times ``scale`` (its falloff, visibility ...), as (r, g, b)."""
    return (scale * light[L.LIGHT_COLOR], scale * light[L.LIGHT_COLOR + 1],
            scale * light[L.LIGHT_COLOR + 2])


@jit
def light_at_points(light, P, D, dist, atten):
    """:func:`light_at` at every row of P ((n, 3) float64) into D ((n, 3)), dist and atten
    ((n,)): the same rule for NumPy callers (radiosity's direct light)."""
    for i in range(P.shape[0]):
        ldir, di, a = light_at(light, (P[i, 0], P[i, 1], P[i, 2]))
        D[i, 0] = ldir[0]
        D[i, 1] = ldir[1]
        D[i, 2] = ldir[2]
        dist[i] = di
        atten[i] = a
