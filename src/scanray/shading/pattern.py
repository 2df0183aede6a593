"""Surface colour C at a point: solid, 3-D checker, or a bilinear texture lookup."""

import math

from scanray._jit import jit
from scanray.scene import layout as L
from scanray.tolerances import CHECKER_BIAS


@jit
def checker_parity(p, s):
    """floor(x/s) + floor(y/s) + floor(z/s), mod 2 (0 even, 1 odd)."""
    k = (math.floor(p[0] / s + CHECKER_BIAS) + math.floor(p[1] / s + CHECKER_BIAS)
         + math.floor(p[2] / s + CHECKER_BIAS))
    return int(k) & 1


@jit
def texel(S, ti, x, y):
    info = S[L.S_TEX_INFO]
    tex = S[L.S_TEX_TEXELS]
    w = info[ti, 1]
    h = info[ti, 2]
    if info[ti, 3] == 0:  # repeat
        x = x % w
        y = y % h
    else:  # clamp
        x = min(max(x, 0), w - 1)
        y = min(max(y, 0), h - 1)
    k = info[ti, 0] + y * w + x
    return tex[k, 0], tex[k, 1], tex[k, 2]


@jit
def sample_texture(S, ti, u, v):
    """Bilinear lookup at (u, v), v = 0 at the image's bottom row (OBJ/glTF flip handled by
    the loader); texel centres at half-integers."""
    info = S[L.S_TEX_INFO]
    w = info[ti, 1]
    h = info[ti, 2]
    x = u * w - 0.5
    y = (1.0 - v) * h - 0.5
    x0 = math.floor(x)
    y0 = math.floor(y)
    fx = x - x0
    fy = y - y0
    ix = int(x0)
    iy = int(y0)
    a = texel(S, ti, ix, iy)
    b = texel(S, ti, ix + 1, iy)
    c = texel(S, ti, ix, iy + 1)
    e = texel(S, ti, ix + 1, iy + 1)
    r = (a[0] * (1 - fx) + b[0] * fx) * (1 - fy) + (c[0] * (1 - fx) + e[0] * fx) * fy
    g = (a[1] * (1 - fx) + b[1] * fx) * (1 - fy) + (c[1] * (1 - fx) + e[1] * fx) * fy
    bl = (a[2] * (1 - fx) + b[2] * fx) * (1 - fy) + (c[2] * (1 - fx) + e[2] * fx) * fy
    return r, g, bl


@jit(inline="llvm")
def surface_color(S, mi, p, uv):
    """The material's colour C at world point p with texture coordinates uv."""
    M = S[L.S_MAT]
    pat = int(M[mi, L.MAT_PATTERN])
    if pat == L.PATTERN_CHECKER:
        if M[mi, L.MAT_PATTERN_XF] > 0.0:  # a pattern transform (POV-Ray's texture space)
            k = L.MAT_PXF
            p = (M[mi, k] * p[0] + M[mi, k + 1] * p[1] + M[mi, k + 2] * p[2] + M[mi, k + 3],
                 M[mi, k + 4] * p[0] + M[mi, k + 5] * p[1] + M[mi, k + 6] * p[2] + M[mi, k + 7],
                 M[mi, k + 8] * p[0] + M[mi, k + 9] * p[1] + M[mi, k + 10] * p[2]
                 + M[mi, k + 11])
        if checker_parity(p, M[mi, L.MAT_SCALE]) == 0:
            return M[mi, L.MAT_COLOR], M[mi, L.MAT_COLOR + 1], M[mi, L.MAT_COLOR + 2]
        return M[mi, L.MAT_COLOR2], M[mi, L.MAT_COLOR2 + 1], M[mi, L.MAT_COLOR2 + 2]
    if pat == L.PATTERN_TEXTURE and M[mi, L.MAT_TEXTURE] >= 0:
        r, g, b = sample_texture(S, int(M[mi, L.MAT_TEXTURE]), uv[0], uv[1])
        # the texture modulates the material colour (MTL Kd * map_Kd)
        return r * M[mi, L.MAT_COLOR], g * M[mi, L.MAT_COLOR + 1], b * M[mi, L.MAT_COLOR + 2]
    return M[mi, L.MAT_COLOR], M[mi, L.MAT_COLOR + 1], M[mi, L.MAT_COLOR + 2]
