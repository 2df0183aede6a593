"""Scan conversion with edge functions over each triangle's bounding box (Pineda 1988),
the top-left fill rule, and a z-buffer; parallel over screen tiles.

Edge function of the directed edge a -> b at point p, on snapped integer coordinates:

    E_ab(p) = (bx - ax)(py - ay) - (by - ay)(px - ax)       (exact in int64)

For a setup triangle (area A > 0) the point is inside when E_12, E_20, E_01 >= 0, and
(E_12, E_20, E_01) / A are its screen-space barycentrics (l0, l1, l2). A pixel centre exactly
on an edge belongs to the triangle only if the edge is a *top* edge (horizontal, dy = 0,
dx > 0) or a *left* edge (dy < 0) -- Direct3D's rule. The two triangles sharing an edge walk it
in opposite directions, so exactly one of them owns each such centre: a mesh that covers the
screen colours every pixel exactly once (watertight).

Depth: the key interpolated linearly in screen space (a plane per triangle, fitted in
setup) is 1/w for perspective views (the classic perspective-correct quantity) and -z_ndc
for orthographic ones; larger is nearer
("reversed" depth, Upchurch & Desbrun 2012; Reed 2015). It is stored as float32, whose
relative precision (6e-8) is the same at every distance, so the near plane can be tiny.
Ties keep the first triangle drawn (strict test, drawing order kept by binning).

Each tile is one prange task and writes only its own pixels: no races on the z-buffer.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from scanray._jit import jit
from scanray.raster.setup import SUB

#: boxes at least this many pixels wide solve each row's run instead of testing every pixel
#: (three integer divisions a row against a test a pixel)
SPAN_MIN = 8
#: runs at least this long are filled by fill_span, which vectorises (a floor's rows); the
#: short runs of small triangles stay in raster_tiles' own loop, which was slower when
#: they went there too
LONG_SPAN = 16


@jit
def _top_left(dx, dy):
    return dy < 0 or (dy == 0 and dx > 0)


@jit
def _run(g, s, lo, hi):
    """The steps k in [lo, hi] with g + s k >= 0 (int64, exact), as (lo', hi');
    empty when lo' > hi'."""
    if s > 0:
        lo = max(lo, -(g // s))  # k >= ceil(-g / s)
    elif s < 0:
        hi = min(hi, g // (-s))  # k <= floor(g / -s)
    elif g < 0:
        hi = lo - 1
    return lo, hi


@jit
def fill_span(zrow, trow, xa, xb, za, zr, t, ztest, depth_only):
    """Fill pixels xa .. xb of one row (zrow, trow: the row of the z-buffer and of the
    triangle ids) with triangle t's depth key za (x + 0.5) + zr where it passes the depth
    test (nearer; strict, so ties keep the first triangle drawn), or everywhere without
    one (``ztest`` False); the number of pixels written. The same test and values as a
    pixel at a time, as selects and unconditional stores of the selected values (a tile
    writes only its own pixels), over views that start at xa (indices the compiler sees
    are >= 0), so that the loops vectorise."""
    n = xb - xa + 1
    zs = zrow[xa:]
    x0 = xa + 0.5  # x + 0.5 = x0 + k exactly
    if not ztest:
        for k in range(n):
            zs[k] = np.float32(za * (x0 + k) + zr)
        if not depth_only:
            ts = trow[xa:]
            for k in range(n):
                ts[k] = t
        return n
    passed = 0
    if depth_only:
        for k in range(n):
            z = np.float32(za * (x0 + k) + zr)
            p = z > zs[k]
            zs[k] = z if p else zs[k]
            passed += 1 if p else 0
        return passed
    ts = trow[xa:]
    for k in range(n):
        z = np.float32(za * (x0 + k) + zr)
        p = z > zs[k]
        zs[k] = z if p else zs[k]
        ts[k] = t if p else ts[k]
        passed += 1 if p else 0
    return passed


@jit(inline="always")
def fill_triangle(X, Y, ZP, t, x0, x1, y0, y1, ztest, depth_only, zbuf, tri, value):
    """Scan-convert setup triangle ``t`` over the pixel box [x0, x1] x [y0, y1] (its own
    box clipped to the caller's tile or image, not empty), writing ``value`` into ``tri``
    where its depth passes. Returns (fragments inside, fragments that passed).

    The one scan converter: the tiled pass (:func:`raster_tiles`) and the radiosity
    hemicube (radiosity/hemicube.py) both draw every triangle through it."""
    half = SUB // 2
    n_in = 0
    n_pass = 0
    ax = X[t, 0]
    ay = Y[t, 0]
    bx = X[t, 1]
    by = Y[t, 1]
    cx = X[t, 2]
    cy = Y[t, 2]
    # edges opposite vertices 0, 1, 2 and their top-left thresholds
    d0x, d0y = cx - bx, cy - by
    d1x, d1y = ax - cx, ay - cy
    d2x, d2y = bx - ax, by - ay
    o0 = 0 if _top_left(d0x, d0y) else 1
    o1 = 0 if _top_left(d1x, d1y) else 1
    o2 = 0 if _top_left(d2x, d2y) else 1
    px = x0 * SUB + half
    py = y0 * SUB + half
    # G = E - threshold at the box's first pixel centre; inside iff all G >= 0
    g0r = d0x * (py - by) - d0y * (px - bx) - o0
    g1r = d1x * (py - cy) - d1y * (px - cx) - o1
    g2r = d2x * (py - ay) - d2y * (px - ax) - o2
    sx0 = -d0y * SUB
    sx1 = -d1y * SUB
    sx2 = -d2y * SUB
    sy0 = d0x * SUB
    sy1 = d1x * SUB
    sy2 = d2x * SUB
    za = ZP[t, 0]
    zb = ZP[t, 1]
    zc = ZP[t, 2]
    wide = x1 - x0 >= SPAN_MIN
    for y in range(y0, y1 + 1):
        zr = zb * (y + 0.5) + zc
        if wide:
            # the row's covered run, solved from the three edge functions at once
            # (exact integer bounds), then filled without per-pixel tests
            lo, hi = _run(g0r, sx0, 0, x1 - x0)
            lo, hi = _run(g1r, sx1, lo, hi)
            lo, hi = _run(g2r, sx2, lo, hi)
            xa = x0 + lo
            xb = x0 + hi
        else:
            g0 = g0r
            g1 = g1r
            g2 = g2r
            xa = x1 + 1
            xb = x1
            for x in range(x0, x1 + 1):
                if (g0 | g1 | g2) >= 0:
                    if xa > x1:
                        xa = x
                    xb = x
                g0 += sx0
                g1 += sx1
                g2 += sx2
        # a triangle meets a row in one run (it is convex): fill [xa, xb]
        n_in += max(xb - xa + 1, 0)
        if xb - xa >= LONG_SPAN - 1:
            n_pass += fill_span(zbuf[y], tri[0] if depth_only else tri[y], xa, xb, za, zr,
                                value, ztest, depth_only)
            xb = xa - 1
        for x in range(xa, xb + 1):
            z = np.float32(za * (x + 0.5) + zr)
            if (not ztest) or z > zbuf[y, x]:
                n_pass += 1
                zbuf[y, x] = z
                if not depth_only:
                    tri[y, x] = value
        g0r += sy0
        g1r += sy1
        g2r += sy2
    return n_in, n_pass


@jit(parallel=True)
def raster_tiles(X, Y, ZP, BB, tile_start, tile_tris, order, W, H, T, ztest, depth_only, zbuf,
                 tri, frag):
    """Draw the binned setup triangles.

    X, Y, ZP, BB : setup arrays (raster/setup.py)
    tile_start, tile_tris : from binning.bin_triangles
    order : (ntiles,) int64 the tiles in the order threads share them out
            (schedule.spread_order: each thread gets tiles from all over the image)
    ztest      : False draws in list order without a depth test (painter's algorithm)
    depth_only : write zbuf only (shadow maps); tri may then be a (1, 1) dummy
    zbuf : (H, W) float32 in/out, depth key: cleared to -inf by the caller (-inf where
           nothing was drawn)
    tri  : (H, W) int32 in/out, cleared to -1 by the caller: the setup triangle index, -1
           where nothing was drawn; a visibility buffer (Burns & Hunt 2013) -- shading
           recomputes the barycentrics from the triangle's planes, which is cheaper than
           storing them per pixel
    frag : (ntiles, 2) int64 out, fragments inside triangles, fragments that passed
    """
    ntx = (W + T - 1) // T
    ntiles = tile_start.shape[0] - 1
    for k in prange(ntiles):
        tile = order[k]
        tx0 = (tile % ntx) * T
        ty0 = (tile // ntx) * T
        tx1 = min(tx0 + T, W) - 1
        ty1 = min(ty0 + T, H) - 1
        n_in = 0
        n_pass = 0
        for j in range(tile_start[tile], tile_start[tile + 1]):
            t = tile_tris[j]
            x0 = max(BB[t, 0], tx0)
            x1 = min(BB[t, 1], tx1)
            y0 = max(BB[t, 2], ty0)
            y1 = min(BB[t, 3], ty1)
            if x0 > x1 or y0 > y1:
                continue
            a, b = fill_triangle(X, Y, ZP, t, x0, x1, y0, y1, ztest, depth_only, zbuf, tri, t)
            n_in += a
            n_pass += b
        frag[tile, 0] = n_in
        frag[tile, 1] = n_pass


@jit(parallel=True)
def fill_rows(a, value):
    """a[...] = value for an (H, W) array, rows shared out to the threads: clearing a buffer
    before scan conversion (one sweep of whole rows; a tile's rows are short strided runs,
    which cleared 8x slower, and numpy's fill runs on one thread)."""
    for y in prange(a.shape[0]):
        for x in range(a.shape[1]):
            a[y, x] = value
