"""Triangle setup: clip, divide by w, map to pixels, snap to the sub-pixel grid, cull, and
find each triangle's pixel bounding box. Parallel over soup triangles.

Output is one *setup triangle* per slot (struct of arrays, ``n = nt + 6 * n_clipped`` slots):
slot ``t`` holds soup triangle ``t`` (or the first piece of its clipped polygon), and a
clipped triangle owns 6 more slots ``extra[t] .. extra[t] + 5`` for its other fan pieces, so
every thread writes only its own slots.

    X, Y : (n, 3) int64    snapped image coordinates (units of 1/2^RASTER_SUBPIXEL_BITS px)
    K    : (n, 3) float64  depth key, larger = nearer: 1/w (perspective), -z_ndc (orthographic)
    SRC  : (n,) int64      soup triangle index
    BB   : (n, 4) int64    inclusive pixel box x0, x1, y0, y1; empty (x0 > x1) = not drawn
    ZP   : (n, 3) float64  plane a x + b y + c (x, y in pixels) of the depth key
    QP   : (n, 3, 3) float64  planes of the soup barycentrics times 1/w (view passes only):
           b_j = q_j / (q_0 + q_1 + q_2) with q_j = QP[t, j] . (x, y, 1) are the
           perspective-correct barycentrics of the pixel in its *soup* triangle, clipping and
           the winding swap folded in

Every drawn setup triangle is wound with area > 0 in image coordinates (front faces are
swapped), so the scan converter needs one orientation only.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from scanray._jit import jit
from scanray.raster.clip import MAX_CLIP_VERTS, clip_triangle
from scanray.raster.cull import is_back_face, signed_area
from scanray.raster.transform import CLIP, INSIDE
from scanray.tolerances import RASTER_SUBPIXEL_BITS

SUB = 1 << RASTER_SUBPIXEL_BITS
EXTRA_SLOTS = MAX_CLIP_VERTS - 3  # fan pieces beyond the first
OK = 0
CULLED = 1
DEGENERATE = 2  # zero area after snapping, or no pixel centre in its box
# columns of setup's per-triangle piece counts
PIECES_CULLED = 0
PIECES_DEGENERATE = 1
PIECES_EMITTED = 2


@jit
def _plane(fx0, fy0, fx1, fy1, fx2, fy2, ia, q0, q1, q2):
    """Coefficients (a, b, c) of the affine q(x, y) = a x + b y + c through the three
    image points (fx_k, fy_k) with values q_k; ``ia`` is 1 / their doubled signed area
    (one division for all of a triangle's planes)."""
    a = ((q1 - q0) * (fy2 - fy0) - (q2 - q0) * (fy1 - fy0)) * ia
    b = ((q2 - q0) * (fx1 - fx0) - (q1 - q0) * (fx2 - fx0)) * ia
    return a, b, q0 - a * fx0 - b * fy0


@jit
def emit(s, cv, cb, clipped, src, cullable, pix, persp, W, H, X, Y, K, SRC, BB, ZP, QP,
         attrs):
    """Set up slot ``s`` from clip-space vertices ``cv`` ((3, 4)) with barycentrics ``cb``
    ((3, 3), used if ``clipped``). Returns OK, CULLED or DEGENERATE.

    attrs : also fit QP (the view pass; a depth-only pass needs ZP alone).

    The depth key and the barycentric numerators are interpolated with planes fitted to the
    *unsnapped* image positions (ZP, QP: (a, b, c) of a x + b y + c, x, y in pixels):
    1/w is exactly affine there, while snapping by up to 1/512 px would tilt the plane of a
    near-clipped triangle (1/w ~ 1/near at one vertex) far more than float32 depth resolves.
    Coverage uses the snapped coordinates, which keep it exact and watertight.
    """
    BB[s, 0] = 1
    BB[s, 1] = 0
    fx0 = fy0 = fx1 = fy1 = fx2 = fy2 = 0.0
    iw0 = iw1 = iw2 = 1.0
    for k in range(3):
        iw = 1.0 / cv[k, 3]
        fx = pix[0, 0] * (cv[k, 0] * iw) + pix[0, 2]
        fy = pix[1, 1] * (cv[k, 1] * iw) + pix[1, 2]
        if k == 0:
            fx0, fy0, iw0 = fx, fy, iw
        elif k == 1:
            fx1, fy1, iw1 = fx, fy, iw
        else:
            fx2, fy2, iw2 = fx, fy, iw
        X[s, k] = np.int64(math.floor(fx * SUB + 0.5))
        Y[s, k] = np.int64(math.floor(fy * SUB + 0.5))
        K[s, k] = iw if persp else -cv[k, 2] * iw
    area = signed_area(X[s, 0], Y[s, 0], X[s, 1], Y[s, 1], X[s, 2], Y[s, 2])
    if area == 0:
        return DEGENERATE
    if is_back_face(area):
        if cullable:
            return CULLED
        fl = 0
    else:
        # front face: swap vertices 1 and 2 so that every triangle has area > 0
        fl = 1
        X[s, 1], X[s, 2] = X[s, 2], X[s, 1]
        Y[s, 1], Y[s, 2] = Y[s, 2], Y[s, 1]
        K[s, 1], K[s, 2] = K[s, 2], K[s, 1]
        iw1, iw2 = iw2, iw1
        fx1, fx2 = fx2, fx1
        fy1, fy2 = fy2, fy1
    SRC[s] = src
    farea = (fx1 - fx0) * (fy2 - fy0) - (fy1 - fy0) * (fx2 - fx0)
    if not farea > 0.0:
        # a sliver whose snapping flipped it: fit the planes to the snapped points
        fx0, fy0 = X[s, 0] / SUB, Y[s, 0] / SUB
        fx1, fy1 = X[s, 1] / SUB, Y[s, 1] / SUB
        fx2, fy2 = X[s, 2] / SUB, Y[s, 2] / SUB
    ia = 1.0 / ((fx1 - fx0) * (fy2 - fy0) - (fy1 - fy0) * (fx2 - fx0))
    a, b, c = _plane(fx0, fy0, fx1, fy1, fx2, fy2, ia, K[s, 0], K[s, 1], K[s, 2])
    ZP[s, 0], ZP[s, 1], ZP[s, 2] = a, b, c
    if attrs:
        # setup vertex k is input vertex r_k (1 and 2 swapped for a front face); its soup
        # barycentrics are row r_k of cb (clipped) or the unit vector e_{r_k}, and
        # q_j = sum_k l_k / w_k bary_kj is affine in screen space
        r1 = 2 if fl else 1
        r2 = 1 if fl else 2
        for j in range(3):
            if clipped:
                q0 = iw0 * cb[0, j]
                q1 = iw1 * cb[r1, j]
                q2 = iw2 * cb[r2, j]
            else:
                q0 = iw0 if j == 0 else 0.0
                q1 = iw1 if j == r1 else 0.0
                q2 = iw2 if j == r2 else 0.0
            a, b, c = _plane(fx0, fy0, fx1, fy1, fx2, fy2, ia, q0, q1, q2)
            QP[s, j, 0], QP[s, j, 1], QP[s, j, 2] = a, b, c
    # pixel i has its centre at i * SUB + SUB / 2: the box of centres inside the bounds
    half = SUB // 2
    xmin = min(X[s, 0], min(X[s, 1], X[s, 2]))
    xmax = max(X[s, 0], max(X[s, 1], X[s, 2]))
    ymin = min(Y[s, 0], min(Y[s, 1], Y[s, 2]))
    ymax = max(Y[s, 0], max(Y[s, 1], Y[s, 2]))
    x0 = max(-((half - xmin) // SUB), 0)
    x1 = min((xmax - half) // SUB, W - 1)
    y0 = max(-((half - ymin) // SUB), 0)
    y1 = min((ymax - half) // SUB, H - 1)
    if x0 > x1 or y0 > y1:
        return DEGENERATE
    BB[s, 0] = x0
    BB[s, 1] = x1
    BB[s, 2] = y0
    BB[s, 3] = y1
    return OK


@jit(inline="always")
def setup_triangle(Ct, c, t, slot, base, planes, cullable, pix, persp, W, H, X, Y, K, SRC,
                   BB, ZP, QP, attrs, vout, bout, va, ba, tv, tb):
    """Set up soup triangle ``t`` (clip coordinates ``Ct`` (3, 4), class ``c`` from
    transform.to_clip) into slot ``slot`` and, when it is clipped, its other fan pieces into
    slots ``base`` .. ``base + EXTRA_SLOTS - 1``. Returns the pieces (emitted, culled,
    degenerate); every slot it may use is left empty (BB x0 > x1) unless drawn.

    vout, bout, va, ba : (MAX_CLIP_VERTS, 4 | 3) clipping workspace (clip.clip_triangle);
    tv, tb : (3, 4), (3, 3) a fan piece's vertices and barycentrics

    The one triangle setup: the whole-soup pass (:func:`setup`) and the radiosity hemicube
    (radiosity/hemicube.py) both set up every triangle through it."""
    BB[slot, 0] = 1
    BB[slot, 1] = 0
    n_emit = 0
    n_cull = 0
    n_degen = 0
    if c == INSIDE:
        res = emit(slot, Ct, tb, False, t, cullable, pix, persp, W, H,
                   X, Y, K, SRC, BB, ZP, QP, attrs)
        n_emit = 1
        if res == CULLED:
            n_cull = 1
        elif res == DEGENERATE:
            n_degen = 1
    elif c == CLIP:
        for k in range(EXTRA_SLOTS):
            BB[base + k, 0] = 1
            BB[base + k, 1] = 0
        n = clip_triangle(planes, Ct, vout, bout, va, ba)
        for k in range(n - 2):
            # fan (0, k + 1, k + 2) of the convex clipped polygon
            for r in range(4):
                tv[0, r] = vout[0, r]
                tv[1, r] = vout[k + 1, r]
                tv[2, r] = vout[k + 2, r]
            for r in range(3):
                tb[0, r] = bout[0, r]
                tb[1, r] = bout[k + 1, r]
                tb[2, r] = bout[k + 2, r]
            s = slot if k == 0 else base + k - 1
            res = emit(s, tv, tb, True, t, cullable, pix, persp, W, H,
                       X, Y, K, SRC, BB, ZP, QP, attrs)
            n_emit += 1
            if res == CULLED:
                n_cull += 1
            elif res == DEGENERATE:
                n_degen += 1
    return n_emit, n_cull, n_degen


@jit(parallel=True)
def setup(C, cls, extra, planes, cullm, cull_on, pix, persp, W, H,
          X, Y, K, SRC, BB, ZP, QP, attrs, pieces, clip_v, clip_b):
    """Set up every soup triangle (see the module docstring for the outputs).

    C     : (nt, 3, 4) float64 clip coordinates;  cls : (nt,) int8 from transform.to_clip
    extra : (nt,) int64 first extra slot of each clipped triangle
    cullm : (nt,) int8 1 where back faces may be culled;  cull_on : bool
    pix   : (3, 3) float64 pixel_from_ndc;  persp : bool (perspective or orthographic)
    attrs : bool, fit QP too (QP may be a (1, 3, 3) dummy when False)
    pieces : (nt, 3) int64 out: pieces culled, degenerate, emitted (columns PIECES_*)
    clip_v : (max(n_clipped, 1), 3, MAX_CLIP_VERTS, 4) float64, clip_b :
    (max(n_clipped, 1), 3, MAX_CLIP_VERTS, 3) float64: clipping workspace, one block per
    clipped triangle (kernels do not allocate)
    """
    nt = C.shape[0]
    for tp in prange(C.shape[0]):
        t = np.int64(tp)  # prange's index may be unsigned: keep slot arithmetic in int64
        c = cls[t]
        base = extra[t]
        rank = (base - nt) // EXTRA_SLOTS if c == CLIP else 0
        n_emit, n_cull, n_degen = setup_triangle(
            C[t], c, t, t, base, planes, cull_on and cullm[t] != 0, pix, persp, W, H,
            X, Y, K, SRC, BB, ZP, QP, attrs, clip_v[rank, 0], clip_b[rank, 0],
            clip_v[rank, 1], clip_b[rank, 1], clip_v[rank, 2, :3], clip_b[rank, 2, :3])
        pieces[t, PIECES_CULLED] = n_cull
        pieces[t, PIECES_DEGENERATE] = n_degen
        pieces[t, PIECES_EMITTED] = n_emit
