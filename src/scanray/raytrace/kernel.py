"""The tiled render kernel: prange over tiles (:func:`render_tiles`), each tile rendered by
a tile loop (:func:`render_tile`, :func:`render_tile_adaptive`) that writes only its own
pixels and its own counter row."""


import numpy as np
from numba import prange

from scanray import stats
from scanray._jit import jit
from scanray._native_call import NoAliasCompiler, call_at
from scanray._stack import stack_f64, stack_i64
from scanray.accel.packet_simd import BUFFER, LANES
from scanray.camera import primary_ray
from scanray.raytrace.integrator import STACK_PER_DEPTH, UNKNOWN, trace, trace_call
from scanray.raytrace.packets import BLOCK, THREE_ROWS, block_packets
from scanray.raytrace.record import REC_N
from scanray.raytrace.samples import stratified_offset
from scanray.raytrace.settings import (
    SET_AA_LEVELS,
    SET_AA_THRESHOLD,
    SET_JITTER,
    SET_MAX_DEPTH,
    SET_SAMPLE_BEGIN,
    SET_SAMPLE_END,
    SET_SEED,
    SET_SPP,
)
from scanray.scene.layout import S_PRIM_OBJ

# AOV channels (written when the aov array has rows)
AOV_DEPTH = 0  # distance from the eye to the primary hit, inf on a miss
AOV_NORMAL = 1  # 1..3, shading normal facing the camera
AOV_ALBEDO = 4  # 4..6, surface colour C
AOV_ID = 7  # object index, -1 on a miss
AOV_TESTS = 8  # intersection tests spent on this pixel (all its rays)
AOV_NODES = 9  # accelerator nodes / cells visited for this pixel
AOV_TREE_DEPTH = 10  # deepest ray-tree level of this pixel
AOV_PRIM = 11  # primitive id, -1 on a miss
AOV_N = 12

#: Adaptive supersampling: most region entries pending at once (4 per level, 3 levels
#: deep plus headroom).
ADAPTIVE_STACK = 64


@jit(inline="always")
def _trace_at(A, S, cam, st, x, y, stk_f, stk_i, rec, cnt):
    """The camera ray through image point (x, y), traced by a call (:func:`trace_call`)."""
    o, d = primary_ray(cam, x, y)
    cnt[stats.SAMPLES] += 1
    return trace_call(A, S, st, o, d, stk_f, stk_i, rec, cnt)


@jit
def _differs(a, b, c, e, thr):
    for k in range(3):
        lo = min(min(a[k], b[k]), min(c[k], e[k]))
        hi = max(max(a[k], b[k]), max(c[k], e[k]))
        if hi - lo > thr:
            return True
    return False


@jit
def _adaptive_pixel(A, S, cam, st, px, py, c00, c10, c01, c11, stk_f, stk_i, rec, cnt,
                    reg_f, reg_i):
    """Whitted's adaptive supersampling of one pixel whose corner colours are known.

    A region whose four corners differ by more than the threshold (any channel) is split
    into four, tracing the five new points (edge midpoints and centre); the others are the
    average of their corners. reg_f / reg_i: scratch region stack.
    """
    thr = st[SET_AA_THRESHOLD]
    levels = int(st[SET_AA_LEVELS])
    r = 0.0
    g = 0.0
    b = 0.0
    n = 0
    # region: x0, y0, size, corner colours (12 floats); level
    reg_f[0, 0] = px
    reg_f[0, 1] = py
    reg_f[0, 2] = 1.0
    for k in range(3):
        reg_f[0, 3 + k] = c00[k]
        reg_f[0, 6 + k] = c10[k]
        reg_f[0, 9 + k] = c01[k]
        reg_f[0, 12 + k] = c11[k]
    reg_i[0] = 0
    n = 1
    while n > 0:
        n -= 1
        x0 = reg_f[n, 0]
        y0 = reg_f[n, 1]
        s = reg_f[n, 2]
        a = (reg_f[n, 3], reg_f[n, 4], reg_f[n, 5])
        bb = (reg_f[n, 6], reg_f[n, 7], reg_f[n, 8])
        c = (reg_f[n, 9], reg_f[n, 10], reg_f[n, 11])
        e = (reg_f[n, 12], reg_f[n, 13], reg_f[n, 14])
        lvl = reg_i[n]
        if lvl < levels and n + 4 <= reg_f.shape[0] and _differs(a, bb, c, e, thr):
            h = 0.5 * s
            top = _trace_at(A, S, cam, st, x0 + h, y0, stk_f, stk_i, rec, cnt)[0]
            left = _trace_at(A, S, cam, st, x0, y0 + h, stk_f, stk_i, rec, cnt)[0]
            mid = _trace_at(A, S, cam, st, x0 + h, y0 + h, stk_f, stk_i, rec, cnt)[0]
            right = _trace_at(A, S, cam, st, x0 + s, y0 + h, stk_f, stk_i, rec, cnt)[0]
            bot = _trace_at(A, S, cam, st, x0 + h, y0 + s, stk_f, stk_i, rec, cnt)[0]
            for q in range(4):
                qx = q % 2
                qy = q // 2
                reg_f[n, 0] = x0 + qx * h
                reg_f[n, 1] = y0 + qy * h
                reg_f[n, 2] = h
                if q == 0:
                    k00, k10, k01, k11 = a, top, left, mid
                elif q == 1:
                    k00, k10, k01, k11 = top, bb, mid, right
                elif q == 2:
                    k00, k10, k01, k11 = left, mid, c, bot
                else:
                    k00, k10, k01, k11 = mid, right, bot, e
                for k in range(3):
                    reg_f[n, 3 + k] = k00[k]
                    reg_f[n, 6 + k] = k10[k]
                    reg_f[n, 9 + k] = k01[k]
                    reg_f[n, 12 + k] = k11[k]
                reg_i[n] = lvl + 1
                n += 1
        else:
            area = s * s
            r += area * 0.25 * (a[0] + bb[0] + c[0] + e[0])
            g += area * 0.25 * (a[1] + bb[1] + c[1] + e[1])
            b += area * 0.25 * (a[2] + bb[2] + c[2] + e[2])
    return r, g, b


