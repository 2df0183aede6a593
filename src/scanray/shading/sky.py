"""The sky: what a ray that leaves the scene sees, as a function of its direction
(POV-Ray's ``sky_sphere``), for both pipelines.

The table is ``S[S_SKY]`` (scene/layout.py, ``SKY_*``): layers, top layer first, each a
header row and its colour map's entries. For the unit direction d a layer's value is
v = G . d + offset, wrapped by POV-Ray's ramp wave (``ContinuousPattern::Evaluate`` in
POV-Ray 3.7's pattern.cpp: ``fmod(v, 1.00001)``, plus 1 when negative, so the pattern
repeats with period 1 but v = 1 itself keeps the top of the map). The map interpolates
linearly between its entries and holds its end colours beyond them. Layers composite as
in POV-Ray 3.7's ``Trace::ComputeSky``: a layer adds rgb (1 - filter - transmit) times the
light let through the layers above it, and lets through rgb filter + transmit of what lies
below; the background colour lies under all of them. An empty table is the constant
background, which the callers keep as their fast path.
"""

import math

import numpy as np
from numba import prange

from scanray._jit import jit
from scanray.camera import primary_ray
from scanray.scene import layout as L

#: POV-Ray's ramp-wave modulus (pattern.cpp): a little over 1, so that v = 1 stays 1
RAMP_PERIOD = 1.00001


@jit
def ramp(v):
    """POV-Ray's ramp wave of a pattern value: fmod(v, 1.00001), then into [0, 1)."""
    v = np.fmod(v, RAMP_PERIOD)  # C's fmod (Numba has no math.fmod)
    if v < 0.0:
        v -= math.floor(v)
    return v


@jit(inline="always")
def _entry(sky, j):
    """(r, g, b, filter, transmit) of colour-map row j."""
    return (sky[j, L.SKY_COLOR], sky[j, L.SKY_COLOR + 1], sky[j, L.SKY_COLOR + 2],
            sky[j, L.SKY_FILTER], sky[j, L.SKY_TRANSMIT])


@jit
def color_map(sky, first, n, v):
    """(r, g, b, filter, transmit) at value v of the colour map in rows first .. first+n-1
    of the sky table: linear between the entries around v, the end entries beyond them."""
    if v <= sky[first, L.SKY_VALUE]:
        return _entry(sky, first)
    for j in range(first + 1, first + n):
        v1 = sky[j, L.SKY_VALUE]
        if v <= v1:
            # v0 < v <= v1 (v passed every earlier entry), so v1 - v0 > 0
            v0 = sky[j - 1, L.SKY_VALUE]
            w = (v - v0) / (v1 - v0)
            a = _entry(sky, j - 1)
            b = _entry(sky, j)
            return (a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]),
                    a[2] + w * (b[2] - a[2]), a[3] + w * (b[3] - a[3]),
                    a[4] + w * (b[4] - a[4]))
    return _entry(sky, first + n - 1)


@jit
def sky_color(sky, d, bg):
    """Linear RGB seen along direction d (any length) under the sky table ``sky``
    ((nsky, SKY_N) float64, S[S_SKY], not empty) over the background colour ``bg``."""
    s = 1.0 / math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    x = d[0] * s
    y = d[1] * s
    z = d[2] * s
    r = 0.0
    g = 0.0
    b = 0.0
    fr = 1.0  # light of what lies below let through the layers so far
    fg = 1.0
    fb = 1.0
    i = 0
    while i < sky.shape[0]:
        n = int(sky[i, L.SKY_COUNT])
        v = ramp(sky[i, L.SKY_G] * x + sky[i, L.SKY_G + 1] * y + sky[i, L.SKY_G + 2] * z
                 + sky[i, L.SKY_OFFSET])
        cr, cg, cb, cf, ct = color_map(sky, i + 1, n, v)
        op = 1.0 - cf - ct
        r += cr * op * fr
        g += cg * op * fg
        b += cb * op * fb
        fr *= cr * cf + ct
        fg *= cg * cf + ct
        fb *= cb * cf + ct
        i += 1 + n
    return r + bg[0] * fr, g + bg[1] * fg, b + bg[2] * fb


@jit(parallel=True)
def fill_sky(sky, cam, tri, bg, img):
    """The rasteriser's background: img[y, x] = the sky along the camera ray through the
    pixel's centre, where tri[y, x] < 0 (no triangle drawn there).

    sky : (nsky, SKY_N) float64 S[S_SKY];  cam : (CAM_N,) float64 camera.pack_camera
    tri : (H, W) int32, -1 where empty;  bg : (3,) float64;  img : (H, W, 3) float32"""
    H, W = tri.shape
    for y in prange(H):
        for x in range(W):
            if tri[y, x] < 0:
                _, d = primary_ray(cam, x + 0.5, y + 0.5)
                c = sky_color(sky, d, bg)
                img[y, x, 0] = c[0]
                img[y, x, 1] = c[1]
                img[y, x, 2] = c[2]
