"""The one place colour leaves linear space: exposure, a tone map, and the sRGB transfer
function (IEC 61966-2-1).

Emitters and radiosity give radiances past 1, so 8/16-bit output first scales by 2^EV
(``--exposure EV``, photographic stops) and then maps [0, inf) into [0, 1]:

    clamp    : min(x, 1) per channel (the default: radiances up to 1 are shown as they are)
    reinhard : x / (1 + Y), Y the luminance (Rec. 709 weights) -- Reinhard, Stark, Shirley &
               Ferwerda 2002, "Photographic tone reproduction", eq. 3, applied to the
               luminance so that hues survive; bright emitters roll off instead of clipping

Linear outputs (PFM, EXR, NPY) are written untouched.
"""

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


TONEMAPS = ("clamp", "reinhard")
#: Rec. 709 / sRGB luminance of linear RGB
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


def tonemap(img: np.ndarray, exposure: float = 0.0, mode: str = "clamp") -> np.ndarray:
    """Linear radiance to linear display values in [0, 1] (float32): 2^exposure, then the
    tone map ``mode`` (see the module docstring); clamp at exposure 0 returns ``img``."""
    if mode not in TONEMAPS:
        raise ValueError(f"tone map must be one of {', '.join(TONEMAPS)}, got {mode!r}")
    if exposure == 0.0 and mode == "clamp":
        return img
    x = np.asarray(img, dtype=np.float32) * np.float32(2.0 ** exposure)
    if mode == "reinhard":
        y = np.maximum(x @ LUMINANCE.astype(np.float32), 0.0)
        x = x / (1.0 + y)[..., None]
    return np.clip(x, 0.0, 1.0)


_LUT_SIZE = 1 << 16
_LUT8: np.ndarray | None = None


def lut8() -> np.ndarray:
    """(65536,) uint8: the sRGB byte of each table step (made on first use)."""
    global _LUT8
    if _LUT8 is None:
        x = (np.arange(_LUT_SIZE) + 0.5) / (_LUT_SIZE - 1)
        _LUT8 = (linear_to_srgb(x) * 255.0 + 0.5).astype(np.uint8)
    return _LUT8


def to_8bit(img: np.ndarray) -> np.ndarray:
    """Linear float RGB to sRGB uint8, through a 65536-entry table of the exact transfer
    function (one table step is 1/20 of an 8-bit step even in the darkest, linear part:
    the result equals the direct formula's except where a value lies within 1/65535 of a
    rounding boundary), in one pass (:mod:`scanray.image.srgb8`, a kernel: imported here
    when first used, so that importing this module does not import Numba)."""
    from scanray.image import srgb8

    return srgb8.to_8bit(img)


def to_16bit(img: np.ndarray) -> np.ndarray:
    """Linear float RGB to sRGB uint16."""
    return (linear_to_srgb(img) * 65535.0 + 0.5).astype(np.uint16)
