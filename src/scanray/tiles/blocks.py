"""The pixels of a set of tiles as one flat array, and back.

A checkpoint file and a Dask task result both carry "these tiles' pixels": the rows of each
tile ``(x0, y0, x1, y1)`` in turn, each tile's block ``buf[y0:y1, x0:x1]`` flattened in C
order, one after another. Tiles of one image never overlap, so pasting blocks back in any
order rebuilds the same buffer bit for bit.
"""

from __future__ import annotations

import numpy as np


def block_size(rects: np.ndarray, channels: int) -> int:
    """Number of values the blocks of ``rects`` ((n, 4) int64) hold at ``channels`` a pixel."""
    rects = np.asarray(rects, dtype=np.int64).reshape(-1, 4)
    return int(((rects[:, 2] - rects[:, 0]) * (rects[:, 3] - rects[:, 1])).sum()) * channels


def take_blocks(buf: np.ndarray, rects: np.ndarray) -> np.ndarray:
    """The pixels of ``rects`` ((n, 4) int64 x0, y0, x1, y1) from ``buf`` ((H, W, C)) as one
    flat array of ``buf.dtype`` (tile after tile, each block in C order)."""
    parts = [buf[y0:y1, x0:x1].reshape(-1) for x0, y0, x1, y1 in np.asarray(rects).tolist()]
    return np.concatenate(parts) if parts else np.zeros(0, buf.dtype)


def put_blocks(buf: np.ndarray, rects: np.ndarray, flat: np.ndarray) -> None:
    """Paste ``flat`` (from :func:`take_blocks` of the same ``rects``) back into ``buf``."""
    c = buf.shape[2]
    if flat.size != block_size(rects, c):
        raise ValueError(f"{flat.size} values for tiles holding {block_size(rects, c)}")
    at = 0
    for x0, y0, x1, y1 in np.asarray(rects).tolist():
        n = (y1 - y0) * (x1 - x0) * c
        buf[y0:y1, x0:x1] = flat[at:at + n].reshape(y1 - y0, x1 - x0, c)
        at += n
