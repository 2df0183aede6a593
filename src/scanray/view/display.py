"""What a frame shows, as 8-bit sRGB: the colour, an AOV or a heat map, and the split and
difference views of the two pipelines; and the encodings frames travel in.

Moving frames go as JPEG (a 960x540 bunny frame is ~80 KB and encodes in ~3 ms of CPU), refined ones
as PNG (lossless: the page then shows exactly what ``scanray render`` writes).
"""

from __future__ import annotations

import io

import numpy as np

from scanray.image.srgb8 import to_8bit
from scanray.inspect.heatmap import false_colour

#: what the page can show: the colour, or one AOV / cost map
VIEWS = ("color", "depth", "normal", "albedo", "id", "tests", "nodes", "tree_depth")
#: views the rasteriser's frames carry (the rest need the ray tracer's AOVs)
RASTER_VIEWS = ("color", "depth", "normal", "id")
#: the difference view's gain (|raster - ray traced| x DIFF_GAIN, linear)
DIFF_GAIN = 4.0
JPEG_QUALITY = 85

_PALETTE = np.random.default_rng(13).integers(40, 256, size=(4096, 3)).astype(np.uint8)


def aov_name(view: str) -> str:
    """The AOV a view needs from the ray tracer (``cost`` renders tests, nodes, depth)."""
    return "cost" if view in ("tests", "nodes", "tree_depth") else view


def view_rgb8(view: str, image: np.ndarray, aovs: dict) -> np.ndarray:
    """(H, W, 3) uint8 of ``view``: the colour, or the AOV ``aovs[view]`` false-coloured
    (depth, costs: viridis), as RGB (normals: n / 2 + 1/2; albedo: sRGB) or as one colour
    an object (id; none: black)."""
    if view == "color" or view not in aovs:
        return to_8bit(image)
    a = aovs[view]
    if view == "normal":
        return np.clip(np.round((a * 0.5 + 0.5) * 255) * (np.abs(a).sum(-1, keepdims=True) > 0),
                       0, 255).astype(np.uint8)
    if view == "albedo":
        return to_8bit(a)
    if view == "id":
        ids = np.asarray(a)
        out = _PALETTE[np.where(ids >= 0, ids, 0).astype(np.int64) % len(_PALETTE)]
        out[ids < 0] = 0
        return out
    return false_colour(a)


def split(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """The left half of ``left`` beside the right half of ``right`` (same shapes)."""
    out = right.copy()
    half = left.shape[1] // 2
    out[:, :half] = left[:, :half]
    return out


def difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a - b| x DIFF_GAIN (linear RGB): where the pipelines disagree."""
    return np.abs(a.astype(np.float32) - b.astype(np.float32)) * DIFF_GAIN


def encode(rgb8: np.ndarray, fmt: str) -> bytes:
    """(H, W, 3) uint8 as ``fmt`` ('jpeg' or 'png') bytes."""
    from PIL import Image

    buf = io.BytesIO()
    im = Image.fromarray(np.ascontiguousarray(rgb8), "RGB")
    if fmt == "jpeg":
        im.save(buf, format="JPEG", quality=JPEG_QUALITY)
    else:
        im.save(buf, format="PNG", compress_level=1)
    return buf.getvalue()
