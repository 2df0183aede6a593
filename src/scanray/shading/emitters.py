"""Emitters as area lights of the ray tracer: surfaces whose material has ``emission``.

Direct light from an emitter e of radiance Le at a point p with normal N (pbrt-v4 12.2 and
12.5; Shirley, Wang & Zimmerman 1996, "Monte Carlo techniques for direct lighting"):

    E(p) = integral over e of  Le V(p, y) (N.l) (N_y.-l) / |y - p|^2  dA_y

estimated with ``n`` (= ``[render] light_samples``) shadow rays to stratified points y_k on
e. Each sample acts as a point light of intensity

    Il_k = Le / (pi n pdf_k),     pdf_k = |y_k - p|^2 / (A_e (N_y.-l))   (a solid-angle pdf)

so Whitted's diffuse term kd C (N.l) Il_k summed over the samples is kd C E / pi, the
radiance a Lambertian surface of reflectance kd C reflects (what radiosity and a path tracer
compute), and the highlight terms get the same Il_k. Triangles (meshes, polygons, boxes,
cylinders, cones and discs as the rasteriser tessellates them) are sampled uniformly by area;
a sphere seen from outside by the cone of directions it subtends (pbrt-v4 6.2.4), so no
sample is wasted on its far side.

Sides: an emitter emits from the sides radiosity meshes (radiosity/mesh.py): the front of a
closed surface or of a one-sided material, both sides of an open two-sided one.

Samples: point k of a scrambled (0, 2)-sequence (van der Corput and Sobol's second
dimension, Kollig & Keller 2002, "Efficient multidimensional sampling"), so any power of two
is stratified in every elementary interval; the scramble is a hash of the shading point and
the emitter, so every accelerator, tile and worker draws the same samples at the same point.

Tables (scene/layout.py):

    S_EMIT     (nt, L.EMIT_N)      the emitters' triangles, each emitter's rows together
    S_EMITTERS (ne, L.EMITTERS_N)  one row an emitter
"""

from __future__ import annotations

import math

import numpy as np

from scanray._jit import jit
from scanray.raytrace.samples import float_key, hash_uniform
from scanray.scene import layout as L


