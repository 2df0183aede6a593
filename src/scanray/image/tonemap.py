"""The one place colour leaves linear space: the sRGB transfer function (IEC 61966-2-1)."""

from __future__ import annotations

import numpy as np


def linear_to_srgb(x: np.ndarray) -> np.ndarray:
    """Linear [0, 1] to sRGB-encoded [0, 1] (values outside are clipped first)."""
    x = np.clip(np.nan_to_num(np.asarray(x, dtype=np.float64), nan=0.0), 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)


def srgb_to_linear(x: np.ndarray) -> np.ndarray:
    """sRGB-encoded [0, 1] to linear."""
    x = np.asarray(x, dtype=np.float64)
    return np.where(x <= 0.04045, x / 12.92, np.power((x + 0.055) / 1.055, 2.4))


_LUT_SIZE = 1 << 16
_LUT8: np.ndarray | None = None


def to_8bit(img: np.ndarray) -> np.ndarray:
    """Linear float RGB to sRGB uint8, through a 65536-entry table of the exact transfer
    function (one table step is 1/20 of an 8-bit step even in the darkest, linear part:
    the result equals the direct formula's except where a value lies within 1/65535 of a
    rounding boundary)."""
    global _LUT8
    if _LUT8 is None:
        x = (np.arange(_LUT_SIZE) + 0.5) / (_LUT_SIZE - 1)
        _LUT8 = (linear_to_srgb(x) * 255.0 + 0.5).astype(np.uint8)
    x = np.nan_to_num(np.asarray(img, dtype=np.float32), nan=0.0, posinf=1.0, neginf=0.0)
    idx = np.clip(x, 0.0, 1.0) * np.float32(_LUT_SIZE - 1)
    return _LUT8[idx.astype(np.uint16)]


def to_16bit(img: np.ndarray) -> np.ndarray:
    """Linear float RGB to sRGB uint16."""
    return (linear_to_srgb(img) * 65535.0 + 0.5).astype(np.uint16)
