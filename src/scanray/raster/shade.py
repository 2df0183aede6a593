"""Deferred shading of the visibility buffer with Whitted's local model (shading/whitted.py),
the same terms the ray tracer uses:

    I = ka C Ia + sum over lights  vis * (kd C (L.N) Il + ks (R.V)^n Il)

No reflection or refraction rays (kr, kt are ignored: this is the local model only).
The scan converter leaves, per pixel, the nearest triangle (a "visibility buffer", Burns &
Hunt 2013); shading runs once per pixel, after visibility is known, so overdraw costs no
lighting. The perspective-correct barycentrics b_k = (l_k / w_k) / sum_j (l_j / w_j) come
from the triangle's planes (:func:`pixel_geometry`), the visible point lies on the pixel's
primary ray (camera.primary_ray) at the view depth they give, and the normal and uv are
interpolated from the triangle's vertices.

Phong with Whitted's classic terms (every material without POV-Ray's finish) is shaded in
lanes (:func:`shade_lanes`): up to CHUNK pixels of a row, whichever triangles they show,
are set out one quantity a lane -- the point, the normals, the colour, each light's
direction, cube face, texel and threshold -- and every stage is a loop over the lanes
without branches, which the compiler turns into SIMD; only table lookups (shadow-map
texels, a cube face's matrix when the lanes see several faces) and the highlight's ``pow``
stay one lane at a time. The rest -- Gouraud, POV-Ray's finish terms -- is shaded a pixel
at a time by the same arithmetic written once per pixel (the reference the lanes are
tested against, bit for bit).

Phong (default): normal interpolated and lit per pixel. Gouraud: the lighting of each light
is computed at the vertices (vertex_terms) and interpolated; the shadow test stays per pixel
and scales each light's interpolated term.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import prange

from scanray._jit import jit
from scanray._native_call import NoAliasCompiler, call_at
from scanray._stack import stack_f64, stack_i64
from scanray.camera import (
    CAM_ASPECT,
    CAM_EYE,
    CAM_FORWARD,
    CAM_HEIGHT,
    CAM_RIGHT,
    CAM_TAN,
    CAM_UP,
    CAM_WIDTH,
)
from scanray.geometry.triangle import corner_edges_and_normal
from scanray.raster.shadowmap import (
    BOUNDS_SHIFT,
    SI_FACE,
    SI_KIND,
    _lit_fraction,
    _tap,
    bias_texels,
    cube_face,
    directional_texel,
    pcf_lanes,
    visibility,
)
from scanray.scene import layout as L
from scanray.shading.lights import light_at, light_color, spot_factor
from scanray.shading.pattern import surface_color
from scanray.shading.whitted import finish_terms, opacity
from scanray.tolerances import CHECKER_BIAS

PHONG = 0
GOURAUD = 1
#: rows a shading task takes at a time (neighbouring rows share their triangles' data and
#: shadow-map texels: 16 shaded the bunny's frame 5 % faster than 4, one thread; 68 tasks at
#: 1080p still give two threads an even share in golden-ratio order)
ROW_BLOCK = 16
#: runs of at least this many pixels showing one triangle are shaded in lanes (all of
#: them; tests set it huge to compare the lanes with the per-pixel path)
RUN_MIN = 1
#: pixels shaded in lanes at once (the lanes on the stack: NLANES x 8 x CHUNK B)
CHUNK = 128
#: runs shorter than this are set out in lanes by one loop (lanes_run)
SHORT_RUN = 4


class ShadeSoup(NamedTuple):
    """The triangle soup as shading reads it (raster/tessellate.py's TriSoup)."""

    P: np.ndarray  # (nt, 9) float64 world vertices
    N: np.ndarray  # (nt, 9) float64 vertex shading normals
    UV: np.ndarray  # (nt, 6) float64 vertex uv
    PID: np.ndarray  # (nt,) int64 scene primitive of each triangle
    NG: np.ndarray  # (nt, 3) float64 unit geometric normals (soup_normals)
    MI: np.ndarray  # (nt,) int64 material row of each triangle (S_PRIM_MAT[PID])
    OID: np.ndarray  # (nt,) int64 scene object of each triangle (S_PRIM_OBJ[PID])


class ShadeView(NamedTuple):
    """The view pass's visibility buffer (raster/draw.py's Pass)."""

    tri: np.ndarray  # (H, W) int32 visible set-up triangle, -1 where empty
    QP: np.ndarray  # (n, 3, 3) float64 barycentric planes of each set-up triangle
    SRC: np.ndarray  # (n,) int64 soup triangle of each set-up triangle


class LocalModel(NamedTuple):
    """What Whitted's local model needs besides the surface point."""

    lights: np.ndarray  # (nl, LIGHT_N) float64 S[S_LIGHTS]
    M: np.ndarray  # (nm, MAT_N) float64 S[S_MAT]
    ambient: np.ndarray  # (3,) float64 Ia
    background: np.ndarray  # (3,) float64 colour where no triangle is visible


class ShadowLookup(NamedTuple):
    """The shadow maps and their bias, as the shading kernels read them (raster/shadowmap.py)."""

    maps: np.ndarray  # (nf, n, n) float32 every light's map faces
    bounds: np.ndarray  # (nf, nb, nb, 2) float32 their PCF bounds (shadowmap.pcf_bounds)
    mats: np.ndarray  # (nf, 4, 4) float64 clip_from_world of each face
    info: np.ndarray  # (nl, SI_N) float64 one row a light, columns SI_*
    KB: np.ndarray  # (nt, nl) float64 directional bias as key offsets (directional_bias)
    bias: float  # shadow_bias, texels
    slope: float  # shadow_slope_bias, texels
    r: int  # PCF radius, pcf // 2


class ShadeSettings(NamedTuple):
    """How to shade: the model, the work order and the lanes' threshold."""

    mode: int  # PHONG | GOURAUD
    G: np.ndarray  # vertex_terms output ((1, 1, 1, 1) dummy for Phong)
    blocks: np.ndarray  # (nb,) int64 blocks of ROW_BLOCK rows in the threads' order
    run_min: int  # runs of at least this many pixels are shaded in lanes (RUN_MIN)


class ShadeTargets(NamedTuple):
    """The images shading writes (float32); without ``aov`` only ``img`` is written and
    the others may be (1, 1[, 1]) dummies."""

    img: np.ndarray  # (H, W, 3) linear RGB
    depth: np.ndarray  # (H, W) Euclidean distance from the eye, inf where empty
    normal: np.ndarray  # (H, W, 3) unit shading normal facing the eye, 0 where empty
    ids: np.ndarray  # (H, W) object id, -1 where empty
    vis: np.ndarray  # (H, W, nl) shadow-map visibility of each light
    covered: np.ndarray  # (H,) int64 out: pixels of each row showing a triangle
    aov: bool


class PixelRow(NamedTuple):
    """One image row of primary rays: D(x) = d0 + x dr from the eye (camera.primary_ray)."""

    y: int
    fy: float  # y + 0.5, the pixel centres' row
    d0: tuple  # (3,) D at x = 0
    dr: tuple  # (3,) D's step a pixel
    eye: tuple  # (3,)


@jit(inline="always")
def light_radiance(light, p):
    """(unit vector to the light, its colour Il at p, falloff included): shading/lights.py."""
    lv, _, atten = light_at(light, p)
    return lv, light_color(light, atten)


@jit(inline="always")
def light_and_shadow(sh, li, light, p, ng, kbd):
    """(unit vector to light li, its colour, its shadow-map visibility) at point p with
    geometric normal ng (facing the viewer); sh the ShadowLookup. A light behind the
    geometric surface is unlit without a lookup, as the ray tracer skips its shadow ray."""
    lv, il = light_radiance(light, p)
    f = 0.0
    if ng[0] * lv[0] + ng[1] * lv[1] + ng[2] * lv[2] > 0.0:
        f = 1.0 if light[L.LIGHT_SHADOWLESS] > 0.0 else \
            visibility(sh.maps, sh.bounds, sh.mats, sh.info, li, light, p, ng, sh.bias,
                       sh.slope, sh.r, kbd)
    return lv, il, f


@jit
def _unit(x, y, z):
    ln = math.sqrt(x * x + y * y + z * z)
    if ln == 0.0:
        return 0.0, 0.0, 0.0
    k = 1.0 / ln  # one division, not three
    return x * k, y * k, z * k


@jit
def geometric_normal(P, s):
    """Unit (v1 - v0) x (v2 - v0) of soup triangle s."""
    _, _, n = corner_edges_and_normal((P[s, 0], P[s, 1], P[s, 2]), (P[s, 3], P[s, 4], P[s, 5]),
                                      (P[s, 6], P[s, 7], P[s, 8]))
    return _unit(n[0], n[1], n[2])


@jit(inline="always")
def pixel_geometry(qp, nn, g, fx, fy, d, e):
    """The visible point at pixel centre (fx, fy) of a triangle -- qp its barycentric
    planes (QP[t] flattened), nn its vertex normals (N[s]), g its geometric normal -- on the
    pixel's ray d = D (not unit: D . forward = 1) from the eye e.

    Returns (w, b0, b1, b2, p, dl, v, n, ng): the view depth w, the perspective-correct soup
    barycentrics, the point, |D|, the unit vector to the eye, and the unit shading and
    geometric normals, both turned to face the viewer (two-sided shading; an interpolated
    normal that still faces away falls back to the geometric one, as in the ray tracer).
    The barycentrics' numerators q_j come from the triangle's planes and sum to the
    interpolated 1/w: one division gives the barycentrics and the depth."""
    q0 = qp[0] * fx + qp[1] * fy + qp[2]
    q1 = qp[3] * fx + qp[4] * fy + qp[5]
    q2 = qp[6] * fx + qp[7] * fy + qp[8]
    w = 1.0 / (q0 + q1 + q2)
    b0 = q0 * w
    b1 = q1 * w
    b2 = q2 * w
    p = (e[0] + w * d[0], e[1] + w * d[1], e[2] + w * d[2])
    dl = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    idl = 1.0 / dl
    v = (-d[0] * idl, -d[1] * idl, -d[2] * idl)
    n = _unit(b0 * nn[0] + b1 * nn[3] + b2 * nn[6],
              b0 * nn[1] + b1 * nn[4] + b2 * nn[7],
              b0 * nn[2] + b1 * nn[5] + b2 * nn[8])
    ng = g
    if ng[0] * v[0] + ng[1] * v[1] + ng[2] * v[2] < 0.0:
        ng = (-ng[0], -ng[1], -ng[2])
        n = (-n[0], -n[1], -n[2])
    if n[0] * v[0] + n[1] * v[1] + n[2] * v[2] < 0.0:
        n = ng
    return w, b0, b1, b2, p, dl, v, n, ng


# lanes of shade_lanes' buffer: one float64 array of NLANES * CHUNK, lane j at j * CHUNK, so
# that the compiler sees the lanes cannot overlap
(_PX, _PY, _PZ, _VX, _VY, _VZ, _NX, _NY, _NZ, _GX, _GY, _GZ, _AR, _AG, _AB, _CR, _CG, _CB,
 _LX, _LY, _LZ, _DE, _AT, _DI, _F, _U, _V, _W, _KT, _NDL, _SP, _KA, _KD, _KS, _SH, _TU,
 _TV) = [j * CHUNK for j in range(37)]
NLANES = 37
LANES = NLANES * CHUNK  # a literal for stack_f64
# integer lanes: pixel column, soup triangle, object, cube face, PCF bounds pair (-1: none)
_X, _S, _OID, _FACE, _BI = [j * CHUNK for j in range(5)]
ILANES = 5 * CHUNK


@jit(inline="always")
def _put3(B, o, k, a):
    """Lanes o, o + CHUNK, o + 2 CHUNK of the lanes buffer at point k = the 3-vector a."""
    B[o + k] = a[0]
    B[o + CHUNK + k] = a[1]
    B[o + 2 * CHUNK + k] = a[2]


@jit(inline="always")
def _get3(B, o, k):
    return B[o + k], B[o + CHUNK + k], B[o + 2 * CHUNK + k]


@jit(inline="always")
def pow2_inverse(s):
    """1 / s where s is a power of two, else 0: then x / s == x * (1 / s) exactly (both are
    the correctly rounded x 2^-k), and a multiplication is a third of a division's cost."""
    mant, _ = math.frexp(s)
    return 1.0 / s if mant == 0.5 else 0.0


@jit(inline="always")
def lanes_run(B0, I0, k0, x, x2, row, qp, nn, g, s, mi, oid, S, UV):
    """Lanes k0 .. k0 + x2 - x - 1 of the buffers B0, I0 := pixels x .. x2 - 1 of the
    PixelRow ``row``, which show soup triangle s (planes qp, vertex normals nn, geometric
    normal g, vertex uv UV[s]; material row mi, object oid): the visible point, view
    vector, normals and depth (:func:`pixel_geometry`), the surface colour and the
    material's terms."""
    # lane k of the run at index k of a view: an index the compiler sees is >= 0, so the
    # loops vectorise (k0 + k takes a negative-index check that stops them)
    B = B0[k0:]
    I = I0[k0:]
    m = x2 - x
    M = S[L.S_MAT]
    d0 = row.d0
    dr = row.dr
    pat = int(M[mi, L.MAT_PATTERN])
    ka = M[mi, L.MAT_KA]
    kd = M[mi, L.MAT_KD]
    ks = M[mi, L.MAT_KS]
    shin = M[mi, L.MAT_SHININESS]
    if m < SHORT_RUN and not (pat == L.PATTERN_CHECKER or pat == L.PATTERN_TEXTURE):
        # a short run of a plain material (the bunny's triangles cover ~2 pixels of a row):
        # one loop for everything, where the stages' loops below would each be too short
        # to vectorise and pay their set-up (measured: 74 -> 70 ns a bunny pixel)
        c = (M[mi, L.MAT_COLOR], M[mi, L.MAT_COLOR + 1], M[mi, L.MAT_COLOR + 2])
        for k in range(m):
            fx = x + k + 0.5
            w, b0, b1, b2, p, dl, v, n, ng = pixel_geometry(
                qp, nn, g, fx, row.fy,
                (d0[0] + fx * dr[0], d0[1] + fx * dr[1], d0[2] + fx * dr[2]), row.eye)
            _put3(B, _PX, k, p)
            _put3(B, _VX, k, v)
            _put3(B, _NX, k, n)
            _put3(B, _GX, k, ng)
            B[_DE + k] = w * dl
            _put3(B, _CR, k, c)
            B[_KA + k] = ka
            B[_KD + k] = kd
            B[_KS + k] = ks
            B[_SH + k] = shin
            I[_X + k] = x + k
            I[_S + k] = s
            I[_OID + k] = oid
        return
    for k in range(m):
        fx = x + k + 0.5
        w, b0, b1, b2, p, dl, v, n, ng = pixel_geometry(
            qp, nn, g, fx, row.fy,
            (d0[0] + fx * dr[0], d0[1] + fx * dr[1], d0[2] + fx * dr[2]), row.eye)
        _put3(B, _PX, k, p)
        _put3(B, _VX, k, v)
        _put3(B, _NX, k, n)
        _put3(B, _GX, k, ng)
        B[_DE + k] = w * dl
    textured = pat == L.PATTERN_TEXTURE and M[mi, L.MAT_TEXTURE] >= 0
    if pat == L.PATTERN_CHECKER and M[mi, L.MAT_PATTERN_XF] == 0.0:
        # shading/pattern.checker_parity, p / scale as p * (1 / scale) where that is exact
        sc = M[mi, L.MAT_SCALE]
        inv = pow2_inverse(sc)
        c1 = (M[mi, L.MAT_COLOR], M[mi, L.MAT_COLOR + 1], M[mi, L.MAT_COLOR + 2])
        c2 = (M[mi, L.MAT_COLOR2], M[mi, L.MAT_COLOR2 + 1], M[mi, L.MAT_COLOR2 + 2])
        for k in range(m):
            if inv > 0.0:
                q = (math.floor(B[_PX + k] * inv + CHECKER_BIAS)
                     + math.floor(B[_PY + k] * inv + CHECKER_BIAS)
                     + math.floor(B[_PZ + k] * inv + CHECKER_BIAS))
            else:
                q = (math.floor(B[_PX + k] / sc + CHECKER_BIAS)
                     + math.floor(B[_PY + k] / sc + CHECKER_BIAS)
                     + math.floor(B[_PZ + k] / sc + CHECKER_BIAS))
            odd = (int(q) & 1) == 1
            B[_CR + k] = c2[0] if odd else c1[0]
            B[_CG + k] = c2[1] if odd else c1[1]
            B[_CB + k] = c2[2] if odd else c1[2]
    elif pat == L.PATTERN_CHECKER or textured:
        # a pattern transform or a texture: surface_color a lane at a time
        if textured:
            for k in range(m):
                fx = x + k + 0.5
                _, b0, b1, b2, _, _, _, _, _ = pixel_geometry(
                    qp, nn, g, fx, row.fy,
                    (d0[0] + fx * dr[0], d0[1] + fx * dr[1], d0[2] + fx * dr[2]), row.eye)
                B[_TU + k] = b0 * UV[s, 0] + b1 * UV[s, 2] + b2 * UV[s, 4]
                B[_TV + k] = b0 * UV[s, 1] + b1 * UV[s, 3] + b2 * UV[s, 5]
        for k in range(m):
            _put3(B, _CR, k, surface_color(S, mi, _get3(B, _PX, k), (B[_TU + k], B[_TV + k])))
    else:
        c = (M[mi, L.MAT_COLOR], M[mi, L.MAT_COLOR + 1], M[mi, L.MAT_COLOR + 2])
        for k in range(m):
            _put3(B, _CR, k, c)
    for k in range(m):
        B[_KA + k] = ka
        B[_KD + k] = kd
        B[_KS + k] = ks
        B[_SH + k] = shin
        I[_X + k] = x + k
        I[_S + k] = s
        I[_OID + k] = oid


@jit(inline="always")
def point_lanes(m, B, I, li, light, sh):
    """Lanes _F of point light ``li``'s visibility (in: 1 where the surface faces the light,
    else 0; out: the PCF fraction, :func:`shadowmap.visibility_point`'s arithmetic), from
    the points and the distances _DI to the light; sh the ShadowLookup."""
    lpx = light[L.LIGHT_POS]
    lpy = light[L.LIGHT_POS + 1]
    lpz = light[L.LIGHT_POS + 2]
    first = int(sh.info[li, SI_FACE])
    maps = sh.maps
    N = maps.shape[1]
    r = sh.r
    # the face and the key threshold (d = |p - light| is light_at's distance: the same
    # squares, so the same square root); shadowmap.point_threshold, whose 2 dmaj / N is a
    # multiplication by 1 / N where that is exact
    invn = pow2_inverse(float(N))
    for k in range(m):
        dx = B[_PX + k] - lpx
        dy = B[_PY + k] - lpy
        dz = B[_PZ + k] - lpz
        f, dmaj = cube_face(dx, dy, dz)
        I[_FACE + k] = first + f
        idist = 1.0 / B[_DI + k]
        kb = bias_texels(_get3(B, _GX, k), -dx * idist, -dy * idist, -dz * idist, sh.bias,
                         sh.slope, r)
        e = dmaj - (2.0 * dmaj * invn if invn > 0.0 else 2.0 * dmaj / N) * kb
        B[_KT + k] = 1.0 / e if e > 0.0 else np.inf
    # clip coordinates on the face: one matrix for every lane when they share a face (a
    # floor seen from above), else each lane's own (a gather, one lane at a time)
    f0 = I[_FACE]
    same = True
    for k in range(m):
        same &= I[_FACE + k] == f0
    mats = sh.mats
    if same:
        c = mats[f0]
        for k in range(m):
            px, py, pz = _get3(B, _PX, k)
            B[_U + k] = c[0, 0] * px + c[0, 1] * py + c[0, 2] * pz + c[0, 3]
            B[_V + k] = c[1, 0] * px + c[1, 1] * py + c[1, 2] * pz + c[1, 3]
            B[_W + k] = c[3, 0] * px + c[3, 1] * py + c[3, 2] * pz + c[3, 3]
    else:
        for k in range(m):
            c = mats[I[_FACE + k]]
            px, py, pz = _get3(B, _PX, k)
            B[_U + k] = c[0, 0] * px + c[0, 1] * py + c[0, 2] * pz + c[0, 3]
            B[_V + k] = c[1, 0] * px + c[1, 1] * py + c[1, 2] * pz + c[1, 3]
            B[_W + k] = c[3, 0] * px + c[3, 1] * py + c[3, 2] * pz + c[3, 3]
    # texel coordinates (shadowmap.face_texel) and the PCF bounds pair each lane reads
    nb = sh.bounds.shape[1]
    for k in range(m):
        iw = 1.0 / B[_W + k]
        u = (B[_U + k] * iw + 1.0) * 0.5 * N
        v = (1.0 - B[_V + k] * iw) * 0.5 * N
        B[_U + k] = u
        B[_V + k] = v
        inside = (u >= 0.0) & (u < N) & (v >= 0.0) & (v < N)
        iu = int(u) if inside else 0
        iv = int(v) if inside else 0
        bi = ((I[_FACE + k] * nb + (iv >> BOUNDS_SHIFT)) * nb + (iu >> BOUNDS_SHIFT)) * 2
        I[_BI + k] = bi if inside else -1
    # shadowmap.pcf: the bounds settle most lanes (-1 marks those left for the taps); a
    # point outside the map stays lit, one facing away unlit
    flat = sh.bounds.reshape(sh.bounds.size)
    left = 0
    for k in range(m):
        bi = I[_BI + k]
        if B[_F + k] > 0.0 and bi >= 0:
            f = -1.0
            if r > 0:
                kt = B[_KT + k]
                f = 1.0 if flat[bi + 1] <= kt else (0.0 if flat[bi] > kt else -1.0)
            B[_F + k] = f
            left += 1 if f < 0.0 else 0
    if left > 0:
        for k in range(m):
            if B[_F + k] < 0.0:
                mf = maps[I[_FACE + k]]
                u = B[_U + k]
                v = B[_V + k]
                kt = B[_KT + k]
                iu = int(u)
                iv = int(v)
                lit = 0
                for ty in range(iv - r, iv + r + 1):
                    for tx in range(iu - r, iu + r + 1):
                        lit += _tap(mf, tx, ty, kt)
                B[_F + k] = _lit_fraction(u, v, lit, r, N)


@jit(inline="always")
def shade_lanes(m, y, B, I, lm, sh, out, eye):
    """Phong-shade the m pixels of image row y set out in the lanes B, I by
    :func:`lanes_run` (classic materials: Whitted's terms, shading/whitted.light_terms) and
    write them and their AOVs; lm a LocalModel, sh a ShadowLookup, out the ShadeTargets.

    The arithmetic is the per-pixel path's (:func:`shade_row`), operation for operation, so
    the images are the same bit for bit; it is ordered as stages over the lanes -- each
    light's direction and falloff (shading/lights.light_at), its shadow lookup, N.L and the
    highlight's base, the ``pow`` only where a highlight shows, then the sums -- with
    selects for light_at's and light_terms' branches. A light whose visibility is 0 adds
    nothing, as the per-pixel path skips it."""
    lights = lm.lights
    ambient = lm.ambient
    for k in range(m):
        _put3(B, _AR, k, (B[_KA + k] * B[_CR + k] * ambient[0],
                          B[_KA + k] * B[_CG + k] * ambient[1],
                          B[_KA + k] * B[_CB + k] * ambient[2]))
    for li in range(lights.shape[0]):
        light = lights[li]
        highlights = light[L.LIGHT_NO_HIGHLIGHTS] == 0.0
        shadowed = light[L.LIGHT_SHADOWLESS] == 0.0
        if int(light[L.LIGHT_KIND]) == L.LIGHT_POINT:
            lpx = light[L.LIGHT_POS]
            lpy = light[L.LIGHT_POS + 1]
            lpz = light[L.LIGHT_POS + 2]
            square = light[L.LIGHT_FALLOFF] > 0.0
            for k in range(m):
                lx = lpx - B[_PX + k]
                ly = lpy - B[_PY + k]
                lz = lpz - B[_PZ + k]
                dist = math.sqrt(lx * lx + ly * ly + lz * lz)
                at = 1.0 / (dist * dist) if square else 1.0
                z = dist == 0.0  # at the light: no direction, no light (light_at)
                lv = (0.0 if z else lx / dist, 0.0 if z else ly / dist,
                      0.0 if z else lz / dist)
                _put3(B, _LX, k, lv)
                B[_AT + k] = 0.0 if z else at
                B[_DI + k] = dist
                facing = B[_GX + k] * lv[0] + B[_GY + k] * lv[1] + B[_GZ + k] * lv[2] > 0.0
                B[_F + k] = 1.0 if facing else 0.0
            if not square and light[L.LIGHT_FADE_DIST] > 0.0:  # POV-Ray's fade: a pow
                for k in range(m):
                    if B[_DI + k] != 0.0:
                        B[_AT + k] = 2.0 / (1.0 + (B[_DI + k] / light[L.LIGHT_FADE_DIST])
                                            ** light[L.LIGHT_FADE_POW])
            if light[L.LIGHT_LOBE] > 0.0 or light[L.LIGHT_SPOT] > 0.0:
                # an emitter's cosine lobe or a spot's cone (light_at's arithmetic)
                for k in range(m):
                    if B[_DI + k] != 0.0:
                        cos = -((lpx - B[_PX + k]) * light[L.LIGHT_DIR]
                                + (lpy - B[_PY + k]) * light[L.LIGHT_DIR + 1]
                                + (lpz - B[_PZ + k]) * light[L.LIGHT_DIR + 2]) / B[_DI + k]
                        if light[L.LIGHT_LOBE] > 0.0:
                            B[_AT + k] *= max(cos, 0.0)
                        else:
                            B[_AT + k] *= spot_factor(light, cos)
            if shadowed and int(sh.info[li, SI_KIND]) == L.LIGHT_POINT:
                point_lanes(m, B, I, li, light, sh)
        else:
            lv, _, atten = light_at(light, eye)  # the same everywhere
            for k in range(m):
                _put3(B, _LX, k, lv)
                B[_AT + k] = atten
                facing = B[_GX + k] * lv[0] + B[_GY + k] * lv[1] + B[_GZ + k] * lv[2] > 0.0
                B[_F + k] = 1.0 if facing else 0.0
            if shadowed and int(sh.info[li, SI_KIND]) == L.LIGHT_DIRECTIONAL:
                irow = sh.info[li]
                for k in range(m):
                    u, v, key = directional_texel(irow, _get3(B, _PX, k))
                    B[_U + k] = u
                    B[_V + k] = v
                    B[_KT + k] = key
                KB = sh.KB
                for k in range(m):
                    B[_KT + k] += KB[I[_S + k], li]
                pcf_lanes(sh.maps[int(sh.info[li, SI_FACE])], B, _U, _V, _KT, _F, _DI, m,
                          sh.r)
        if out.aov:
            for k in range(m):
                out.vis[y, I[_X + k], li] = B[_F + k]
        # light_terms: N.L and R.V, then ks (R.V)^n where a highlight shows
        highlit = 0
        for k in range(m):
            n = _get3(B, _NX, k)
            lv = _get3(B, _LX, k)
            ndl = n[0] * lv[0] + n[1] * lv[1] + n[2] * lv[2]
            B[_NDL + k] = ndl
            rdv = ((2.0 * ndl * n[0] - lv[0]) * B[_VX + k]
                   + (2.0 * ndl * n[1] - lv[1]) * B[_VY + k]
                   + (2.0 * ndl * n[2] - lv[2]) * B[_VZ + k])
            spec = highlights & (B[_KS + k] > 0.0) & (ndl > 0.0) & (rdv > 0.0) & \
                (B[_F + k] > 0.0)
            B[_SP + k] = rdv if spec else -1.0
            highlit += 1 if spec else 0
        if highlit > 0:
            for k in range(m):
                if B[_SP + k] > 0.0:
                    B[_SP + k] = B[_KS + k] * B[_SP + k] ** B[_SH + k]
        for k in range(m):
            f = B[_F + k]
            ndl = B[_NDL + k]
            il = light_color(light, B[_AT + k])
            il = (f * il[0], f * il[1], f * il[2])
            kdl = B[_KD + k] * ndl
            sp = B[_SP + k]
            hs = sp >= 0.0
            # diffuse + specular (0.0 without a highlight), added where lit and facing
            cr = kdl * B[_CR + k] * il[0] + (sp * il[0] if hs else 0.0)
            cg = kdl * B[_CG + k] * il[1] + (sp * il[1] if hs else 0.0)
            cb = kdl * B[_CB + k] * il[2] + (sp * il[2] if hs else 0.0)
            add = (f > 0.0) & (ndl > 0.0)
            B[_AR + k] += cr if add else 0.0
            B[_AG + k] += cg if add else 0.0
            B[_AB + k] += cb if add else 0.0
    img = out.img
    for k in range(m):
        x = I[_X + k]
        img[y, x, 0] = B[_AR + k]
        img[y, x, 1] = B[_AG + k]
        img[y, x, 2] = B[_AB + k]
    if out.aov:
        for k in range(m):
            x = I[_X + k]
            out.depth[y, x] = B[_DE + k]
            out.normal[y, x, 0] = B[_NX + k]
            out.normal[y, x, 1] = B[_NY + k]
            out.normal[y, x, 2] = B[_NZ + k]
            out.ids[y, x] = I[_OID + k]


@jit(parallel=True)
def vertex_terms(S, P, N, UV, PID, eye, ambient, G):
    """Gouraud: per soup vertex, G[s, k, 0] = ambient, G[s, k, 1 + l] = light l's diffuse +
    specular term (unshadowed). G : (nt, 3, 1 + nl, 3) float32 out."""
    lights = S[L.S_LIGHTS]
    M = S[L.S_MAT]
    for s in prange(P.shape[0]):
        mi = S[L.S_PRIM_MAT][PID[s]]
        gn = geometric_normal(P, s)
        for k in range(3):
            p = (P[s, 3 * k], P[s, 3 * k + 1], P[s, 3 * k + 2])
            v = _unit(eye[0] - p[0], eye[1] - p[1], eye[2] - p[2])
            n = (N[s, 3 * k], N[s, 3 * k + 1], N[s, 3 * k + 2])
            if gn[0] * v[0] + gn[1] * v[1] + gn[2] * v[2] < 0.0:
                n = (-n[0], -n[1], -n[2])
            c = surface_color(S, mi, p, (UV[s, 2 * k], UV[s, 2 * k + 1]))
            ka = M[mi, L.MAT_KA]
            if M[mi, L.MAT_EXT] > 0.0:
                ka *= opacity(M, mi)
            for q in range(3):
                G[s, k, 0, q] = ka * c[q] * ambient[q]
            for li in range(lights.shape[0]):
                lv, il = light_radiance(lights[li], p)
                dif, spe = finish_terms(n, v, lv, c, M, mi, il)
                if lights[li, L.LIGHT_NO_HIGHLIGHTS] > 0.0:
                    spe = (0.0, 0.0, 0.0)
                for q in range(3):
                    G[s, k, 1 + li, q] = dif[q] + spe[q]


@jit(parallel=True)
def soup_normals(P, NG):
    """NG : (nt, 3) float64 out, the unit geometric normal of every soup triangle (once per
    scene: the soup does not change between frames)."""
    for s in prange(P.shape[0]):
        g = geometric_normal(P, s)
        NG[s, 0] = g[0]
        NG[s, 1] = g[1]
        NG[s, 2] = g[2]


@jit(inline="always")
def shade_row(y, S, cam, soup, view, lm, sh, how, out):
    """Shade image row y of the visibility buffer (see :func:`shade` for the arguments).

    A row walks its runs of pixels showing one triangle: Phong runs of classic materials
    (at least ``how.run_min`` long) are set out in lanes and shaded CHUNK pixels at a time
    (:func:`shade_lanes`, called from one place: inlined twice, it was compiled twice,
    ~17 s of a first raster render); the others, a pixel at a time here.

    A plain material's colour is read from the table here; only patterned ones go through
    ``surface_color``, a call that passes the scene tuple (~65 ns each when not inlined,
    see _jit.py) -- the same colour either way."""
    _, N, UV, _, NG, MI, OID = soup
    tri, QP, SRC = view
    lights, M, ambient, background = lm
    mode, G, _, run_min = how
    img, depth, normal, ids, vis, covered, aov = out
    W = tri.shape[1]
    nl = lights.shape[0]
    eye = (cam[CAM_EYE], cam[CAM_EYE + 1], cam[CAM_EYE + 2])
    tv = cam[CAM_TAN]
    th = tv * cam[CAM_ASPECT]
    # camera.primary_ray's sx = kx (x + 0.5) - th and sy = tv - ky (y + 0.5)
    kx = 2.0 * th / cam[CAM_WIDTH]
    ky = 2.0 * tv / cam[CAM_HEIGHT]
    fy = y + 0.5
    sy = tv - ky * fy
    # D at x = 0 (sx = -th), then + fx dr
    dr = (kx * cam[CAM_RIGHT], kx * cam[CAM_RIGHT + 1], kx * cam[CAM_RIGHT + 2])
    d0 = (cam[CAM_FORWARD] + sy * cam[CAM_UP] - th * cam[CAM_RIGHT],
          cam[CAM_FORWARD + 1] + sy * cam[CAM_UP + 1] - th * cam[CAM_RIGHT + 1],
          cam[CAM_FORWARD + 2] + sy * cam[CAM_UP + 2] - th * cam[CAM_RIGHT + 2])
    row = PixelRow(y, fy, d0, dr, eye)
    br = np.float32(background[0])
    bg = np.float32(background[1])
    bb = np.float32(background[2])
    B = stack_f64(LANES)
    I = stack_i64(ILANES)
    m = 0  # lanes filled
    x = 0
    nbg = 0
    while True:
        # the lanes are shaded when full, and at the row's end
        if m == CHUNK or (x >= W and m > 0):
            shade_lanes(m, y, B, I, lm, sh, out, eye)
            m = 0
        if x >= W:
            break
        t = tri[y, x]
        if t < 0:  # no triangle: the background, and the AOVs' empty values
            x2 = x + 1
            while x2 < W and tri[y, x2] < 0:
                x2 += 1
            nbg += x2 - x
            for xp in range(x, x2):
                img[y, xp, 0] = br
                img[y, xp, 1] = bg
                img[y, xp, 2] = bb
            if aov:
                for xp in range(x, x2):
                    normal[y, xp, 0] = 0.0
                    normal[y, xp, 1] = 0.0
                    normal[y, xp, 2] = 0.0
                    depth[y, xp] = np.inf
                    ids[y, xp] = -1.0
                    for li in range(nl):
                        vis[y, xp, li] = 0.0
            x = x2
            continue
        # the run of pixels showing the same triangle (at most the lanes left)
        x2 = x + 1
        lim = min(W, x + CHUNK - m)
        while x2 < lim and tri[y, x2] == t:
            x2 += 1
        s = SRC[t]
        mi = MI[s]
        # POV-Ray's finish terms are shaded a pixel at a time (finish_terms)
        classic = M[mi, L.MAT_EXT] == 0.0
        # what every pixel of the triangle needs, loaded once
        qp = (QP[t, 0, 0], QP[t, 0, 1], QP[t, 0, 2], QP[t, 1, 0], QP[t, 1, 1], QP[t, 1, 2],
              QP[t, 2, 0], QP[t, 2, 1], QP[t, 2, 2])
        nn = (N[s, 0], N[s, 1], N[s, 2], N[s, 3], N[s, 4], N[s, 5], N[s, 6], N[s, 7], N[s, 8])
        g = (NG[s, 0], NG[s, 1], NG[s, 2])
        if mode == PHONG and classic and x2 - x >= run_min:
            lanes_run(B, I, m, x, x2, row, qp, nn, g, s, mi, OID[s], S, UV)
            m += x2 - x
            x = x2
            continue
        pat = int(M[mi, L.MAT_PATTERN])
        plain = not (pat == L.PATTERN_CHECKER or (pat == L.PATTERN_TEXTURE
                                                  and M[mi, L.MAT_TEXTURE] >= 0))
        # the run pixel by pixel: any material, Phong or Gouraud
        for xp in range(x, x2):
            fx = xp + 0.5
            w, b0, b1, b2, p, dl, v, n, ng = pixel_geometry(
                qp, nn, g, fx, fy, (d0[0] + fx * dr[0], d0[1] + fx * dr[1], d0[2] + fx * dr[2]),
                eye)
            # ambient (Phong: of the surface colour here; Gouraud: interpolated)
            c = (0.0, 0.0, 0.0)
            if mode == PHONG:
                if plain:
                    c = (M[mi, L.MAT_COLOR], M[mi, L.MAT_COLOR + 1], M[mi, L.MAT_COLOR + 2])
                else:
                    uv = (b0 * UV[s, 0] + b1 * UV[s, 2] + b2 * UV[s, 4],
                          b0 * UV[s, 1] + b1 * UV[s, 3] + b2 * UV[s, 5])
                    c = surface_color(S, mi, p, uv)
                ka = M[mi, L.MAT_KA]
                if not classic:
                    ka *= opacity(M, mi)
                cr = ka * c[0] * ambient[0]
                cg = ka * c[1] * ambient[1]
                cb = ka * c[2] * ambient[2]
            else:
                cr = b0 * G[s, 0, 0, 0] + b1 * G[s, 1, 0, 0] + b2 * G[s, 2, 0, 0]
                cg = b0 * G[s, 0, 0, 1] + b1 * G[s, 1, 0, 1] + b2 * G[s, 2, 0, 1]
                cb = b0 * G[s, 0, 0, 2] + b1 * G[s, 1, 0, 2] + b2 * G[s, 2, 0, 2]
            # each light, scaled by its shadow-map visibility
            for li in range(nl):
                light = lights[li]
                lv, il, f = light_and_shadow(sh, li, light, p, ng, sh.KB[s, li])
                if aov:
                    vis[y, xp, li] = f
                if f <= 0.0:
                    continue
                if mode == PHONG:
                    dif, spe = finish_terms(n, v, lv, c, M, mi,
                                            (f * il[0], f * il[1], f * il[2]))
                    if light[L.LIGHT_NO_HIGHLIGHTS] > 0.0:
                        spe = (0.0, 0.0, 0.0)
                    cr += dif[0] + spe[0]
                    cg += dif[1] + spe[1]
                    cb += dif[2] + spe[2]
                else:
                    j = 1 + li
                    cr += f * (b0 * G[s, 0, j, 0] + b1 * G[s, 1, j, 0] + b2 * G[s, 2, j, 0])
                    cg += f * (b0 * G[s, 0, j, 1] + b1 * G[s, 1, j, 1] + b2 * G[s, 2, j, 1])
                    cb += f * (b0 * G[s, 0, j, 2] + b1 * G[s, 1, j, 2] + b2 * G[s, 2, j, 2])
            # the pixel and its AOVs
            img[y, xp, 0] = cr
            img[y, xp, 1] = cg
            img[y, xp, 2] = cb
            if aov:
                depth[y, xp] = w * dl
                normal[y, xp, 0] = n[0]
                normal[y, xp, 1] = n[1]
                normal[y, xp, 2] = n[2]
                ids[y, xp] = OID[s]
        x = x2
    covered[y] = W - nbg


@jit(pipeline_class=NoAliasCompiler)
def shade_block(S, cam, soup, view, lm, sh, how, out, kb):
    """Shade the rows of block ``how.blocks[kb]`` (:func:`shade`'s loop body, called by
    address; its array arguments ``noalias``, as Numba compiles a ``prange`` body whose
    arrays it found not to alias: a block writes only its own rows)."""
    y0 = how.blocks[kb] * ROW_BLOCK
    for y in range(y0, min(y0 + ROW_BLOCK, view.tri.shape[0])):
        shade_row(y, S, cam, soup, view, lm, sh, how, out)


@jit(parallel=True)
def shade(body, S, cam, soup, view, lm, sh, how, out):
    """Shade every pixel of the visibility buffer: ``body`` is the
    :func:`scanray._native_call.address` of :func:`shade_block` for these arguments.

    S : the scene tuple;  cam : packed camera (camera.pack_camera);  soup : ShadeSoup;
    view : ShadeView (raster/draw.py's pass);  lm : LocalModel;  sh : ShadowLookup;
    how : ShadeSettings -- its blocks are the ROW_BLOCK-row blocks in the order the
    threads share them out (schedule.spread_order: each thread gets rows from all over the
    image); runs of at least how.run_min pixels of one triangle are shaded in lanes
    (a huge value shades every pixel alone, the same image);  out : ShadeTargets, where
    vis is each light's shadow-map visibility (1 lit .. 0 shadowed; 0 where the light
    faces away).

    Per pixel, the soup barycentrics' numerators q_j come from the triangle's planes, and
    their sum is the interpolated 1/w: one division gives both the perspective-correct
    barycentrics and the view depth w, and the visible point is eye + w D on the pixel's
    ray D = forward + sx right + sy up (D . forward = 1). Divisions and square roots are
    most of a pixel's arithmetic, so the loop keeps them to one each for the depth, the
    view vector and the normal.

    The loop body is called by address, as the ray tracer's tile loop is
    (raytrace/kernel.render_tiles): Numba makes four code libraries of a ``prange`` loop,
    and each optimised and generated the whole inlined shading again (~13 s of a first
    raster render's compile); they now hold a call. The bundles go on whole to the body:
    Numba 0.68 loses writes through a named tuple's array field inside a ``prange`` body
    (measured: the image stayed unwritten), and a call that passes the bundle is fine.
    """
    for kb in prange(how.blocks.shape[0]):
        call_at(body, (S, cam, soup, view, lm, sh, how, out), kb)
