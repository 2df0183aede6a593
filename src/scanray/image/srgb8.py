"""Linear float RGB to sRGB bytes in one pass: every 8-bit output (PNG files, the viewer's
frames, animation frames) goes through :func:`to_8bit` (:func:`scanray.image.tonemap.to_8bit`).

Each value is clipped to [0, 1] (NaN and -inf to 0, +inf to 1), scaled to the 65,536-entry
table of the exact transfer function (``tonemap.lut8``) and looked up. The NumPy steps it
replaced (clip in two passes, scale, convert, look up: the same float32 operations, so the
same bytes, tests/image/test_srgb8.py) made three image-sized temporaries: 36-130 ms at
1920x1080 in a fresh process, against 16-30 ms here; 7.1 ms of CPU a 960x540 viewer frame
became 3.2 (docs/viewer.md). One thread: the viewer runs it on its encoding thread beside
the render thread.
"""

from __future__ import annotations

import numpy as np

from scanray._jit import jit
from scanray.image import tonemap


@jit
def _lookup(x, scale, lut, out):
    """out[i] = lut[uint16(clip(x[i], 0, 1) * scale)] with NaN -> 0 (as fmax / fmin do)."""
    zero = np.float32(0.0)
    one = np.float32(1.0)
    for i in range(x.shape[0]):
        v = x[i]
        if not v > zero:  # NaN, -inf, negatives
            v = zero
        elif v > one:
            v = one
        out[i] = lut[int(v * scale)]


def to_8bit(img: np.ndarray) -> np.ndarray:
    """sRGB uint8 of linear float ``img`` (any shape; float32 is read without a copy)."""
    x = np.ascontiguousarray(img, dtype=np.float32)
    out = np.empty(x.shape, np.uint8)
    _lookup(x.reshape(-1), np.float32(tonemap._LUT_SIZE - 1), tonemap.lut8(), out.reshape(-1))
    return out
