"""Form factors by hemicube (Cohen & Greenberg 1985, "The hemi-cube: a radiosity solution for
complex environments"), drawn by scanray's own rasteriser.

A hemicube is half a cube around the shooter's centre x with its top face facing the normal
n: z-buffer renders of element ids, a 90-degree view up n and four half views sideways (the
upper half of a 90-degree frustum, above the horizon). Each is drawn by the rasteriser's own
stages, triangle by triangle -- ``raster.transform.transform_triangle`` (clip coordinates and
the trivial accept / reject), ``raster.setup.setup_triangle`` (near-plane clipping, snapping,
back-face culling, the depth plane) and ``raster.rasterize.fill_triangle`` (edge functions,
the top-left rule, the z-test) -- and its visibility buffer holds, in each pixel, the
element seen there (an item buffer). Back faces are culled, so an element is seen from its
lit side only.

One compiled call draws a whole hemicube (:func:`draw_hemicube`): the top face is drawn as
two halves, so the hemicube is six equal n x n/2 images (a prange: two threads would take
three each, but see HEMICUBE_THREADS); an element is sent only to the half faces whose
pyramid it meets (a test of its corners against each pyramid's four side planes, in the
shooter's frame), and not at all when it lies wholly on or below the shooter's plane or
faces away from the eye. The camera's view goes through ``raster.draw.draw`` (binning,
tiles), which a hemicube's 128 x 64 images do not need: there its Python stages cost more
than the drawing (docs/radiosity.md).

Delta form factors, the share of a pixel of area dA (faces at unit distance, 2 x 2 top face):

    top face, pixel centre (x, y, 1):          dF = dA / (pi (x^2 + y^2 + 1)^2)
    side face, pixel centre (x, z) on x = 1:   dF = z dA / (pi (y^2 + z^2 + 1)^2)

and F(x -> element j) is the sum of dF over the pixels that show j. The weights of a whole
hemicube sum to 1 up to the pixels' quadrature error; they are scaled to sum to exactly 1,
so a closed scene conserves the energy shot. The error shrinks with the resolution (tests).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from numba import prange

from scanray import camera as cm
from scanray._jit import jit
from scanray._stack import stack_f64, stack_i64
from scanray.raster.clip import MAX_CLIP_VERTS, clip_planes
from scanray.raster.rasterize import fill_triangle
from scanray.raster.setup import EXTRA_SLOTS, setup_triangle
from scanray.raster.tessellate import TriSoup
from scanray.raster.transform import REJECT, clip_from_world, transform_triangle
from scanray.scene.model import Camera

#: threads sharing a hemicube's six half faces (a prange). One: a hemicube is ~1 ms of work
#: (128^2, 5,152 elements), and on the shared 2-core development machine two OpenMP threads
#: took 3.2 ms of CPU and 5.0 ms of wall time a hemicube against 0.93 ms on one (their
#: spinning between shots competes with the shots; docs/radiosity.md)
HEMICUBE_THREADS = 1
#: the six half faces, each the upper half of a 90-degree view, as (look along, up) axes of
#: the shooter's frame (u, v, n) = 1, 2, 3, negative for the opposite direction: the top
#: face as two halves (up u: its rows y >= 0; up -u: the rows y <= 0, turned half a turn),
#: then the four sides
HALF_FACES = ((3, 1), (3, -1), (1, 3), (2, 3), (-1, 3), (-2, 3))
#: slots of setup triangles a half face needs at once: one triangle's clipped fan
SLOTS = 1 + EXTRA_SLOTS


def _axis(code: int) -> np.ndarray:
    a = np.zeros(3)
    a[abs(code) - 1] = math.copysign(1.0, code)
    return a


def _half_face_frames() -> np.ndarray:
    """(6, 3, 3): each half face's look, up and right (= look x up, the image's +x) axes
    in the shooter's frame."""
    out = np.zeros((6, 3, 3))
    for k, (d, up) in enumerate(HALF_FACES):
        out[k, 0], out[k, 1] = _axis(d), _axis(up)
        out[k, 2] = np.cross(out[k, 0], out[k, 1])
    return out