@jit
def _write_aov(S, aov, y, x, t, pid, nrm, alb, depth, tests, nodes):
    aov[y, x, AOV_DEPTH] = t
    aov[y, x, AOV_ID] = S[S_PRIM_OBJ][pid] if pid >= 0 else -1
    for k in range(3):
        aov[y, x, AOV_NORMAL + k] = nrm[k]
        aov[y, x, AOV_ALBEDO + k] = alb[k]
    aov[y, x, AOV_PRIM] = pid
    aov[y, x, AOV_TESTS] = tests
    aov[y, x, AOV_NODES] = nodes
    aov[y, x, AOV_TREE_DEPTH] = depth


@jit(inline="always")
def _tile(tiles, counters, scr_f, scr_i, ti):
    """Tile ``ti``'s bounds (x0, y0, x1, y1), counter row and ray stacks."""
    return (tiles[ti, 0], tiles[ti, 1], tiles[ti, 2], tiles[ti, 3], counters[ti], scr_f[ti],
            scr_i[ti])


@jit(pipeline_class=NoAliasCompiler)
def render_tile(A, S, cam, st, tiles, image, aov, acc, counters, scr_f, scr_i, corners,
                reg_f, reg_i, norec, ti):
    """Render tile ``ti`` of ``tiles`` ((n, 4) int64: x0, y0, x1, y1, exclusive ends) into
    ``image`` ((H, W, 3) float32 linear RGB) and, when it has rows, ``aov`` ((H, W, AOV_N)
    float32), with stratified samples (settings ``aa`` none or stratified; adaptive
    supersampling is :func:`render_tile_adaptive`, a loop of its own so that a render
    compiles only the loop it uses: the adaptive loop cost ~4 s of the first render's
    compile whether it ran or not). ``counters`` ((n, N_COUNTERS) int64) has one row per
    tile. The rest is per-tile buffers from :func:`tile_buffers` (kernels cannot allocate,
    see _jit.py), the same for both loops; ``norec`` is an empty (0, REC_N) record buffer:
    the render records no ray trees.

    Compiled with its array arguments ``noalias`` (:class:`NoAliasCompiler`), as Numba
    compiles a ``prange`` body whose arrays it found not to alias: every array it writes
    (image, AOVs, sums, counters, scratch) is one of its own.

    It traces the samples [st[SET_SAMPLE_BEGIN], st[SET_SAMPLE_END]) of the spp-sample
    pattern (all of them unless a progressive render says otherwise). ``acc`` ((H, W, 3)
    float64, or no rows) holds each pixel's sum of the samples before the range and gets
    the sum through its end; ``image`` gets that sum over the end, the mean so far. The sum
    is taken in sample order in float64 whichever ranges it is traced in, so the last
    range's image is bit for bit the whole render's. AOVs are the range's first sample's.

    The tile is walked in blocks of BLOCK x BLOCK pixels, a sample of a whole block at a
    time: its camera rays and their shadow rays first as packets (:mod:`scanray.raytrace.
    packets`: the BVH only, and not when AOVs count each pixel's own work), then each
    pixel's ray tree from their answers; a block's sums are kept per pixel, so each pixel
    still adds its samples in sample order."""
    spp = int(st[SET_SPP])
    s_begin = int(st[SET_SAMPLE_BEGIN])
    s_end = int(st[SET_SAMPLE_END])
    want_acc = acc.shape[0] > 0
    jitter = st[SET_JITTER] > 0.0
    seed = int(st[SET_SEED])
    want_aov = aov.shape[0] > 0
    x0, y0, x1, y1, cnt, stk_f, stk_i = _tile(tiles, counters, scr_f, scr_i, ti)
    rec = norec
    # a block's camera rays and their shadow rays as packets (raytrace/packets.py), but
    # not where the AOVs count each pixel's own tests and nodes
    packets = not want_aov
    R = stack_f64(BUFFER)
    hit = stack_f64(THREE_ROWS)
    hit_pid = stack_i64(LANES)
    known = stack_i64(LANES)
    blocked = stack_i64(LANES)
    # the block's running sums of its samples
    sums = stack_f64(THREE_ROWS)
    inv = 1.0 / s_end
    for by in range(y0, y1, BLOCK):
        for bx in range(x0, x1, BLOCK):
            bw = min(BLOCK, x1 - bx)
            bh = min(BLOCK, y1 - by)
            for si in range(s_begin, max(s_end, s_begin + 1)):
                have = packets and block_packets(A, S, cam, st, bx, by, bw, bh, si, R,
                                                 hit_pid, hit, known, blocked, cnt)
                packets = have  # an accelerator without packets says so once
                for j in range(bh):
                    for i in range(bw):
                        p = i + BLOCK * j
                        px = bx + i
                        py = by + j
                        t0 = cnt[stats.TESTS]
                        n0 = cnt[stats.NODES]
                        ox, oy = stratified_offset(px, py, si, spp, jitter, seed)
                        o, d = primary_ray(cam, px + ox, py + oy)
                        cnt[stats.SAMPLES] += 1
                        first = UNKNOWN
                        if have:
                            first = (hit[p], hit_pid[p], hit[LANES + p], hit[2 * LANES + p],
                                     np.uint64(known[p]), np.uint64(blocked[p]))
                        # one call site: trace is inlined here (and only here, for the
                        # compile)
                        res = trace(A, S, st, o, d, first, stk_f, stk_i, rec, cnt)
                        c = res[0]
                        if si == s_begin:
                            if s_begin > 0:
                                # the same additions, in the same order, as one render
                                # of all samples
                                for k in range(3):
                                    sums[k * LANES + p] = acc[py, px, k] + c[k]
                            else:
                                for k in range(3):
                                    sums[k * LANES + p] = c[k]
                            if want_aov:
                                # the range's first sample's AOVs
                                _write_aov(S, aov, py, px, res[1], res[2], res[3], res[4],
                                           res[5], 0, 0)
                        else:
                            for k in range(3):
                                sums[k * LANES + p] += c[k]
                        if want_aov:
                            # the tests and nodes of all the pixel's samples
                            aov[py, px, AOV_TESTS] += cnt[stats.TESTS] - t0
                            aov[py, px, AOV_NODES] += cnt[stats.NODES] - n0
            for j in range(bh):
                for i in range(bw):
                    p = i + BLOCK * j
                    for k in range(3):
                        v = sums[k * LANES + p]
                        if want_acc:
                            acc[by + j, bx + i, k] = v
                        image[by + j, bx + i, k] = v * inv