def emitter_tables(packed) -> tuple[np.ndarray, np.ndarray]:
    """(S_EMIT, S_EMITTERS) of ``packed`` (a scene.pack.PackedScene): one emitter per scene
    object whose material emits; spheres analytic, everything else as triangles."""
    S = packed.arrays
    M = S[L.S_MAT]
    emits = (M[:, L.MAT_EMISSION:L.MAT_EMISSION + 3] > 0).any(axis=1)
    pid_emits = emits[S[L.S_PRIM_MAT]] & (S[L.S_PRIM_KIND] != L.PLANE)
    if not pid_emits.any():
        return np.zeros((0, L.EMIT_N)), np.zeros((0, L.EMITTERS_N))
    from scanray.raster.tessellate import tessellate

    centre = 0.5 * (packed.bounds[0] + packed.bounds[1])
    kinds = S[L.S_PRIM_KIND]
    tri_only = pid_emits & (kinds != L.SPHERE)
    soup = tessellate(packed, centre, 4, cull=False, only=tri_only)
    T, tpid = soup.P, soup.PID
    e1 = T[:, 3:6] - T[:, 0:3]
    e2 = T[:, 6:9] - T[:, 0:3]
    c = np.cross(e1, e2)
    twice = np.linalg.norm(c, axis=1)
    keep = twice > 0
    T, tpid, e1, e2, c, twice = T[keep], tpid[keep], e1[keep], e2[keep], c[keep], twice[keep]
    obj = S[L.S_PRIM_OBJ][tpid]
    order = np.argsort(obj, kind="stable")
    T, tpid, e1, e2, c, twice, obj = (a[order] for a in (T, tpid, e1, e2, c, twice, obj))
    rows, emit = [], []
    objs, first = np.unique(obj, return_index=True)
    bounds = list(first) + [len(obj)]
    for j, o in enumerate(objs):
        a, b = bounds[j], bounds[j + 1]
        area = 0.5 * twice[a:b]
        total = float(area.sum())
        pid = int(tpid[a])
        mi = int(S[L.S_PRIM_MAT][pid])
        closed = bool(S[L.S_PRIM_FLAGS][pid] & L.FLAG_CLOSED)
        two = (not closed) and M[mi, L.MAT_TWO_SIDED] != 0
        tab = np.zeros((b - a, L.EMIT_N))
        tab[:, L.EMIT_V0:L.EMIT_V0 + 3] = T[a:b, 0:3]
        tab[:, L.EMIT_E1:L.EMIT_E1 + 3] = e1[a:b]
        tab[:, L.EMIT_E2:L.EMIT_E2 + 3] = e2[a:b]
        tab[:, L.EMIT_NORMAL:L.EMIT_NORMAL + 3] = c[a:b] / twice[a:b, None]
        cdf = np.cumsum(area) / total
        cdf[-1] = 1.0
        tab[:, L.EMIT_CDF] = cdf
        row = np.zeros(L.EMITTERS_N)
        row[L.EMITTER_FIRST] = sum(len(r) for r in rows)
        row[L.EMITTER_COUNT] = b - a
        row[L.EMITTER_AREA] = total
        row[L.EMITTER_RADIANCE:L.EMITTER_RADIANCE + 3] = M[mi, L.MAT_EMISSION:L.MAT_EMISSION + 3]
        row[L.EMITTER_TWO_SIDED] = 1.0 if two else 0.0
        row[L.EMITTER_OBJ] = o
        cen = (T[a:b, 0:3] + T[a:b, 3:6] + T[a:b, 6:9]) / 3.0
        row[L.EMITTER_CENTROID:L.EMITTER_CENTROID + 3] = (area[:, None] * cen).sum(0) / total
        if not two and not closed:
            nm = (c[a:b] * 0.5).sum(0)
            ln = np.linalg.norm(nm)
            if ln > 0.5 * total:  # nearly flat: a cosine lobe about this normal
                row[L.EMITTER_MEAN_NORMAL:L.EMITTER_MEAN_NORMAL + 3] = nm / ln
        rows.append(tab)
        emit.append(row)
    for pid in np.flatnonzero(pid_emits & (kinds == L.SPHERE)):
        cx, cy, cz, r = S[L.S_SPH][S[L.S_PRIM_REF][pid]]
        mi = int(S[L.S_PRIM_MAT][pid])
        row = np.zeros(L.EMITTERS_N)
        row[L.EMITTER_FIRST] = sum(len(t) for t in rows)
        row[L.EMITTER_AREA] = 4.0 * math.pi * r * r
        row[L.EMITTER_RADIANCE:L.EMITTER_RADIANCE + 3] = M[mi, L.MAT_EMISSION:L.MAT_EMISSION + 3]
        row[L.EMITTER_SPHERE] = 1.0
        row[L.EMITTER_CENTER:L.EMITTER_CENTER + 3] = (cx, cy, cz)
        row[L.EMITTER_RADIUS] = r
        row[L.EMITTER_OBJ] = S[L.S_PRIM_OBJ][pid]
        row[L.EMITTER_CENTROID:L.EMITTER_CENTROID + 3] = (cx, cy, cz)
        emit.append(row)
    tri = np.concatenate(rows) if rows else np.zeros((0, L.EMIT_N))
    return np.ascontiguousarray(tri), np.ascontiguousarray(np.array(emit))


