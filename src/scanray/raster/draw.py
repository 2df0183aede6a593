"""One rasterisation pass: transform -> classify -> clip/setup/cull -> bin -> scan-convert.

Used for the camera's view and, depth only, for every shadow-map face (a shadow map is a
camera attached to the light, drawn by the same rasteriser).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from scanray.raster import painter
from scanray.raster.binning import bin_triangles
from scanray.raster.clip import MAX_CLIP_VERTS, clip_planes
from scanray.raster.rasterize import fill_rows, raster_tiles
from scanray.raster.setup import (
    EXTRA_SLOTS,
    PIECES_CULLED,
    PIECES_DEGENERATE,
    PIECES_EMITTED,
    setup,
)
from scanray.raster.transform import CLIP, REJECT, to_clip
from scanray.schedule import spread_order


@dataclass
class Pass:
    """What a pass leaves: the buffers and the setup triangles they index."""

    zbuf: np.ndarray  # (H, W) float32 depth key, -inf = empty
    tri: np.ndarray  # (H, W) int32 setup triangle, -1 = empty (dummy when depth only)
    QP: np.ndarray  # (n, 3, 3) float64 planes of the soup barycentrics times 1/w (setup.py)
    SRC: np.ndarray  # (n,) int64 soup triangle of each setup triangle
    stats: dict = field(default_factory=dict)


def scratch(ws: dict | None, name: str, shape: tuple, dtype=np.float64) -> np.ndarray:
    """An uninitialised array, kept in ``ws`` and handed out again to the next call that asks
    for the same name, shape and dtype (``ws=None``: a fresh array). Frames of one size then
    reuse their buffers instead of faulting in ~100 MB of fresh pages each (measured on the
    development machine: first touch of a new 24 MB array 5-70 ms, a refill 3 ms)."""
    if ws is None:
        return np.empty(shape, dtype)
    a = ws.get(name)
    if a is None or a.shape != tuple(shape) or a.dtype != dtype:
        a = ws[name] = np.empty(shape, dtype)
    return a


def draw(soup, clip_m: np.ndarray, W: int, H: int, persp: bool, active: np.ndarray,
         cull: bool = True, tile: int = 64, hidden_surface: str = "zbuffer",
         depth_only: bool = False, ws: dict | None = None,
         zbuf: np.ndarray | None = None) -> Pass:
    """Rasterise ``soup`` through ``clip_m`` (clip_from_world) into a W x H buffer.

    ws   : scratch arrays kept between calls (see :func:`scratch`); the returned Pass then
           holds views of them, valid until the next call with the same ``ws``
    zbuf : (H, W) float32 to draw the depth into (a shadow map's slice of its stack)
    """
    t0 = time.perf_counter()
    nt = soup.n
    planes = clip_planes()
    C = scratch(ws, "C", (nt, 3, 4))
    cls = scratch(ws, "cls", (nt,), np.int8)
    to_clip(soup.P, clip_m, planes, active, C, cls)
    t1 = time.perf_counter()
    # the i-th clipped triangle's extra slots start at nt + EXTRA_SLOTS i (setup reads
    # extra only there; a cumulative sum over every triangle took 0.5 ms a 1080p frame)
    clipped = np.flatnonzero(cls == CLIP)
    n_clip = len(clipped)
    extra = scratch(ws, "extra", (nt,), np.int64)
    extra[clipped] = nt + EXTRA_SLOTS * np.arange(n_clip, dtype=np.int64)
    n = nt + EXTRA_SLOTS * n_clip
    X = scratch(ws, "X", (n, 3), np.int64)
    Y = scratch(ws, "Y", (n, 3), np.int64)
    K = scratch(ws, "K", (n, 3))
    SRC = scratch(ws, "SRC", (n,), np.int64)
    BB = scratch(ws, "BB", (n, 4), np.int64)
    ZP = scratch(ws, "ZP", (n, 3))
    QP = scratch(ws, "QP", (1, 3, 3) if depth_only else (n, 3, 3))
    pieces = scratch(ws, "pieces", (nt, 3), np.int64)
    clip_v = np.empty((max(n_clip, 1), 3, MAX_CLIP_VERTS, 4))
    clip_b = np.empty((max(n_clip, 1), 3, MAX_CLIP_VERTS, 3))
    pix = np.array([[W / 2, 0, W / 2], [0, -H / 2, H / 2], [0, 0, 1]], dtype=np.float64)
    setup(C, cls, extra, planes, soup.CULL, cull, pix, persp, W, H,
          X, Y, K, SRC, BB, ZP, QP, not depth_only, pieces, clip_v, clip_b)
    t2 = time.perf_counter()
    if hidden_surface == "painter":
        order = painter.back_to_front(K, BB)
    else:
        order = np.arange(n, dtype=np.int64)
    tile_start, tile_tris = bin_triangles(BB, order, W, H, tile)
    t3 = time.perf_counter()
    if zbuf is None:
        zbuf = scratch(ws, "zbuf", (H, W), np.float32)
    if depth_only:
        tri = np.empty((1, 1), np.int32)
    else:
        tri = scratch(ws, "tri", (H, W), np.int32)
    fill_rows(zbuf, np.float32(-np.inf))
    if not depth_only:
        fill_rows(tri, np.int32(-1))
    frag = np.zeros((len(tile_start) - 1, 2), np.int64)
    order = spread_order(len(tile_start) - 1)
    raster_tiles(X, Y, ZP, BB, tile_start, tile_tris, order, W, H, tile,
                 hidden_surface != "painter", depth_only, zbuf, tri, frag)
    t4 = time.perf_counter()
    drawn = int(np.count_nonzero(BB[:, 0] <= BB[:, 1]))
    # column sums: 0.07 ms, pieces.sum(0) 0.9
    n_culled, n_degenerate, n_emitted = (int(pieces[:, k].sum()) for k in (
        PIECES_CULLED, PIECES_DEGENERATE, PIECES_EMITTED))
    stats = {
        "triangles_in": int(np.count_nonzero(active)),
        "triangles_rejected": int(np.count_nonzero((cls == REJECT) & (active != 0))),
        "triangles_clipped": n_clip,
        "triangles_setup": n_emitted,
        "triangles_culled": n_culled,
        "triangles_degenerate": n_degenerate,
        "triangles_drawn": drawn,
        "tile_entries": int(len(tile_tris)),
        "fragments": int(frag[:, 0].sum()),
        "fragments_passed": int(frag[:, 1].sum()),
        "t_transform": t1 - t0, "t_setup": t2 - t1, "t_bin": t3 - t2, "t_raster": t4 - t3,
    }
    return Pass(zbuf, tri, QP, SRC, stats)