@jit(pipeline_class=NoAliasCompiler)
def render_tile_adaptive(A, S, cam, st, tiles, image, aov, acc, counters, scr_f, scr_i,
                         corners, reg_f, reg_i, norec, ti):
    """:func:`render_tile` with adaptive supersampling (settings ``aa`` adaptive): rays at
    the pixel corners, shared between neighbouring pixels of a tile, and pixels whose
    corners differ subdivided (:func:`_adaptive_pixel`). Same arguments; adaptive sampling
    has no sample indices, so it ignores the sample range and ``acc``."""
    want_aov = aov.shape[0] > 0
    x0, y0, x1, y1, cnt, stk_f, stk_i = _tile(tiles, counters, scr_f, scr_i, ti)
    rec = norec
    # corner colours shared between neighbouring pixels of the tile
    tw = x1 - x0
    th = y1 - y0
    cn = corners[ti]
    for j in range(th + 1):
        for i in range(tw + 1):
            res = _trace_at(A, S, cam, st, float(x0 + i), float(y0 + j), stk_f, stk_i,
                            rec, cnt)
            for k in range(3):
                cn[j, i, k] = res[0][k]
    for py in range(y0, y1):
        for px in range(x0, x1):
            j = py - y0
            i = px - x0
            t0 = cnt[stats.TESTS]
            n0 = cnt[stats.NODES]
            c00 = (cn[j, i, 0], cn[j, i, 1], cn[j, i, 2])
            c10 = (cn[j, i + 1, 0], cn[j, i + 1, 1], cn[j, i + 1, 2])
            c01 = (cn[j + 1, i, 0], cn[j + 1, i, 1], cn[j + 1, i, 2])
            c11 = (cn[j + 1, i + 1, 0], cn[j + 1, i + 1, 1], cn[j + 1, i + 1, 2])
            r, g, b = _adaptive_pixel(A, S, cam, st, px, py, c00, c10, c01, c11,
                                      stk_f, stk_i, rec, cnt, reg_f[ti], reg_i[ti])
            image[py, px, 0] = r
            image[py, px, 1] = g
            image[py, px, 2] = b
            if want_aov:
                res = _trace_at(A, S, cam, st, px + 0.5, py + 0.5, stk_f, stk_i, rec,
                                cnt)
                _write_aov(S, aov, py, px, res[1], res[2], res[3], res[4], res[5],
                           cnt[stats.TESTS] - t0, cnt[stats.NODES] - n0)


