"""World -> clip space for every soup vertex, and the trivial accept / reject of each triangle
against the clip volume (Cohen-Sutherland outcodes in homogeneous coordinates; Blinn & Newell
1978, "Clipping using homogeneous coordinates").

Matrices are ``clip_from_world = clip_from_camera @ camera_from_world`` from
:mod:`scanray.camera` (the same pinhole model as the ray tracer's primary rays), or an
orthographic one for directional lights' shadow maps.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from scanray._jit import jit

REJECT = 0  # wholly outside one clip plane, or not drawn in this pass
INSIDE = 1  # wholly inside every clip plane: no clipping needed
CLIP = 2  # straddles a plane: Sutherland-Hodgman


@jit(inline="always")
def transform_triangle(P, t, clip_m, planes, Ct):
    """Clip coordinates ``Ct`` ((3, 4) out) of soup triangle ``t`` of ``P`` ((nt, 9) world
    vertices) through ``clip_m``, and its class against ``planes``: REJECT | INSIDE | CLIP.
    The one transform of the pass (:func:`to_clip`) and of the radiosity hemicube."""
    for k in range(3):
        x = P[t, 3 * k]
        y = P[t, 3 * k + 1]
        z = P[t, 3 * k + 2]
        for r in range(4):
            Ct[k, r] = clip_m[r, 0] * x + clip_m[r, 1] * y + clip_m[r, 2] * z + clip_m[r, 3]
    all_out = 0  # bit j: every vertex outside plane j
    any_out = 0  # bit j: some vertex outside plane j
    for j in range(planes.shape[0]):
        n_out = 0
        for k in range(3):
            d = (planes[j, 0] * Ct[k, 0] + planes[j, 1] * Ct[k, 1]
                 + planes[j, 2] * Ct[k, 2] + planes[j, 3] * Ct[k, 3])
            if d < 0.0:
                n_out += 1
        if n_out == 3:
            all_out |= 1 << j
        if n_out > 0:
            any_out |= 1 << j
    if all_out != 0:
        return REJECT
    if any_out == 0:
        return INSIDE
    return CLIP


@jit(parallel=True)
def to_clip(P, clip_m, planes, active, C, cls):
    """Transform and classify.

    P      : (nt, 9) float64 world vertices
    clip_m : (4, 4) float64 clip_from_world
    planes : (np, 4) float64 clip planes, inside where plane . (x, y, z, w) >= 0
    active : (nt,) int8, 0 = skip the triangle in this pass (e.g. not a shadow caster)
    C      : (nt, 3, 4) float64 out, clip coordinates
    cls    : (nt,) int8 out, REJECT | INSIDE | CLIP
    """
    for t in prange(P.shape[0]):
        if active[t] == 0:
            cls[t] = REJECT
        else:
            cls[t] = transform_triangle(P, t, clip_m, planes, C[t])


def clip_from_world(camera_from_world: np.ndarray, clip_from_camera: np.ndarray) -> np.ndarray:
    """The composed 4x4 matrix, contiguous float64 (pbrt's ``a_from_b`` naming)."""
    return np.ascontiguousarray(clip_from_camera @ camera_from_world, dtype=np.float64)


def orthographic(half_w: float, half_h: float, near: float, far: float) -> np.ndarray:
    """4x4 OpenGL orthographic projection (glOrtho) of the box |x| <= half_w, |y| <= half_h,
    near <= -z <= far of a camera space that looks down -z; w stays 1."""
    m = np.zeros((4, 4))
    m[0, 0] = 1.0 / half_w
    m[1, 1] = 1.0 / half_h
    m[2, 2] = -2.0 / (far - near)
    m[2, 3] = -(far + near) / (far - near)
    m[3, 3] = 1.0
    return m
