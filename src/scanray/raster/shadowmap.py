"""Shadow z-buffers (Williams 1978, "Casting curved shadows on curved surfaces").

A shadow map is a camera attached to the light, drawn by the same depth-only rasteriser as
the view (raster/draw.py): a directional light gets one orthographic map fitted to the
bounds of the scene's bounded objects (anything that can cast onto a receiver projects into
it along the light), a point light a cube of six 90-degree perspective faces. Only opaque
primitives (kt == 0) are drawn into the maps: transmissive ones cast no shadow here.

The shading pass maps each visible point p into the light's view and compares its distance
along the light's view axis, d_p, with the stored one, d_s:

    lit  iff  d_p - bias <= d_s,
    bias = texel * (shadow_bias + shadow_slope_bias * tan(a) * (1 + r))

``texel`` is the world size of one map texel at p, ``a`` the angle between the geometric
normal and the light, ``r`` the PCF radius. Acne -- a surface shadowing itself because
each texel stores one depth for a patch that slopes away from it by up to one texel times
tan(a) -- is what the slope term cures; the constant term covers float32 depth rounding and
the tessellation. Too much bias detaches shadows from their casters (peter-panning).
Percentage-closer filtering (Reeves, Salesin & Cook 1987) averages the comparison over a
pcf x pcf block of texels, which softens the texel staircase on shadow edges.

Cube faces are filtered within their face (the block is clamped at a face's border).

PCF bounds (:func:`pcf_bounds`): per 2 x 2 texels, the smallest and largest key any of
their PCF blocks reads. A lookup whose threshold is at or above the largest is lit by
every tap, one below the smallest by none, so most lookups -- wholly lit or wholly in
shadow -- read one (min, max) pair instead of (2r + 1)^2 texels, with the same result.
They depend on the maps and the PCF radius only and are kept with the maps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import prange

from scanray import camera as cm
from scanray._jit import jit
from scanray.raster.draw import draw, scratch
from scanray.raster.transform import clip_from_world, orthographic
from scanray.scene import layout as L
from scanray.scene.model import Camera
from scanray.tolerances import RASTER_NEAR_REL, SHADOW_MAX_SLOPE

# columns of the per-light info row
SI_KIND = 0  # -1: no map (shadows off), else LIGHT_POINT | LIGHT_DIRECTIONAL
SI_FACE = 1  # first face in the map stack
SI_NEAR = 2  # orthographic near and far distances along the light (directional)
SI_FAR = 3
SI_TEXEL = 4  # directional: world size of a texel
SI_UVK = 5  # directional: 3 x 4 affine map world -> (u, v) in texels and the key (-z_ndc)
SI_N = SI_UVK + 12

# cube faces: major axis and sign, in the order +x, -x, +y, -y, +z, -z
_CUBE_AXES = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
                      dtype=np.float64)
_CUBE_UPS = np.array([[0, 1, 0], [0, 1, 0], [0, 0, 1], [0, 0, -1], [0, 1, 0], [0, 1, 0]],
                     dtype=np.float64)


@dataclass
class ShadowMaps:
    """Every light's maps as one stack, for the kernels.

    maps : (nf, N, N) float32 depth keys (1/w for cube faces, -z_ndc for orthographic maps),
           -inf where no caster was drawn
    mats : (nf, 4, 4) float64 clip_from_world of each face
    info : (nl, SI_N) float64 per light (SI_* columns)
    """

    maps: np.ndarray
    mats: np.ndarray
    info: np.ndarray
    stats: dict

    @property
    def nbytes(self) -> int:
        return int(self.maps.nbytes)


def scene_extent(bounds: np.ndarray, eye: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre and radius of the bounded objects (the eye when there are none)."""
    lo, hi = bounds
    if not np.any(hi > lo):
        return np.asarray(eye, dtype=np.float64), 1.0
    c = (lo + hi) / 2
    return c, max(float(np.linalg.norm(hi - lo)) / 2, 1e-9)