def with_centroid_lights(packed):
    """``packed`` with each emitter's :func:`centroid_lights` row after its lights (the
    rasteriser's light table); ``packed`` itself when nothing emits."""
    S = packed.arrays
    if not len(S[L.S_EMITTERS]):
        return packed
    import dataclasses

    size = float(np.linalg.norm(packed.bounds[1] - packed.bounds[0]))
    arrays = list(S)
    arrays[L.S_LIGHTS] = np.ascontiguousarray(
        np.concatenate([S[L.S_LIGHTS], centroid_lights(S, max(size, 1e-9))]))
    return dataclasses.replace(packed, arrays=tuple(arrays))


def centroid_lights(S: tuple, size: float) -> np.ndarray:
    """The rasteriser's stand-in for each emitter: a point light at its centroid (stepped a
    thousandth of the scene's size off a flat emitter, to its lit side) of intensity
    Le A / pi with inverse-square falloff, and for a flat one-sided emitter a cosine lobe
    about its normal: far from the emitter, the light the area sampling above gives."""
    E = S[L.S_EMITTERS]
    rows = np.zeros((len(E), L.LIGHT_N))
    for i, e in enumerate(E):
        nrm = e[L.EMITTER_MEAN_NORMAL:L.EMITTER_MEAN_NORMAL + 3]
        rows[i, L.LIGHT_KIND] = L.LIGHT_POINT
        rows[i, L.LIGHT_POS:L.LIGHT_POS + 3] = e[L.EMITTER_CENTROID:L.EMITTER_CENTROID + 3] \
            + 1e-3 * size * nrm
        rows[i, L.LIGHT_DIR:L.LIGHT_DIR + 3] = nrm
        rows[i, L.LIGHT_LOBE] = 1.0 if nrm.any() else 0.0
        rows[i, L.LIGHT_COLOR:L.LIGHT_COLOR + 3] = \
            e[L.EMITTER_RADIANCE:L.EMITTER_RADIANCE + 3] * e[L.EMITTER_AREA] / math.pi
        rows[i, L.LIGHT_FALLOFF] = 1.0
    return rows


@jit
def _van_der_corput(i, scramble):
    """Radical inverse of i in base 2 (its 32 bits reversed), XOR-scrambled, in [0, 1)."""
    r = 0
    x = i
    for _ in range(32):
        r = (r << 1) | (x & 1)
        x >>= 1
    return ((r ^ scramble) & 0xFFFFFFFF) * (1.0 / 4294967296.0)


@jit
def _sobol2(i, scramble):
    """Sobol's second dimension of point i (generator matrix: Pascal's triangle mod 2),
    XOR-scrambled, in [0, 1)."""
    r = scramble
    v = 1 << 31
    k = i
    while k:
        if k & 1:
            r ^= v
        k >>= 1
        v ^= v >> 1
    return (r & 0xFFFFFFFF) * (1.0 / 4294967296.0)


@jit
def scramble_keys(p, e):
    """Two 32-bit scrambles for emitter e's samples at the point p."""
    a = float_key(p[0])
    b = float_key(p[1]) ^ (float_key(p[2]) * 31)
    s1 = int(hash_uniform(a, b, 2 * e, 7) * 4294967296.0)
    s2 = int(hash_uniform(a, b, 2 * e + 1, 7) * 4294967296.0)
    return s1, s2