FRAMES = _half_face_frames()
#: (6, 4, 3) the side planes of each half face's pyramid through the eye, in the shooter's
#: frame, inside where plane . (p - eye) >= 0: look -+ right, up (the horizon), look - up
PYRAMIDS = np.stack([FRAMES[:, 0] - FRAMES[:, 2], FRAMES[:, 0] + FRAMES[:, 2], FRAMES[:, 1],
                     FRAMES[:, 0] - FRAMES[:, 1]], axis=1)


def delta_form_factors(n: int) -> tuple[np.ndarray, np.ndarray]:
    """(n, n) top-face and (n // 2, n) side-face weights, rows top to bottom as drawn
    (a side face's row 0 is next to the top face), together summing to 1."""
    c = -1.0 + (np.arange(n) + 0.5) * (2.0 / n)  # pixel centres on [-1, 1]
    da = (2.0 / n) ** 2
    x, y = np.meshgrid(c, c[::-1])
    top = da / (math.pi * (x * x + y * y + 1.0) ** 2)
    z = 1.0 - (np.arange(n // 2) + 0.5) / (n // 2)  # height above the horizon, row 0 highest
    xs, zs = np.meshgrid(c, z)
    side = zs * da / (math.pi * (xs * xs + zs * zs + 1.0) ** 2)
    total = top.sum() + 4.0 * side.sum()
    return top / total, side / total


def half_face_weights(n: int) -> np.ndarray:
    """(6, n // 2, n) delta form factors of the six half faces (HALF_FACES' order): the top
    face's upper rows twice (the lower half, turned half a turn, has the same weights by
    symmetry), then the side face's four times."""
    top, side = delta_form_factors(n)
    return np.ascontiguousarray(np.stack([top[:n // 2]] * 2 + [side] * 4))


def _frustum(near: float, far: float, bottom: float) -> np.ndarray:
    """glFrustum with left, right, top = -near, near, near and bottom = ``bottom`` * near:
    -1 gives the 90-degree top face, 0 the upper half of a side face."""
    m = np.zeros((4, 4))
    m[0, 0] = 1.0
    m[1, 1] = 2.0 / (1.0 - bottom)
    m[1, 2] = (1.0 + bottom) / (1.0 - bottom)
    m[2, 2] = -(far + near) / (far - near)
    m[2, 3] = -2.0 * far * near / (far - near)
    m[3, 2] = -1.0
    return m


def shooter_frame(n: np.ndarray) -> np.ndarray:
    """(3, 3) rows u, v, n of :func:`tangent_frame`, in scalar arithmetic (once a shot:
    numpy's cross products cost more than the rest of a shot's Python)."""
    nx, ny, nz = float(n[0]), float(n[1]), float(n[2])
    # u = n x a, a = x (or y when n is near x), normalised; v = n x u
    if abs(nx) < 0.9:
        ux, uy, uz = 0.0, nz, -ny
    else:
        ux, uy, uz = -nz, 0.0, nx
    s = 1.0 / math.sqrt(ux * ux + uy * uy + uz * uz)
    ux, uy, uz = ux * s, uy * s, uz * s
    return np.array([[ux, uy, uz],
                     [ny * uz - nz * uy, nz * ux - nx * uz, nx * uy - ny * ux],
                     [nx, ny, nz]])


def tangent_frame(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors (u, v) with (u, v, n) right-handed and orthonormal."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, a)
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


def face_matrices(x: np.ndarray, n: np.ndarray, near: float, far: float) -> list[np.ndarray]:
    """clip_from_world of the five faces: top (looking along n), then the sides looking
    along u, v, -u, -v with n up (the scene camera's matrices; :func:`half_face_matrices`
    gives the same views as drawn)."""
    u, v = tangent_frame(n)
    views = [(n, u, -1.0)] + [(d, n, 0.0) for d in (u, v, -u, -v)]
    out = []
    for d, up, bottom in views:
        cam = Camera(position=tuple(x), look_at=tuple(x + d), up=tuple(up))
        out.append(clip_from_world(cm.camera_from_world(cam), _frustum(near, far, bottom)))
    return out


def half_face_matrices(eye: np.ndarray, R: np.ndarray, near: float, far: float) -> np.ndarray:
    """(6, 4, 4) clip_from_world of the half faces for an eye at ``eye`` whose frame has
    rows ``R`` = (u, v, n): a camera at the eye looking along each face's look axis with its
    up axis up (camera.camera_from_world), through the upper half of a 90-degree frustum."""
    W = FRAMES @ R  # (6, 3 axes, xyz) in world space
    V = np.zeros((6, 4, 4))
    V[:, 0, :3], V[:, 1, :3], V[:, 2, :3] = W[:, 2], W[:, 1], -W[:, 0]
    V[:, :3, 3] = -V[:, :3, :3] @ eye
    V[:, 3, 3] = 1.0
    return np.ascontiguousarray(_frustum(near, far, 0.0) @ V)


#: float64 scratch of a half face: C (3, 4), K, ZP (SLOTS, 3), QP (1, 3, 3), vout, va
#: (MAX_CLIP_VERTS, 4), bout, ba (MAX_CLIP_VERTS, 3), tv (3, 4), tb (3, 3)
WS_F = 12 + 6 * SLOTS + 9 + 14 * MAX_CLIP_VERTS + 21
#: int64 scratch: X, Y (SLOTS, 3), SRC (SLOTS,), BB (SLOTS, 4)
WS_I = 11 * SLOTS


@jit
def draw_half_face(P, mask, f, M, planes, pix, zbuf, ids):
    """Draw the elements whose bit ``f`` is set in ``mask`` through ``M`` (clip_from_world)
    into ``zbuf`` / ``ids`` ((rows, n) float32 / int32: cleared here; ids gets the element
    seen, -1 for none). The setup slots and clipping workspace live on this call's machine
    stack: two threads drawing two faces share no cache line."""
    rows = zbuf.shape[0]
    n = zbuf.shape[1]
    wf = stack_f64(WS_F)
    wi = stack_i64(WS_I)
    C = wf[0:12].reshape((3, 4))
    K = wf[12:12 + 3 * SLOTS].reshape((SLOTS, 3))
    o = 12 + 3 * SLOTS
    ZP = wf[o:o + 3 * SLOTS].reshape((SLOTS, 3))
    o += 3 * SLOTS
    QP = wf[o:o + 9].reshape((1, 3, 3))  # unused: an item buffer needs no barycentrics
    o += 9
    vout = wf[o:o + 4 * MAX_CLIP_VERTS].reshape((MAX_CLIP_VERTS, 4))
    o += 4 * MAX_CLIP_VERTS
    va = wf[o:o + 4 * MAX_CLIP_VERTS].reshape((MAX_CLIP_VERTS, 4))
    o += 4 * MAX_CLIP_VERTS
    bout = wf[o:o + 3 * MAX_CLIP_VERTS].reshape((MAX_CLIP_VERTS, 3))
    o += 3 * MAX_CLIP_VERTS
    ba = wf[o:o + 3 * MAX_CLIP_VERTS].reshape((MAX_CLIP_VERTS, 3))
    o += 3 * MAX_CLIP_VERTS
    tv = wf[o:o + 12].reshape((3, 4))
    tb = wf[o + 12:o + 21].reshape((3, 3))
    X = wi[0:3 * SLOTS].reshape((SLOTS, 3))
    Y = wi[3 * SLOTS:6 * SLOTS].reshape((SLOTS, 3))
    SRC = wi[6 * SLOTS:7 * SLOTS]
    BB = wi[7 * SLOTS:11 * SLOTS].reshape((SLOTS, 4))
    for y in range(rows):
        for x in range(n):
            zbuf[y, x] = -np.inf
            ids[y, x] = -1
    for j in range(P.shape[0]):
        if (mask[j] >> f) & 1 == 0:
            continue
        c = transform_triangle(P, j, M, planes, C)
        if c == REJECT:
            continue
        # slot 0 and, when clipped, the fan's other pieces in slots 1 ..
        n_emit, _, _ = setup_triangle(C, c, j, 0, 1, planes, True, pix, True, n, rows, X, Y,
                                      K, SRC, BB, ZP, QP, False, vout, bout, va, ba, tv, tb)
        for s in range(n_emit):
            if BB[s, 0] <= BB[s, 1]:
                fill_triangle(X, Y, ZP, s, BB[s, 0], BB[s, 1], BB[s, 2], BB[s, 3], True,
                              False, zbuf, ids, j)


class Elements(NamedTuple):
    """What a hemicube draws: the element triangles and their distinct corners (each
    corner's pyramid test is made once, not once for each of its ~6 triangles)."""

    P: np.ndarray  # (ne, 9) float64 element triangles, wound to their lit side
    N: np.ndarray  # (ne, 3) float64 (v1 - v0) x (v2 - v0), toward the lit side
    V: np.ndarray  # (nv, 3) float64 the distinct corners
    T: np.ndarray  # (ne, 3) int64 the rows of V of each triangle's corners


class Faces(NamedTuple):
    """The half faces of a hemicube resolution, the same for every shot."""

    pyr: np.ndarray  # (6, 4, 3) float64 PYRAMIDS
    planes: np.ndarray  # (6, 4) float64 the rasteriser's clip planes
    pix: np.ndarray  # (3, 3) float64 pixel_from_ndc of an n x n/2 image
    weights: np.ndarray  # (6, rows, n) float64 half_face_weights


class Scratch(NamedTuple):
    """A hemicube's buffers, kept between shots; ``ids`` is the last hemicube's item
    buffer."""

    code: np.ndarray  # (nv,) int64 the pyramid planes each corner is outside (bits)
    mask: np.ndarray  # (ne,) int64 the half faces each element may show on (bits)
    zbuf: np.ndarray  # (6, rows, n) float32
    ids: np.ndarray  # (6, rows, n) int32 the element seen, -1 for none


@jit(parallel=True)
def draw_hemicube(E, faces, eye, R, M, ws, F):
    """Draw the hemicube at ``eye`` and sum its form factors: F[j] = the delta form factors
    of the pixels that show element j.

    E : Elements;  faces : Faces;  ws : Scratch (in/out)
    eye : (3,) float64;  R : (3, 3) float64 rows u, v, n of the shooter's frame
    M   : (6, 4, 4) float64 half_face_matrices;  F : (ne,) float64 out
    """
    # the bundles' arrays as locals before the pranges (docs/architecture.md: writes
    # through a named tuple's field inside a prange body are dropped)
    P, N, V, T = E.P, E.N, E.V, E.T
    pyr, planes, pix, weights = faces.pyr, faces.planes, faces.pix, faces.weights
    code, mask, zbuf, ids = ws.code, ws.mask, ws.zbuf, ws.ids
    # each corner: bits 0-23 the pyramid side planes (4 a face) it is outside, bit 24 above
    # the shooter's plane
    for i in prange(V.shape[0]):
        px = V[i, 0] - eye[0]
        py = V[i, 1] - eye[1]
        pz = V[i, 2] - eye[2]
        a = R[0, 0] * px + R[0, 1] * py + R[0, 2] * pz
        b = R[1, 0] * px + R[1, 1] * py + R[1, 2] * pz
        c = R[2, 0] * px + R[2, 1] * py + R[2, 2] * pz
        bits = (1 << 24) if c > 0.0 else 0
        for f in range(6):
            for q in range(4):
                if pyr[f, q, 0] * a + pyr[f, q, 1] * b + pyr[f, q, 2] * c < 0.0:
                    bits |= 1 << (4 * f + q)
        code[i] = bits
    # an element may show on a face unless all three corners are outside one of its side
    # planes; on none if no corner is above the shooter's plane, or if the eye is behind
    # it (a back face, which setup would cull after the transform)
    for j in prange(T.shape[0]):
        c0 = code[T[j, 0]]
        c1 = code[T[j, 1]]
        c2 = code[T[j, 2]]
        m = 0
        back = ((P[j, 0] - eye[0]) * N[j, 0] + (P[j, 1] - eye[1]) * N[j, 1]
                + (P[j, 2] - eye[2]) * N[j, 2]) > 0.0
        if ((c0 | c1 | c2) >> 24) & 1 and not back:
            out = c0 & c1 & c2
            for f in range(6):
                if (out >> (4 * f)) & 15 == 0:
                    m |= 1 << f
        mask[j] = m
    for f in prange(6):
        draw_half_face(P, mask, f, M[f], planes, pix, zbuf[f], ids[f])
    for j in range(F.shape[0]):
        F[j] = 0.0
    for f in range(6):
        for y in range(ids.shape[1]):
            for x in range(ids.shape[2]):
                e = ids[f, y, x]
                if e >= 0:
                    F[e] += weights[f, y, x]


def element_soup(P: np.ndarray) -> TriSoup:
    """The element triangles ((ne, 9), wound to their lit side) as a soup the rasteriser
    draws, every back face culled; soup triangle j is element j."""
    ne = len(P)
    return TriSoup(P=np.ascontiguousarray(P, dtype=np.float64), N=np.zeros((ne, 9)),
                   UV=np.zeros((ne, 6)), PID=np.arange(ne, dtype=np.int64),
                   CULL=np.ones(ne, np.int8), CAST=np.ones(ne, np.int8))


class Hemicube:
    """Draws hemicubes of resolution ``n`` (even) over the element triangles ``P``
    ((ne, 9), wound to their lit side); keeps the scratch buffers between shots.
    ``threads``: how many share the six half faces (default HEMICUBE_THREADS)."""

    def __init__(self, P: np.ndarray, n: int, size: float, threads: int | None = None):
        P = np.ascontiguousarray(P, dtype=np.float64)
        V, inv = np.unique(P.reshape(-1, 3), axis=0, return_inverse=True)
        N = np.cross(P[:, 3:6] - P[:, 0:3], P[:, 6:9] - P[:, 0:3])
        self.elements = Elements(P=P, N=N, V=np.ascontiguousarray(V),
                                 T=inv.reshape(-1, 3).astype(np.int64))
        self.n = int(n)
        rows = self.n // 2
        pix = np.array([[self.n / 2, 0, self.n / 2], [0, -rows / 2, rows / 2], [0, 0, 1]],
                       dtype=np.float64)
        self.faces = Faces(pyr=PYRAMIDS, planes=clip_planes(), pix=pix,
                           weights=half_face_weights(self.n))
        self.scratch = Scratch(code=np.zeros(len(V), np.int64),
                               mask=np.zeros(len(P), np.int64),
                               zbuf=np.empty((6, rows, self.n), np.float32),
                               ids=np.empty((6, rows, self.n), np.int32))
        self.near = 1e-6 * size
        self.far = 4.0 * size
        self.lift = 1e-6 * size  # the eye sits this far off the shooter's plane
        self.threads = HEMICUBE_THREADS if threads is None else int(threads)
        self.drawn = 0

    def form_factors(self, x: np.ndarray, nrm: np.ndarray, F: np.ndarray) -> np.ndarray:
        """F[j] = form factor from the point x with normal nrm to element j ((ne,) out)."""
        nrm = np.asarray(nrm, dtype=np.float64)
        eye = np.asarray(x, dtype=np.float64) + self.lift * nrm
        R = shooter_frame(nrm)
        M = half_face_matrices(eye, R, self.near, self.far)
        previous = numba.get_num_threads()
        threads = min(self.threads, numba.config.NUMBA_NUM_THREADS)
        if threads != previous:
            numba.set_num_threads(threads)
        try:
            draw_hemicube(self.elements, self.faces, eye, R, M, self.scratch, F)
        finally:
            if threads != previous:
                numba.set_num_threads(previous)
        self.drawn += 1
        return F
