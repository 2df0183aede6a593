"""The camera rays of a block of 8 x 8 pixels, and the shadow rays from their hits to each
light, traced as packets (:mod:`scanray.accel.bvh_packet`) before the block's ray trees.

The tile loop (:func:`scanray.raytrace.kernel.render_tile`) walks its tile in blocks; for
each block and sample it asks :func:`block_packets` for the closest hit of every camera
ray and, for every light that is one point (not an area light's grid, not shadowless),
whether an opaque blocker stops the shadow ray from that hit, then traces each pixel's
ray tree from those answers (``integrator.trace``'s ``first``). Each answer is the one
the ray's own query gives, bit for bit (bvh_packet's doc), so the picture is the same;
what changes is that the block's rays walk the tree together. The rays past the camera
hit (reflected, refracted, their shadow rays) stay single: they scatter.

Only the BVH walks packets; with another accelerator :func:`block_packets` says so and
the tile loop traces every ray by itself. Renders with the radiosity hybrid leave the
shadow rays to the ray tree (it decides per hit whether the lights are needed at all).
"""

import math

import numpy as np

from scanray import stats
from scanray._jit import jit
from scanray._stack import stack_f64
from scanray.accel.bvh_packet import lane_ray
from scanray.accel.packet_simd import LANES, ROW_D, ROW_O, ROW_T, ROW_U, ROW_V, lowest_bit
from scanray.accel.traverse import any_packet, closest_packet, packets_only
from scanray.camera import primary_ray
from scanray.geometry.vec import dot
from scanray.raytrace.integrator import hit_frame
from scanray.raytrace.samples import stratified_offset
from scanray.raytrace.settings import SET_CULL, SET_JITTER, SET_SEED, SET_SPP, SET_TRANSMISSIVE
from scanray.scene import layout as L
from scanray.shading.lights import light_count, light_sample_at

#: Block side in pixels: a block's camera rays fill one packet.
BLOCK = 8
#: Sizes of the block's buffers: three rows of lanes (hits: t, u, v; sums: r, g, b), six
#: (origins and normals of the shadow rays)
THREE_ROWS = 3 * LANES
SIX_ROWS = 6 * LANES
_ONE = np.uint64(1)


@jit(inline="always")
def _put(R, row, p, v):
    R[row * LANES + p] = v[0]
    R[(row + 1) * LANES + p] = v[1]
    R[(row + 2) * LANES + p] = v[2]


@jit(inline="always")
def _get(R, row, p):
    return (R[row * LANES + p], R[(row + 1) * LANES + p], R[(row + 2) * LANES + p])


@jit
def block_packets(A, S, cam, st, bx, by, bw, bh, si, R, hit_pid, hit, known, blocked, cnt):
    """Trace sample ``si`` of the camera rays of the pixels [bx, bx + bw) x [by, by + bh)
    (bw, bh <= BLOCK; lane i + BLOCK j is pixel (bx + i, by + j)) as a packet, then their
    shadow rays, one packet a light. Fills ``hit`` ((3 LANES,) t, u, v rows),
    ``hit_pid``, ``known`` and ``blocked`` ((LANES,) int64 masks of light rows, bit li
    light li: tested; blocked by an opaque primitive). ``R``: a (ROWS * LANES,) scratch
    ray buffer. Returns False, having traced nothing, where the accelerator walks no
    packets."""
    spp = int(st[SET_SPP])
    jitter = st[SET_JITTER] > 0.0
    seed = int(st[SET_SEED])
    live = np.uint64(0)
    for j in range(bh):
        for i in range(bw):
            p = i + BLOCK * j
            ox, oy = stratified_offset(bx + i, by + j, si, spp, jitter, seed)
            o, d = primary_ray(cam, bx + i + ox, by + j + oy)
            _put(R, ROW_O, p, o)
            _put(R, ROW_D, p, d)
            live |= _ONE << np.uint64(p)
    if not closest_packet(A, S, R, hit_pid, live, 0.0, math.inf, st[SET_CULL] > 0.0, cnt):
        return False
    hits = np.uint64(0)
    m = live
    while m != 0:
        p = lowest_bit(m)
        m &= m - _ONE
        hit[p] = R[ROW_T * LANES + p]
        hit[LANES + p] = R[ROW_U * LANES + p]
        hit[2 * LANES + p] = R[ROW_V * LANES + p]
        known[p] = 0
        blocked[p] = 0
        if hit_pid[p] >= 0:
            hits |= _ONE << np.uint64(p)
    lights = S[L.S_LIGHTS]
    if hits == 0 or lights.shape[0] == 0 or S[L.S_RAD_TRI].shape[0] > 0:
        return True
    # the points just off the surfaces hit and their normals facing the camera: the
    # origins and the sides of the shadow rays, as the ray tree computes them
    F = stack_f64(SIX_ROWS)
    m = hits
    while m != 0:
        p = lowest_bit(m)
        m &= m - _ONE
        o, d = lane_ray(R, p)
        _, ng, _, _, _, _, p_out = hit_frame(S, hit_pid[p], o, d, hit[p], hit[LANES + p],
                                             hit[2 * LANES + p])
        _put(F, 0, p, p_out)
        _put(F, 3, p, ng)
    opaque_only = st[SET_TRANSMISSIVE] > 0.0
    for li in range(min(lights.shape[0], 64)):
        if light_count(lights[li]) != 1 or lights[li, L.LIGHT_SHADOWLESS] > 0.0:
            continue
        rays = np.uint64(0)
        m = hits
        while m != 0:
            p = lowest_bit(m)
            m &= m - _ONE
            p_out = _get(F, 0, p)
            ldir, dist, _ = light_sample_at(lights[li], p_out, 0)
            if dot(_get(F, 3, p), ldir) <= 0.0:
                continue  # behind the surface: the ray tree casts no shadow ray either
            _put(R, ROW_O, p, p_out)
            _put(R, ROW_D, p, ldir)
            R[ROW_T * LANES + p] = dist
            rays |= _ONE << np.uint64(p)
        if rays == 0:
            continue
        done, hit_mask = any_packet(A, S, R, rays, 0.0, opaque_only, cnt)
        if not done:
            break
        bit = np.int64(1) << li
        m = rays
        while m != 0:
            p = lowest_bit(m)
            m &= m - _ONE
            cnt[stats.RAYS_SHADOW] += 1
            known[p] |= bit
            if hit_mask >> np.uint64(p) & _ONE:
                blocked[p] |= bit
    return True


@jit
def _no_packets(A, S, cam, st, bx, by, bw, bh, si, R, hit_pid, hit, known, blocked, cnt):
    """:func:`block_packets` of an accelerator that walks no packets."""
    return False


packets_only(block_packets, _no_packets)
