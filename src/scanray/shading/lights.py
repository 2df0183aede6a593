"""Lights: the direction to a light and its falloff at a point, for both pipelines.

A light row is ``S[S_LIGHTS][li]`` (columns ``LIGHT_*`` in scene/layout.py):

    point        L = (pos - p) / |pos - p|,  dist = |pos - p|,
                 atten = 1 / dist^2 with inverse-square falloff, POV-Ray's fade
                 2 / (1 + (dist / fade_distance)^fade_power) with a fade distance, else 1,
                 times max(0, -L.dir) for a lobed light (an emitter's stand-in in the
                 rasteriser, shading/emitters.py)
    directional  L = -dir (dir is the unit way the light travels), dist = inf, atten = 1

(Foley et al. 16.1.5 for the inverse-square term.) A point exactly at a point light
(``dist == 0``) has no direction to it: it gets L = 0 and atten = 0, so the caller's facing
test ``N.L > 0`` fails and the light adds nothing, the same in the ray tracer
(raytrace/integrator.py) and the rasteriser (raster/shade.py).
"""

import math

from scanray._jit import jit
from scanray.scene import layout as L


@jit(inline="always")
def light_at(light, p):
    """(unit vector from p to the light, distance to it, falloff factor) for one light row.

    light : (LIGHT_N,) float64 row of S[S_LIGHTS];  p : 3-tuple, the lit point.
    Returns ((lx, ly, lz), dist, atten): dist is inf for a directional light; at the
    position of a point light ((0, 0, 0), 0.0, 0.0)."""
    if light[L.LIGHT_KIND] != L.LIGHT_POINT:
        return ((-light[L.LIGHT_DIR], -light[L.LIGHT_DIR + 1], -light[L.LIGHT_DIR + 2]),
                math.inf, 1.0)
    lx = light[L.LIGHT_POS] - p[0]
    ly = light[L.LIGHT_POS + 1] - p[1]
    lz = light[L.LIGHT_POS + 2] - p[2]
    dist = math.sqrt(lx * lx + ly * ly + lz * lz)
    if dist == 0.0:
        return (0.0, 0.0, 0.0), 0.0, 0.0
    if light[L.LIGHT_FALLOFF] > 0.0:
        atten = 1.0 / (dist * dist)
    elif light[L.LIGHT_FADE_DIST] > 0.0:  # POV-Ray's fade (reference 3.4.6.4.1)
        atten = 2.0 / (1.0 + (dist / light[L.LIGHT_FADE_DIST]) ** light[L.LIGHT_FADE_POW])
    else:
        atten = 1.0
    if light[L.LIGHT_LOBE] > 0.0:  # an emitter's stand-in lights its front only
        cos = -(lx * light[L.LIGHT_DIR] + ly * light[L.LIGHT_DIR + 1]
                + lz * light[L.LIGHT_DIR + 2]) / dist
        atten *= max(cos, 0.0)
    return (lx / dist, ly / dist, lz / dist), dist, atten


@jit(inline="always")
def light_color(light, scale):
    """The light's colour Il times ``scale`` (its falloff, visibility ...), as (r, g, b)."""
    return (scale * light[L.LIGHT_COLOR], scale * light[L.LIGHT_COLOR + 1],
            scale * light[L.LIGHT_COLOR + 2])