def _directional_matrix(d: np.ndarray, centre: np.ndarray, radius: float):
    """clip_from_world of the orthographic map looking along d, fitted to the sphere
    (centre, radius); its depth range reaches 4 radii towards the light, so planes above
    the objects are caught as casters too. Returns (matrix, near, far, half-size)."""
    up = (0.0, 1.0, 0.0) if abs(d[1]) < 0.9 else (1.0, 0.0, 0.0)
    back = 5.0 * radius
    eye = centre - back * d
    cam = Camera(position=tuple(eye), look_at=tuple(centre), up=up, width=1, height=1)
    near, far = back - 4.0 * radius, back + radius
    m = clip_from_world(cm.camera_from_world(cam), orthographic(radius, radius, near, far))
    return m, near, far, radius


def _cube_matrices(p: np.ndarray, near: float, far: float, n: int) -> np.ndarray:
    mats = np.empty((6, 4, 4))
    for f in range(6):
        cam = Camera(position=tuple(p), look_at=tuple(p + _CUBE_AXES[f]),
                     up=tuple(_CUBE_UPS[f]), fov=90.0, width=n, height=n)
        mats[f] = clip_from_world(cm.camera_from_world(cam), cm.clip_from_camera(cam, near, far))
    return mats


def build_shadow_maps(soup, packed, eye: np.ndarray, size: int, enabled: bool,
                      cull: bool, tile: int, far: float, ws: dict | None = None) -> ShadowMaps:
    """Draw every light's shadow map(s) (depth only, opaque casters).

    ws : scratch kept between frames (raster/draw.py :func:`scratch`); the map stack is then
    reused too, and valid until the next call with the same ``ws``."""
    S = packed.arrays
    lights = S[L.S_LIGHTS]
    nl = len(lights)
    info = np.zeros((max(nl, 1), SI_N))
    info[:, SI_KIND] = -1
    mats, faces_all = [], []
    stats = {"shadow_maps": 0, "shadow_fragments": 0, "shadow_triangles_drawn": 0,
             "t_shadow_raster": 0.0}
    centre, radius = scene_extent(packed.bounds, eye)
    size_all = max(radius, float(np.linalg.norm(np.asarray(eye) - centre)))
    cast = soup.CAST
    for i in range(nl if enabled else 0):
        kind = int(lights[i, L.LIGHT_KIND])
        info[i, SI_KIND] = kind
        info[i, SI_FACE] = len(mats)
        if kind == L.LIGHT_DIRECTIONAL:
            d = lights[i, L.LIGHT_DIR:L.LIGHT_DIR + 3]
            m, near, fr, half = _directional_matrix(d, centre, radius)
            info[i, SI_NEAR], info[i, SI_FAR] = near, fr
            info[i, SI_TEXEL] = 2.0 * half / size
            # u = (x_ndc + 1) N / 2, v = (1 - y_ndc) N / 2, key = -z_ndc (w = 1)
            uvk = np.stack([0.5 * size * m[0], -0.5 * size * m[1], -m[2]])
            uvk[0, 3] += 0.5 * size
            uvk[1, 3] += 0.5 * size
            info[i, SI_UVK:SI_UVK + 12] = uvk.ravel()
            faces = [(m, False)]
        else:
            p = lights[i, L.LIGHT_POS:L.LIGHT_POS + 3]
            near = RASTER_NEAR_REL * (size_all + float(np.linalg.norm(p - centre)))
            faces = [(m, True) for m in _cube_matrices(p, near, far, size)]
        for m, persp in faces:
            mats.append(m)
            faces_all.append(persp)
    if faces_all:
        stack = scratch(ws, "maps", (len(faces_all), size, size), np.float32)
        mstack = np.ascontiguousarray(np.stack(mats))
        pws = None if ws is None else ws.setdefault("pass", {})
        for f, persp in enumerate(faces_all):
            ps = draw(soup, mstack[f], size, size, persp, cast, cull=cull, tile=tile,
                      depth_only=True, ws=pws, zbuf=stack[f])
            stats["shadow_maps"] += 1
            stats["shadow_fragments"] += ps.stats["fragments"]
            stats["shadow_triangles_drawn"] += ps.stats["triangles_drawn"]
            stats["t_shadow_raster"] += sum(ps.stats[k] for k in
                                            ("t_transform", "t_setup", "t_bin", "t_raster"))
    else:
        stack = np.full((1, 1, 1), -np.inf, np.float32)
        mstack = np.zeros((1, 4, 4))
    sm = ShadowMaps(stack, mstack, info, stats)
    stats["shadow_map_bytes"] = sm.nbytes if faces_all else 0
    return sm


