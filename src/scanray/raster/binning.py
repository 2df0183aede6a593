"""Sort setup triangles into screen tiles (sort-middle binning; Molnar et al. 1994), in
parallel and deterministically: triangles are split into chunks, each chunk counts its
triangles per tile, a prefix sum gives every (chunk, tile) pair its own range of the list,
and each chunk fills its ranges. Within a tile the list keeps the drawing order, so ties in
the z-buffer resolve the same way on every run (first drawn wins) and painter's order holds.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from scanray._jit import jit


@jit(parallel=True)
def _count(BB, order, T, ntx, per, counts):
    n = order.shape[0]
    for c in prange(counts.shape[0]):
        for j in range(c * per, min(n, (c + 1) * per)):
            t = order[j]
            if BB[t, 0] > BB[t, 1]:
                continue
            for ty in range(BB[t, 2] // T, BB[t, 3] // T + 1):
                for tx in range(BB[t, 0] // T, BB[t, 1] // T + 1):
                    counts[c, ty * ntx + tx] += 1


@jit
def _offsets(counts, tile_start):
    """counts (nchunk, ntiles) -> exclusive start of each (chunk, tile) range, in place;
    tile_start (ntiles + 1,) the start of each tile's list."""
    nchunk, ntiles = counts.shape
    pos = 0
    for tile in range(ntiles):
        tile_start[tile] = pos
        for c in range(nchunk):
            k = counts[c, tile]
            counts[c, tile] = pos
            pos += k
    tile_start[ntiles] = pos


@jit(parallel=True)
def _fill(BB, order, T, ntx, per, pos, tris):
    n = order.shape[0]
    for c in prange(pos.shape[0]):
        for j in range(c * per, min(n, (c + 1) * per)):
            t = order[j]
            if BB[t, 0] > BB[t, 1]:
                continue
            for ty in range(BB[t, 2] // T, BB[t, 3] // T + 1):
                for tx in range(BB[t, 0] // T, BB[t, 1] // T + 1):
                    k = ty * ntx + tx
                    tris[pos[c, k]] = t
                    pos[c, k] += 1


def bin_triangles(BB: np.ndarray, order: np.ndarray, W: int, H: int, T: int,
                  nchunk: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """Tile lists of the setup triangles ``order`` ((m,) int64, drawing order).

    Returns ``tile_start`` ((ntiles + 1,) int64) and ``tile_tris`` ((total,) int64): tile
    ``k`` (row-major, ``ceil(W/T)`` tiles a row) draws ``tile_tris[tile_start[k]:
    tile_start[k + 1]]`` in that order.
    """
    ntx = (W + T - 1) // T
    nty = (H + T - 1) // T
    n = len(order)
    nchunk = max(1, min(nchunk, n))
    per = (n + nchunk - 1) // nchunk
    counts = np.zeros((nchunk, ntx * nty), np.int64)
    _count(BB, order, T, ntx, per, counts)
    tile_start = np.empty(ntx * nty + 1, np.int64)
    _offsets(counts, tile_start)
    tris = np.empty(tile_start[-1], np.int64)
    _fill(BB, order, T, ntx, per, counts, tris)
    return tile_start, tris
