"""The render settings as one float64 array for the kernels (columns below)."""

from __future__ import annotations

import numpy as np

from scanray.scene import layout as L
from scanray.tolerances import WEIGHT_CUTOFF

SET_MAX_DEPTH = 0
SET_CUTOFF = 1
SET_BACKGROUND = 2  # 2..4
SET_AMBIENT = 5  # 5..7
SET_TRANSMISSIVE = 8  # 1 if any material has kt > 0: shadows are filtered
SET_CULL = 9  # back-face culling of primary rays on closed objects
SET_SPP = 10
SET_AA = 11  # AA_*
SET_AA_THRESHOLD = 12
SET_JITTER = 13
SET_AA_LEVELS = 14  # adaptive: maximum subdivision levels per pixel
SET_SEED = 15
SET_LIGHT_SAMPLES = 16  # shadow rays per emitter per shading point (shading/emitters.py)
# the camera samples a render traces: indices [begin, end) of the spp-sample pattern (a
# progressive render traces the pattern in pieces and sums them, raytrace/kernel.py)
SET_SAMPLE_BEGIN = 17
SET_SAMPLE_END = 18
SET_N = 19

AA_NONE = 0
AA_STRATIFIED = 1
AA_ADAPTIVE = 2
AA_MODES = {"none": AA_NONE, "stratified": AA_STRATIFIED, "adaptive": AA_ADAPTIVE}


def pack_settings(render, packed, *, max_depth: int, spp: int, aa: str, cull: bool,
                  jitter: bool = True, aa_levels: int = 2, seed: int = 0) -> np.ndarray:
    """Kernel settings from the scene's RenderSettings and the call's overrides."""
    st = np.zeros(SET_N)
    st[SET_MAX_DEPTH] = max_depth
    st[SET_CUTOFF] = WEIGHT_CUTOFF if render.weight_cutoff is None else render.weight_cutoff
    st[SET_BACKGROUND:SET_BACKGROUND + 3] = render.background
    st[SET_AMBIENT:SET_AMBIENT + 3] = render.ambient
    mats = packed.arrays[L.S_MAT]
    st[SET_TRANSMISSIVE] = 1.0 if (mats[:, L.MAT_PASSES] > 0).any() else 0.0
    st[SET_CULL] = 1.0 if cull else 0.0
    st[SET_SPP] = spp
    if aa == "none" and spp > 1:
        aa = "stratified"
    st[SET_AA] = AA_MODES[aa]
    st[SET_AA_THRESHOLD] = render.aa_threshold
    st[SET_JITTER] = 1.0 if jitter else 0.0
    st[SET_AA_LEVELS] = aa_levels
    st[SET_SEED] = seed
    st[SET_LIGHT_SAMPLES] = render.light_samples
    st[SET_SAMPLE_BEGIN] = 0
    st[SET_SAMPLE_END] = spp
    return st
