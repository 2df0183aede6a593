"""Where a pixel's camera rays go: the centre, a stratified grid, or Whitted's adaptive
subdivision (Whitted 1980, section 4: trace the corners, subdivide where they differ)."""

import math

import numpy as np

from scanray._jit import jit


@jit
def hash_uniform(a, b, c, seed):
    """Deterministic uniform [0, 1) from integers (SplitMix64 finaliser): the same pixel gets
    the same jitter in every tile, process and worker."""
    x = np.uint64((a * 73856093) ^ (b * 19349663) ^ (c * 83492791) ^ (seed * 2654435761))
    x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    x = x ^ (x >> np.uint64(31))
    return float(x >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@jit
def float_key(x):
    """An integer that changes with every bit of the float x (mantissa and exponent): a
    point's coordinates as hash input."""
    m, e = math.frexp(x)
    return int(m * 4503599627370496.0) ^ (e * 1000003)


@jit
def strata(spp):
    """(columns, rows) of the stratified grid: ceil(sqrt(spp)) columns, enough rows."""
    kx = int(math.ceil(math.sqrt(spp)))
    ky = (spp + kx - 1) // kx
    return kx, ky


@jit(inline="llvm")  # per camera sample, like camera.primary_ray
def stratified_offset(px, py, i, spp, jitter, seed):
    """Offset in [0, 1)^2 inside pixel (px, py) of sample i of spp: the centre of stratum i,
    or a uniform point in it when jittering. spp == 1 gives the pixel centre."""
    if spp == 1:
        return 0.5, 0.5
    kx, ky = strata(spp)
    cx = i % kx
    cy = i // kx
    if jitter:
        jx = hash_uniform(px, py, 2 * i, seed)
        jy = hash_uniform(px, py, 2 * i + 1, seed)
    else:
        jx = 0.5
        jy = 0.5
    return (cx + jx) / kx, (cy + jy) / ky