@jit(parallel=True)
def render_tiles(tile, A, S, cam, st, tiles, image, aov, acc, counters, scr_f, scr_i,
                 corners, reg_f, reg_i, norec):
    """Run the tile loop ``tile`` (the :func:`scanray._native_call.address` of
    :func:`render_tile` or :func:`render_tile_adaptive`, specialised for the accelerator)
    on every tile, tiles spread over the threads; the other arguments are that loop's (all
    but the tile index). The loop is called by address so that Numba's parallel
    machinery, which makes four libraries of a ``prange`` loop, copies a call into each
    rather than the inlined trace (the first render's compile, docs/startup.md)."""
    for ti in prange(tiles.shape[0]):
        call_at(tile, (A, S, cam, st, tiles, image, aov, acc, counters, scr_f, scr_i,
                       corners, reg_f, reg_i, norec), ti)


def tile_buffers(n_tiles: int, tile_size: int, max_depth: int, adaptive: bool) -> tuple:
    """Per-tile scratch for the tile loops: ray stacks, adaptive corner grids and
    region stacks (empty when not adaptive)."""
    m = STACK_PER_DEPTH * max_depth + 4
    scr_f = np.empty((n_tiles, m, 9))
    scr_i = np.empty((n_tiles, m, 3), np.int64)
    c = tile_size + 1 if adaptive else 0
    corners = np.empty((n_tiles if adaptive else 0, c, c, 3))
    nr = ADAPTIVE_STACK if adaptive else 0
    reg_f = np.empty((n_tiles, nr, 15))
    reg_i = np.empty((n_tiles, nr), np.int64)
    return scr_f, scr_i, corners, reg_f, reg_i, np.zeros((0, REC_N))


@jit(nrt=True)
def trace_sample(A, S, cam, st, px, py, si, rec):
    """One camera sample of pixel (px, py) through the same code as the render, recording
    its ray tree into ``rec``. Returns (rgb, n_records, counters)."""
    cnt = np.zeros(stats.N_COUNTERS, np.int64)
    m = STACK_PER_DEPTH * int(st[SET_MAX_DEPTH]) + 4
    stk_f = np.empty((m, 9))
    stk_i = np.empty((m, 3), np.int64)
    ox, oy = stratified_offset(px, py, si, int(st[SET_SPP]), st[SET_JITTER] > 0.0,
                               int(st[SET_SEED]))
    res = _trace_at(A, S, cam, st, px + ox, py + oy, stk_f, stk_i, rec, cnt)
    return res[0], res[6], cnt


def empty_aov() -> np.ndarray:
    return np.zeros((0, 0, AOV_N), np.float32)


def empty_acc() -> np.ndarray:
    """No sample sums: the render is not progressive."""
    return np.zeros((0, 0, 3))