def pcf_bounds(maps: np.ndarray, r: int) -> np.ndarray:
    """The PCF bounds of a map stack (:func:`pcf`): (nf, ceil(N / B), ceil(N / B), 2) float32
    min and max key over the (2r + 1)^2 blocks of every texel of each B x B block
    (B = 2^BOUNDS_SHIFT); a (1, 1, 1, 2) dummy without filtering (r = 0), where one tap
    is as cheap as the bounds. Depends on the maps and r only: made once, kept with them."""
    if r == 0:
        return np.zeros((1, 1, 1, 2), np.float32)
    nb = -(-maps.shape[1] // (1 << BOUNDS_SHIFT))
    out = np.empty((maps.shape[0], nb, nb, 2), np.float32)
    block_bounds(maps, r, out)
    return out


#: PCF bounds are kept per 2^BOUNDS_SHIFT x 2^BOUNDS_SHIFT texels: half the maps' memory as
#: (min, max) pairs; per texel they took 4x that and ran no faster, per 4 x 4 the
#: wider windows left more lookups undecided (measured on the bunny's cube map)
BOUNDS_SHIFT = 1


@jit(parallel=True)
def block_bounds(maps, r, out):
    """out[f, by, bx] = (min, max) of face f's keys over the texels that the (2r + 1)^2 PCF
    block of any texel of block (bx, by) reads, clamped to the map as :func:`_tap` clamps."""
    nf = maps.shape[0]
    N = maps.shape[1]
    nb = out.shape[1]
    bs = 1 << BOUNDS_SHIFT
    for j in prange(nf * nb):
        f = j // nb
        by = j % nb
        y0 = max(by * bs - r, 0)
        y1 = min(by * bs + bs - 1 + r, N - 1)
        for bx in range(nb):
            x0 = max(bx * bs - r, 0)
            x1 = min(bx * bs + bs - 1 + r, N - 1)
            lo = maps[f, y0, x0]
            hi = lo
            for yy in range(y0, y1 + 1):
                for xx in range(x0, x1 + 1):
                    k = maps[f, yy, xx]
                    lo = min(lo, k)
                    hi = max(hi, k)
            out[f, by, bx, 0] = lo
            out[f, by, bx, 1] = hi


@jit(inline="always")
def cube_face(dx, dy, dz):
    """Face (0..5: +x, -x, +y, -y, +z, -z) of direction (dx, dy, dz) and |major component|
    (ties to x, then y). Written with selects, no branches, so that loops over many points
    vectorise (raster/shade.py's point-light lanes)."""
    ax, ay, az = abs(dx), abs(dy), abs(dz)
    xm = (ax >= ay) & (ax >= az)
    ym = (~xm) & (ay >= az)
    fx = 0 if dx > 0 else 1
    fy = 2 if dy > 0 else 3
    fz = 4 if dz > 0 else 5
    return (fx if xm else (fy if ym else fz)), (ax if xm else (ay if ym else az))


@jit(inline="always")
def bias_texels(ng, lx, ly, lz, bias, slope, r):
    """The bias in texels, ``shadow_bias + shadow_slope_bias * tan(a) * (1 + r)``, for unit
    geometric normal ng and unit direction (lx, ly, lz) to the light; tan(a) is capped at
    SHADOW_MAX_SLOPE (grazing light). A select, not a branch (see :func:`cube_face`)."""
    cosa = abs(ng[0] * lx + ng[1] * ly + ng[2] * lz)
    t = min(math.sqrt(max(1.0 - cosa * cosa, 0.0)) / cosa, SHADOW_MAX_SLOPE)
    tana = t if cosa * SHADOW_MAX_SLOPE > 1.0 else SHADOW_MAX_SLOPE
    return bias + slope * tana * (1.0 + r)


@jit(parallel=True)
def directional_bias(NG, lights, info, bias, slope, r, KB):
    """KB : (nt, nl) float64 out: for each soup triangle and directional light with a map,
    its bias as a depth-key offset (``2 texel bias_texels / (far - near)``: the orthographic
    key is -z_ndc); 0 for other lights. The geometric normal and a directional light's
    direction are constant over a triangle, so this is done once a triangle, not a pixel."""
    for s in prange(NG.shape[0]):
        ng = (NG[s, 0], NG[s, 1], NG[s, 2])
        for li in range(KB.shape[1]):
            KB[s, li] = 0.0
            if int(info[li, SI_KIND]) == L.LIGHT_DIRECTIONAL:
                kb = bias_texels(ng, -lights[li, L.LIGHT_DIR], -lights[li, L.LIGHT_DIR + 1],
                                 -lights[li, L.LIGHT_DIR + 2], bias, slope, r)
                KB[s, li] = (2.0 * info[li, SI_TEXEL] * kb
                             / (info[li, SI_FAR] - info[li, SI_NEAR]))


@jit(inline="always")
def _tap(mf, iu, iv, kt):
    """1 if texel (iu, iv) of map ``mf``, clamped to the map (edge texels repeat), has a key
    <= kt (lit), else 0."""
    N = mf.shape[0]
    return 1 if mf[min(max(iv, 0), N - 1), min(max(iu, 0), N - 1)] <= kt else 0


@jit(inline="always")
def _lit_fraction(u, v, lit, r, N):
    """The PCF result from ``lit`` of the (2r + 1)^2 taps: 1 outside the map (nothing drawn
    there casts onto the point)."""
    taps = (2 * r + 1) * (2 * r + 1)
    if not (u >= 0.0 and u < N and v >= 0.0 and v < N) or lit == taps:
        return 1.0
    return lit * (1.0 / taps)  # a loop-invariant reciprocal, not a division a pixel


@jit(inline="always")
def pcf_taps(mf, u, v, kt, r):
    """Fraction of the (2r + 1)^2 texels of map ``mf`` ((N, N) float32) around texel
    coordinates (u, v) whose key is <= kt (lit); 1 outside the map, where nothing drawn can
    cast onto the point. At the border the block is clamped (its edge texels repeat)."""
    N = mf.shape[0]
    if not (u >= 0.0 and u < N and v >= 0.0 and v < N):
        return 1.0
    iu = int(u)
    iv = int(v)
    lit = 0
    for y in range(iv - r, iv + r + 1):
        for x in range(iu - r, iu + r + 1):
            lit += _tap(mf, x, y, kt)
    return _lit_fraction(u, v, lit, r, N)


@jit(inline="always")
def pcf(mf, bf, u, v, kt, r):
    """:func:`pcf_taps`, answered from the bounds ``bf`` (the map's :func:`pcf_bounds`) where
    they decide it: a threshold at or above the block's largest key lights every tap (1),
    one below its smallest lights none (0). On a shadow map most points are wholly lit or
    wholly shadowed, so most lookups read one pair instead of (2r + 1)^2 texels."""
    N = mf.shape[0]
    if r > 0 and u >= 0.0 and u < N and v >= 0.0 and v < N:
        b = bf[int(v) >> BOUNDS_SHIFT, int(u) >> BOUNDS_SHIFT]
        if b[1] <= kt:
            return 1.0
        if b[0] > kt:
            return 0.0
    return pcf_taps(mf, u, v, kt, r)


@jit(inline="always")
def pcf_lanes(mf, B, ou, ov, okt, of, olit, m, r):
    """:func:`pcf_taps` of m points at once, in lanes of the buffer B (offsets ou, ov, okt:
    u, v, kt; of: in, > 0 where to look up, out the fraction (0 where it was 0); olit:
    scratch). The loop over the points is innermost."""
    N = mf.shape[0]
    for k in range(m):
        B[olit + k] = 0.0
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            for k in range(m):
                # int() of a point outside the map is clamped by _tap, then discarded
                B[olit + k] += _tap(mf, int(B[ou + k]) + dx, int(B[ov + k]) + dy, B[okt + k])
    for k in range(m):
        f = _lit_fraction(B[ou + k], B[ov + k], B[olit + k], r, N)
        B[of + k] = f if B[of + k] > 0.0 else 0.0


@jit(inline="always")
def directional_texel(row, p):
    """(u, v) texel coordinates and key (-z_ndc) of world point p in a directional light's
    orthographic map; ``row`` is the light's info row (its SI_UVK affine map)."""
    k = SI_UVK
    u = row[k] * p[0] + row[k + 1] * p[1] + row[k + 2] * p[2] + row[k + 3]
    v = row[k + 4] * p[0] + row[k + 5] * p[1] + row[k + 6] * p[2] + row[k + 7]
    key = row[k + 8] * p[0] + row[k + 9] * p[1] + row[k + 10] * p[2] + row[k + 11]
    return u, v, key


@jit(inline="always")
def visibility_directional(mf, bf, row, p, kbd, r):
    """:func:`pcf` of a directional light's orthographic map ``mf`` (bounds ``bf``) at world
    point p; ``row`` is the light's info row, ``kbd`` its bias as a key offset
    (:func:`directional_bias`): lit iff key <= -z_ndc(p) + kbd."""
    u, v, key = directional_texel(row, p)
    return pcf(mf, bf, u, v, key + kbd, r)


@jit(inline="always")
def face_texel(m, p, N):
    """(u, v) texel coordinates of world point p on the cube face whose clip_from_world is
    m ((4, 4)), N texels a side."""
    cx = m[0, 0] * p[0] + m[0, 1] * p[1] + m[0, 2] * p[2] + m[0, 3]
    cy = m[1, 0] * p[0] + m[1, 1] * p[1] + m[1, 2] * p[2] + m[1, 3]
    cw = m[3, 0] * p[0] + m[3, 1] * p[1] + m[3, 2] * p[2] + m[3, 3]
    iw = 1.0 / cw
    return (cx * iw + 1.0) * 0.5 * N, (1.0 - cy * iw) * 0.5 * N


@jit(inline="always")
def point_threshold(dmaj, idist, dx, dy, dz, ng, N, bias, slope, r):
    """The key threshold of a point at (dx, dy, dz) from a point light, 1 / |that| = idist,
    major component dmaj (:func:`cube_face`): lit iff 1 / key <= d_p - bias, a
    90-degree face's texel being 2 d / N at distance d."""
    kb = bias_texels(ng, -dx * idist, -dy * idist, -dz * idist, bias, slope, r)
    e = dmaj - 2.0 * dmaj / N * kb
    return 1.0 / e if e > 0.0 else np.inf


@jit(inline="always")
def visibility_point(maps, bounds, mats, first, light, p, ng, bias, slope, r):
    """:func:`pcf` of a point light's cube (faces ``first`` .. ``first + 5``) at world
    point p: the face is the major axis of p - light."""
    N = maps.shape[1]
    dx = p[0] - light[L.LIGHT_POS]
    dy = p[1] - light[L.LIGHT_POS + 1]
    dz = p[2] - light[L.LIGHT_POS + 2]
    f, dmaj = cube_face(dx, dy, dz)
    face = first + f
    u, v = face_texel(mats[face], p, N)
    idist = 1.0 / math.sqrt(dx * dx + dy * dy + dz * dz)
    kt = point_threshold(dmaj, idist, dx, dy, dz, ng, N, bias, slope, r)
    return pcf(maps[face], bounds[face], u, v, kt, r)


@jit(inline="always")
def visibility(maps, bounds, mats, info, li, light, p, ng, bias, slope, r, kbd):
    """Fraction in [0, 1] of the PCF block that sees light ``li`` from world point p.

    light : (LIGHT_N,) float64 light row;  ng : unit geometric normal at p;
    bounds : the maps' :func:`pcf_bounds`;
    bias, slope : shadow_bias, shadow_slope_bias in texels;  r : PCF radius (pcf // 2);
    kbd : a directional light's bias as a key offset (:func:`directional_bias`).

    Inlined into the shading loop (one call a pixel and light). The test ``d_p - bias <=
    d_s`` is turned once into a threshold on the stored key, so each PCF tap is one
    float32 load and one compare: ``d_s`` is decreasing in the key (orthographic: ``d_s =
    near + (1 - key) (far - near) / 2``, so the test reads ``key <= -z_ndc(p) + kbd``;
    perspective: ``d_s = 1 / key``, key > 0), and an empty texel (-inf) is below every
    threshold (lit).

    Each kind of light has its own function, each ending in :func:`pcf`: merging the two
    kinds' texel coordinates into one lookup was measured 3x slower (60 against 18 ns a
    lookup on the bunny), the merged values defeating the compiler.
    """
    kind = int(info[li, SI_KIND])
    if kind == L.LIGHT_DIRECTIONAL:
        fi = int(info[li, SI_FACE])
        return visibility_directional(maps[fi], bounds[fi], info[li], p, kbd, r)
    if kind == L.LIGHT_POINT:
        return visibility_point(maps, bounds, mats, int(info[li, SI_FACE]), light, p, ng,
                                bias, slope, r)
    return 1.0
