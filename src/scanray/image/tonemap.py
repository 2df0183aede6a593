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


def to_8bit(img: np.ndarray) -> np.ndarray:
    """Linear float RGB to sRGB uint8."""
    return (linear_to_srgb(img) * 255.0 + 0.5).astype(np.uint8)


def to_16bit(img: np.ndarray) -> np.ndarray:
    """Linear float RGB to sRGB uint16."""
    return (linear_to_srgb(img) * 65535.0 + 0.5).astype(np.uint16)
