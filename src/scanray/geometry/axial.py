"""Bounds of the shapes built around an axis -- cylinders, cones, discs -- for every
accelerator: tight axis-aligned boxes (BVH, grid, octree) and bounding spheres (bsphere).

Each shape lies within the convex hull of its two end circles: base b with radius r0 and
b + h a with radius r1, a the unit axis (a disc: h = 0, r0 = r1 = its radius). A circle of
radius r about unit normal a spans r sqrt(1 - a_k^2) either side of its centre along world
axis k (the length of e_k's projection on the circle's plane), so the box of the two
circles is the shape's exact box.
"""

from __future__ import annotations

import math

import numpy as np

from scanray._jit import jit


@jit
def axial_extent(b, a, h, r0, r1):
    """(lo, hi) along one world axis: b, a that axis's coordinates of base and unit axis."""
    s = math.sqrt(max(0.0, 1.0 - a * a))
    c = b + h * a
    return min(b - r0 * s, c - r1 * s), max(b + r0 * s, c + r1 * s)


@jit(nrt=True)
def axial_boxes(base, axis, h, r0, r1):
    """(n, 6) float64 min/max boxes. base, axis (n, 3) float64; h, r0, r1 (n,) float64."""
    out = np.empty((base.shape[0], 6))
    for i in range(base.shape[0]):
        for k in range(3):
            lo, hi = axial_extent(base[i, k], axis[i, k], h[i], r0[i], r1[i])
            out[i, k] = lo
            out[i, k + 3] = hi
    return out


def axial_spheres(base: np.ndarray, axis: np.ndarray, h: np.ndarray, r0: np.ndarray,
                  r1: np.ndarray) -> np.ndarray:
    """(n, 4) float64 minimal enclosing spheres (centre xyz, radius), same arguments.

    The minimal sphere of the two end circles is centred on the axis (the shape is symmetric
    about it) at the z where the two rims are equally far, z^2 + r0^2 = (h - z)^2 + r1^2, i.e.
    z = (h^2 + r1^2 - r0^2) / 2h, clamped to [0, h]: beyond an end, that end's circle alone
    needs a sphere at least its own size, which the clamped centre already is. The radius is
    recomputed as the larger rim distance, so containment holds to rounding.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(h > 0, (h * h + r1 * r1 - r0 * r0) / (2.0 * np.where(h > 0, h, 1.0)), 0.0)
    z = np.clip(z, 0.0, h)
    centre = base + z[:, None] * axis
    r = np.maximum(np.sqrt(z * z + r0 * r0), np.sqrt((h - z) ** 2 + r1 * r1))
    return np.concatenate([centre, r[:, None]], axis=1)