@jit
def sample_emitter(S, e, k, n, s1, s2, p):
    """Sample k of n on emitter e, seen from p: (unit vector l from p toward it, distance,
    Il scale = 1 / (pi n pdf)); the scale is 0 when the sample faces away from p."""
    E = S[L.S_EMITTERS][e]
    u1 = _van_der_corput(k, s1)
    u2 = _sobol2(k, s2)
    if E[L.EMITTER_SPHERE] > 0.0:
        return _sample_sphere(E, u1, u2, n, p)
    T = S[L.S_EMIT]
    # the triangle: the first whose cumulative area passes u1 (binary search)
    lo = int(E[L.EMITTER_FIRST])
    hi = lo + int(E[L.EMITTER_COUNT]) - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if T[mid, L.EMIT_CDF] < u1:
            lo = mid + 1
        else:
            hi = mid
    prev = T[lo - 1, L.EMIT_CDF] if lo > int(E[L.EMITTER_FIRST]) else 0.0
    w = T[lo, L.EMIT_CDF] - prev
    u1 = min(max((u1 - prev) / w, 0.0), 1.0) if w > 0.0 else 0.5
    # a uniform point of the triangle (Shirley's square-to-triangle map)
    su = math.sqrt(u1)
    a = su * (1.0 - u2)
    b = su * u2
    y0 = T[lo, L.EMIT_V0] + a * T[lo, L.EMIT_E1] + b * T[lo, L.EMIT_E2]
    y1 = T[lo, L.EMIT_V0 + 1] + a * T[lo, L.EMIT_E1 + 1] + b * T[lo, L.EMIT_E2 + 1]
    y2 = T[lo, L.EMIT_V0 + 2] + a * T[lo, L.EMIT_E1 + 2] + b * T[lo, L.EMIT_E2 + 2]
    lx = y0 - p[0]
    ly = y1 - p[1]
    lz = y2 - p[2]
    d2 = lx * lx + ly * ly + lz * lz
    if d2 <= 0.0:
        return (0.0, 0.0, 0.0), 0.0, 0.0
    dist = math.sqrt(d2)
    lx /= dist
    ly /= dist
    lz /= dist
    cos_l = -(lx * T[lo, L.EMIT_NORMAL] + ly * T[lo, L.EMIT_NORMAL + 1]
              + lz * T[lo, L.EMIT_NORMAL + 2])
    if E[L.EMITTER_TWO_SIDED] > 0.0:
        cos_l = abs(cos_l)
    if cos_l <= 0.0:
        return (lx, ly, lz), dist, 0.0
    return (lx, ly, lz), dist, E[L.EMITTER_AREA] * cos_l / (math.pi * n * d2)


@jit
def _sample_sphere(E, u1, u2, n, p):
    """A direction in the cone the sphere subtends at p, uniform in solid angle."""
    cx = E[L.EMITTER_CENTER] - p[0]
    cy = E[L.EMITTER_CENTER + 1] - p[1]
    cz = E[L.EMITTER_CENTER + 2] - p[2]
    r = E[L.EMITTER_RADIUS]
    dc2 = cx * cx + cy * cy + cz * cz
    if dc2 <= r * r:
        return (0.0, 0.0, 0.0), 0.0, 0.0  # inside: a sphere emits outward only
    dc = math.sqrt(dc2)
    wx = cx / dc
    wy = cy / dc
    wz = cz / dc
    sin2max = r * r / dc2
    cos_max = math.sqrt(max(0.0, 1.0 - sin2max))
    one_minus = sin2max / (1.0 + cos_max)  # 1 - cos_max without cancellation
    cos_t = 1.0 - u1 * one_minus
    sin_t = math.sqrt(max(0.0, 1.0 - cos_t * cos_t))
    phi = 2.0 * math.pi * u2
    # a frame about w (Duff et al. 2017, "Building an orthonormal basis, revisited")
    sgn = 1.0 if wz >= 0.0 else -1.0
    aa = -1.0 / (sgn + wz)
    bb = wx * wy * aa
    ux, uy, uz = 1.0 + sgn * wx * wx * aa, sgn * bb, -sgn * wx
    vx, vy, vz = bb, sgn + wy * wy * aa, -wy
    cp = math.cos(phi) * sin_t
    sp = math.sin(phi) * sin_t
    lx = cp * ux + sp * vx + cos_t * wx
    ly = cp * uy + sp * vy + cos_t * wy
    lz = cp * uz + sp * vz + cos_t * wz
    # distance to the near side of the sphere along l
    disc = r * r - dc2 * (1.0 - cos_t * cos_t)
    dist = dc * cos_t - math.sqrt(max(0.0, disc))
    # pdf = 1 / (2 pi (1 - cos_max)) per steradian
    return (lx, ly, lz), dist, 2.0 * one_minus / n
