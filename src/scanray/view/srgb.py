"""Linear float RGB to sRGB bytes for the viewer's frames, in one pass.

:func:`scanray.image.tonemap.to_8bit` (NumPy: clip in two passes, scale, convert, look up)
is the reference; this kernel does the same float32 steps per value, so the bytes are the
same (tests/view/test_view_srgb.py), in less than half the time: 7.1 ms of CPU a 960x540
frame became 3.2 (docs/viewer.md). It runs on the viewer's encoding thread beside the
render thread, so it is one thread itself.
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
    """:func:`scanray.image.tonemap.to_8bit` of ``img`` (any shape; float32 is converted
    without a copy), the same uint8 values."""
    x = np.ascontiguousarray(img, dtype=np.float32)
    out = np.empty(x.shape, np.uint8)
    _lookup(x.reshape(-1), np.float32(tonemap._LUT_SIZE - 1), tonemap.lut8(), out.reshape(-1))
    return out
