"""Deferred shading of the visibility buffer with Whitted's local model (shading/whitted.py),
the same terms the ray tracer uses:

    I = ka C Ia + sum over lights  vis * (kd C (L.N) Il + ks (R.V)^n Il)

No reflection or refraction rays (kr, kt are ignored: this is the local model only).
The scan converter leaves, per pixel, the nearest triangle (a "visibility buffer", Burns &
Hunt 2013); shading runs once per pixel, after visibility is known, so overdraw costs no
lighting. The perspective-correct barycentrics b_k = (l_k / w_k) / sum_j (l_j / w_j) come
from the triangle's planes (:func:`pixel_geometry`), the visible point lies on the pixel's
primary ray (camera.primary_ray) at the view depth they give, and the normal and uv are
interpolated from the triangle's vertices. Runs of pixels showing one triangle take
:func:`shade_run`, the same arithmetic staged so that it vectorises.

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
from scanray._stack import stack_f64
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
from scanray.raster.shadowmap import SI_FACE, SI_KIND, directional_texel, pcf_lanes, visibility
from scanray.scene import layout as L
from scanray.shading.lights import light_at, light_color
from scanray.shading.pattern import surface_color
from scanray.shading.whitted import finish_terms, light_terms, opacity

PHONG = 0
GOURAUD = 1
#: rows a shading task takes at a time (neighbouring rows share their triangles' data)
ROW_BLOCK = 4
#: runs of at least this many pixels showing one triangle are shaded by shade_run (below,
#: the staging costs more than it saves)
RUN_MIN = 8
#: the longest run shade_run takes at once (its lanes on the stack: NLANES x 8 x CHUNK B)
CHUNK = 128


class ShadeSoup(NamedTuple):
    """The triangle soup as shading reads it (raster/tessellate.py's TriSoup)."""

    P: np.ndarray  # (nt, 9) float64 world vertices
    N: np.ndarray  # (nt, 9) float64 vertex shading normals
    UV: np.ndarray  # (nt, 6) float64 vertex uv
    PID: np.ndarray  # (nt,) int64 scene primitive of each triangle
    NG: np.ndarray  # (nt, 3) float64 unit geometric normals (soup_normals)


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
    mats: np.ndarray  # (nf, 4, 4) float64 clip_from_world of each face
    info: np.ndarray  # (nl, SI_N) float64 one row a light, columns SI_*
    KB: np.ndarray  # (nt, nl) float64 directional bias as key offsets (directional_bias)
    bias: float  # shadow_bias, texels
    slope: float  # shadow_slope_bias, texels
    r: int  # PCF radius, pcf // 2


class ShadeSettings(NamedTuple):
    """How to shade: the model, the work order and the run threshold."""

    mode: int  # PHONG | GOURAUD
    G: np.ndarray  # vertex_terms output ((1, 1, 1, 1) dummy for Phong)
    blocks: np.ndarray  # (nb,) int64 blocks of ROW_BLOCK rows in the threads' order
    run_min: int  # runs of at least this many pixels go to shade_run (RUN_MIN)


class ShadeTargets(NamedTuple):
    """The images shading writes (float32); without ``aov`` only ``img`` is written and
    the others may be (1, 1[, 1]) dummies."""

    img: np.ndarray  # (H, W, 3) linear RGB
    depth: np.ndarray  # (H, W) Euclidean distance from the eye, inf where empty
    normal: np.ndarray  # (H, W, 3) unit shading normal facing the eye, 0 where empty
    ids: np.ndarray  # (H, W) object id, -1 where empty
    vis: np.ndarray  # (H, W, nl) shadow-map visibility of each light
    aov: bool


class PixelRow(NamedTuple):
    """One image row of primary rays: D(x) = d0 + x dr from the eye (camera.primary_ray)."""

    y: int
    fy: float  # y + 0.5, the pixel centres' row
    d0: tuple  # (3,) D at x = 0
    dr: tuple  # (3,) D's step a pixel
    eye: tuple  # (3,)


class RunTriangle(NamedTuple):
    """The triangle a run of pixels shows, loaded once (see :func:`pixel_geometry`)."""

    qp: tuple  # (9,) its barycentric planes QP[t], flattened
    nn: tuple  # (9,) its vertex normals N[s]
    g: tuple  # (3,) its geometric normal NG[s]
    s: int  # soup triangle
    mi: int  # material row
    oid: int  # scene object (the id AOV)


@jit(inline="always")
def light_radiance(light, p):
    """(unit vector to the light, its colour Il at p, falloff included): shading/lights.py."""
    lv, _, atten = light_at(light, p)
    return lv, light_color(light, atten)


@jit(inline="always")
def light_and_shadow(maps, mats, info, li, light, p, ng, bias, slope, r, kbd):
    """(unit vector to light li, its colour, its shadow-map visibility) at point p with
    geometric normal ng (facing the viewer); the shadow arguments are a ShadowLookup's
    fields (loose: :func:`shade` calls this inside its prange, see there). A light behind
    the geometric surface is unlit without a lookup, as the ray tracer skips its shadow
    ray."""
    lv, il = light_radiance(light, p)
    f = 0.0
    if ng[0] * lv[0] + ng[1] * lv[1] + ng[2] * lv[2] > 0.0:
        f = 1.0 if light[L.LIGHT_SHADOWLESS] > 0.0 else \
            visibility(maps, mats, info, li, light, p, ng, bias, slope, r, kbd)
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
    e1x = P[s, 3] - P[s, 0]
    e1y = P[s, 4] - P[s, 1]
    e1z = P[s, 5] - P[s, 2]
    e2x = P[s, 6] - P[s, 0]
    e2y = P[s, 7] - P[s, 1]
    e2z = P[s, 8] - P[s, 2]
    return _unit(e1y * e2z - e1z * e2y, e1z * e2x - e1x * e2z, e1x * e2y - e1y * e2x)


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


# lanes of shade_run's buffer: one float64 array of NLANES * CHUNK, lane j at j * CHUNK, so
# that the compiler sees the lanes cannot overlap
(_PX, _PY, _PZ, _VX, _VY, _VZ, _NX, _NY, _NZ, _GX, _GY, _GZ, _AR, _AG, _AB, _U, _V, _KT, _F,
 _DE, _LIT) = [j * CHUNK for j in range(21)]
NLANES = 21
LANES = NLANES * CHUNK  # a literal for stack_f64


@jit(inline="always")
def _put3(B, o, k, a):
    """Lanes o, o + CHUNK, o + 2 CHUNK of shade_run's buffer at point k = the 3-vector a."""
    B[o + k] = a[0]
    B[o + CHUNK + k] = a[1]
    B[o + 2 * CHUNK + k] = a[2]


@jit(inline="always")
def _add3(B, o, k, a):
    B[o + k] += a[0]
    B[o + CHUNK + k] += a[1]
    B[o + 2 * CHUNK + k] += a[2]


@jit(inline="always")
def _get3(B, o, k):
    return B[o + k], B[o + CHUNK + k], B[o + 2 * CHUNK + k]


@jit
def shade_run(x0, x1, row, tri, lm, sh, out):
    """Phong-shade pixels x0 .. x1 - 1 (at most CHUNK) of the PixelRow ``row``, which all
    show the RunTriangle ``tri`` (a plain material); lm a LocalModel, sh a ShadowLookup,
    out the ShadeTargets.

    The same arithmetic as the per-pixel path of :func:`shade`, reordered so that most of
    it vectorises: the triangle's data are the same for every pixel, so each stage is a
    loop over the run without gathers -- the geometry, each directional light's texel
    coordinates, its Whitted terms -- and only the shadow-map taps (gathers) and point
    lights stay one pixel at a time."""
    m = x1 - x0
    y = row.y
    d0 = row.d0
    dr = row.dr
    s = tri.s
    mi = tri.mi
    M = lm.M
    lights = lm.lights
    ambient = lm.ambient
    nl = lights.shape[0]
    B = stack_f64(LANES)
    c = (M[mi, L.MAT_COLOR], M[mi, L.MAT_COLOR + 1], M[mi, L.MAT_COLOR + 2])
    ka = M[mi, L.MAT_KA]
    kd = M[mi, L.MAT_KD]
    ks = M[mi, L.MAT_KS]
    shin = M[mi, L.MAT_SHININESS]
    amb = (ka * c[0] * ambient[0], ka * c[1] * ambient[1], ka * c[2] * ambient[2])
    # stage 1: the visible point, view vector and normals of every pixel
    for k in range(m):
        fx = x0 + k + 0.5
        w, b0, b1, b2, p, dl, v, n, ng = pixel_geometry(
            tri.qp, tri.nn, tri.g, fx, row.fy,
            (d0[0] + fx * dr[0], d0[1] + fx * dr[1], d0[2] + fx * dr[2]), row.eye)
        _put3(B, _PX, k, p)
        _put3(B, _VX, k, v)
        _put3(B, _NX, k, n)
        _put3(B, _GX, k, ng)
        B[_DE + k] = w * dl
        _put3(B, _AR, k, amb)
    # stage 2: each light's terms, added lane by lane
    for li in range(nl):
        light = lights[li]
        ksl = ks if light[L.LIGHT_NO_HIGHLIGHTS] == 0.0 else 0.0  # a fill light: no highlight
        if int(light[L.LIGHT_KIND]) != L.LIGHT_DIRECTIONAL:
            # a point light: its direction and the cube lookup change along the run
            for k in range(m):
                lv, il, f = light_and_shadow(sh.maps, sh.mats, sh.info, li, light,
                                             _get3(B, _PX, k), _get3(B, _GX, k), sh.bias,
                                             sh.slope, sh.r, sh.KB[s, li])
                if out.aov:
                    out.vis[y, x0 + k, li] = f
                if f <= 0.0:
                    continue
                dif, spe = light_terms(_get3(B, _NX, k), _get3(B, _VX, k), lv, c, kd, ksl,
                                       shin, (f * il[0], f * il[1], f * il[2]))
                _add3(B, _AR, k, (dif[0] + spe[0], dif[1] + spe[1], dif[2] + spe[2]))
            continue
        lv, il = light_radiance(light, row.eye)  # the same everywhere
        for k in range(m):
            facing = B[_GX + k] * lv[0] + B[_GY + k] * lv[1] + B[_GZ + k] * lv[2] > 0.0
            B[_F + k] = 1.0 if facing else 0.0
        if int(sh.info[li, SI_KIND]) == L.LIGHT_DIRECTIONAL:
            irow = sh.info[li]
            kbd = sh.KB[s, li]
            for k in range(m):
                u, vv, key = directional_texel(irow, _get3(B, _PX, k))
                B[_U + k] = u
                B[_V + k] = vv
                B[_KT + k] = key + kbd
            pcf_lanes(sh.maps[int(sh.info[li, SI_FACE])], B, _U, _V, _KT, _F, _LIT, m, sh.r)
        if out.aov:
            for k in range(m):
                out.vis[y, x0 + k, li] = B[_F + k]
        # a zero visibility adds exactly 0: the same sums as skipping the light
        if ksl > 0.0:
            for k in range(m):
                f = B[_F + k]
                dif, spe = light_terms(_get3(B, _NX, k), _get3(B, _VX, k), lv, c, kd, ksl, shin,
                                       (f * il[0], f * il[1], f * il[2]))
                _add3(B, _AR, k, (dif[0] + spe[0], dif[1] + spe[1], dif[2] + spe[2]))
        else:
            for k in range(m):  # ks = 0 as a constant: no pow, and the loop vectorises
                f = B[_F + k]
                dif, _ = light_terms(_get3(B, _NX, k), _get3(B, _VX, k), lv, c, kd, 0.0, shin,
                                     (f * il[0], f * il[1], f * il[2]))
                _add3(B, _AR, k, dif)
    # stage 3: the lanes to the images
    img = out.img
    for k in range(m):
        img[y, x0 + k, 0] = B[_AR + k]
        img[y, x0 + k, 1] = B[_AG + k]
        img[y, x0 + k, 2] = B[_AB + k]
    if out.aov:
        for k in range(m):
            out.depth[y, x0 + k] = B[_DE + k]
            out.normal[y, x0 + k, 0] = B[_NX + k]
            out.normal[y, x0 + k, 1] = B[_NY + k]
            out.normal[y, x0 + k, 2] = B[_NZ + k]
            out.ids[y, x0 + k] = tri.oid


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


@jit(parallel=True)
def shade(S, cam, soup, view, lm, sh, how, out):
    """Shade every pixel of the visibility buffer.

    S : the scene tuple;  cam : packed camera (camera.pack_camera);  soup : ShadeSoup;
    view : ShadeView (raster/draw.py's pass);  lm : LocalModel;  sh : ShadowLookup;
    how : ShadeSettings -- its blocks are the ROW_BLOCK-row blocks in the order the
    threads share them out (schedule.spread_order: each thread gets rows from all over the
    image); runs of at least how.run_min pixels of one triangle go to :func:`shade_run`
    (a huge value shades every pixel alone, the same image);  out : ShadeTargets, where
    vis is each light's shadow-map visibility (1 lit .. 0 shadowed; 0 where the light
    faces away).

    Per pixel, the soup barycentrics' numerators q_j come from the triangle's planes, and
    their sum is the interpolated 1/w: one division gives both the perspective-correct
    barycentrics and the view depth w, and the visible point is eye + w D on the pixel's
    ray D = forward + sx right + sy up (D . forward = 1). Divisions and square roots are
    most of a pixel's arithmetic, so the loop keeps them to one each for the depth, the
    view vector and the normal.

    A plain material's colour is read from the table here; only patterned ones go through
    ``surface_color``, a call that passes the scene tuple (~65 ns each when not inlined,
    see _jit.py) -- the same colour either way.

    The bundles' fields are read into locals here, before the parallel loop: Numba 0.68
    loses writes through a named tuple's array field inside a ``prange`` body (measured:
    the image stayed unwritten); calls that pass a bundle on whole (shade_run) are fine.
    """
    # the bundles' fields, outside the prange (see above)
    P, N, UV, PID, NG = soup
    tri, QP, SRC = view
    lights, M, ambient, background = lm
    maps, mats, info, KB, bias, slope, r = sh
    mode, G, blocks, run_min = how
    img, depth, normal, ids, vis, aov = out
    H, W = tri.shape
    nl = lights.shape[0]
    PM = S[L.S_PRIM_MAT]
    PO = S[L.S_PRIM_OBJ]
    ex, ey, ez = cam[CAM_EYE], cam[CAM_EYE + 1], cam[CAM_EYE + 2]
    tv = cam[CAM_TAN]
    th = tv * cam[CAM_ASPECT]
    # camera.primary_ray's sx = kx (x + 0.5) - th and sy = tv - ky (y + 0.5)
    kx = 2.0 * th / cam[CAM_WIDTH]
    ky = 2.0 * tv / cam[CAM_HEIGHT]
    rx, ry, rz = kx * cam[CAM_RIGHT], kx * cam[CAM_RIGHT + 1], kx * cam[CAM_RIGHT + 2]
    br = np.float32(background[0])
    bg = np.float32(background[1])
    bb = np.float32(background[2])
    for kb in prange(blocks.shape[0]):
        y0 = blocks[kb] * ROW_BLOCK
        for y in range(y0, min(y0 + ROW_BLOCK, H)):
            fy = y + 0.5
            sy = tv - ky * fy
            # D at x = 0 (sx = -th), then + fx (rx, ry, rz)
            d0x = cam[CAM_FORWARD] + sy * cam[CAM_UP] - th * cam[CAM_RIGHT]
            d0y = cam[CAM_FORWARD + 1] + sy * cam[CAM_UP + 1] - th * cam[CAM_RIGHT + 1]
            d0z = cam[CAM_FORWARD + 2] + sy * cam[CAM_UP + 2] - th * cam[CAM_RIGHT + 2]
            x = 0
            while x < W:
                t = tri[y, x]
                if t < 0:  # no triangle: the background, and the AOVs' empty values
                    img[y, x, 0] = br
                    img[y, x, 1] = bg
                    img[y, x, 2] = bb
                    if aov:
                        normal[y, x, 0] = 0.0
                        normal[y, x, 1] = 0.0
                        normal[y, x, 2] = 0.0
                        depth[y, x] = np.inf
                        ids[y, x] = -1.0
                        for li in range(nl):
                            vis[y, x, li] = 0.0
                    x += 1
                    continue
                # the run of pixels showing the same triangle (at most a lane buffer long)
                x2 = x + 1
                lim = min(W, x + CHUNK)
                while x2 < lim and tri[y, x2] == t:
                    x2 += 1
                s = SRC[t]
                pid = PID[s]
                mi = PM[pid]
                pat = int(M[mi, L.MAT_PATTERN])
                plain = not (pat == L.PATTERN_CHECKER or (pat == L.PATTERN_TEXTURE
                                                          and M[mi, L.MAT_TEXTURE] >= 0))
                # POV-Ray's finish terms are shaded a pixel at a time (finish_terms)
                classic = M[mi, L.MAT_EXT] == 0.0
                # what every pixel of the triangle needs, loaded once
                qp = (QP[t, 0, 0], QP[t, 0, 1], QP[t, 0, 2], QP[t, 1, 0], QP[t, 1, 1],
                      QP[t, 1, 2], QP[t, 2, 0], QP[t, 2, 1], QP[t, 2, 2])
                nn = (N[s, 0], N[s, 1], N[s, 2], N[s, 3], N[s, 4], N[s, 5], N[s, 6], N[s, 7],
                      N[s, 8])
                g = (NG[s, 0], NG[s, 1], NG[s, 2])
                if mode == PHONG and plain and classic and x2 - x >= run_min:
                    shade_run(x, x2, PixelRow(y, fy, (d0x, d0y, d0z), (rx, ry, rz),
                                              (ex, ey, ez)),
                              RunTriangle(qp, nn, g, s, mi, PO[pid]), lm, sh, out)
                    x = x2
                    continue
                # the run pixel by pixel: any material, Phong or Gouraud
                for xp in range(x, x2):
                    fx = xp + 0.5
                    w, b0, b1, b2, p, dl, v, n, ng = pixel_geometry(
                        qp, nn, g, fx, fy, (d0x + fx * rx, d0y + fx * ry, d0z + fx * rz),
                        (ex, ey, ez))
                    # ambient (Phong: of the surface colour here; Gouraud: interpolated)
                    c = (0.0, 0.0, 0.0)
                    if mode == PHONG:
                        if plain:
                            c = (M[mi, L.MAT_COLOR], M[mi, L.MAT_COLOR + 1],
                                 M[mi, L.MAT_COLOR + 2])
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
                        lv, il, f = light_and_shadow(maps, mats, info, li, light, p, ng, bias,
                                                     slope, r, KB[s, li])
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
                            cr += f * (b0 * G[s, 0, j, 0] + b1 * G[s, 1, j, 0]
                                       + b2 * G[s, 2, j, 0])
                            cg += f * (b0 * G[s, 0, j, 1] + b1 * G[s, 1, j, 1]
                                       + b2 * G[s, 2, j, 1])
                            cb += f * (b0 * G[s, 0, j, 2] + b1 * G[s, 1, j, 2]
                                       + b2 * G[s, 2, j, 2])
                    # the pixel and its AOVs
                    img[y, xp, 0] = cr
                    img[y, xp, 1] = cg
                    img[y, xp, 2] = cb
                    if aov:
                        depth[y, xp] = w * dl
                        normal[y, xp, 0] = n[0]
                        normal[y, xp, 1] = n[1]
                        normal[y, xp, 2] = n[2]
                        ids[y, xp] = PO[pid]
                x = x2


def eye_of(cam: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(cam[CAM_EYE:CAM_EYE + 3])
