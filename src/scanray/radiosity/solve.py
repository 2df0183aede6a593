"""Progressive refinement radiosity (Cohen, Chen, Wallace & Greenberg 1988, "A progressive
refinement approach to fast radiosity image generation"), in radiance units.

For Lambertian surfaces radiance is radiosity / pi, so the radiosity equation holds for
radiance as it is:  L_i = E_i + rho_i sum_j F_ij L_j  (E: emitted radiance). Shooting
patch p, with unshot radiance dL_p (the area-weighted mean of its elements' unshot), gives
every element j it sees

    dL_j = rho_j dL_p F_pj A_p / A_j        (reciprocity: F_jp = F_pj A_p / A_j)

added to both L_j and j's unshot radiance; p's unshot radiance becomes 0. The patch with the
most unshot power A dL (mean of the channels) shoots next. The solution is viewable at any
shot with the paper's ambient term, the unshot power spread over the scene's area and
bounced with the mean reflectance:

    L_amb = sum_j A_j dL_j / sum_j A_j  /  (1 - rho_mean),   shown as L_i + rho_i L_amb

It stops when the unshot power over the power first emitted falls under ``threshold``, or
after ``max_shots`` shots.

Point and directional lights shoot first, once: each element gets the Whitted diffuse term
kd C (L.N) Il (inverse-square falloff where the light has it) at its centroid, if a shadow
ray from there reaches the light, so the first bounce agrees with the ray tracer's.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from scanray._jit import jit
from scanray._stack import stack_f64
from scanray.radiosity.analytic import clip_to_front_jit, point_to_polygon_jit
from scanray.radiosity.hemicube import Hemicube
from scanray.radiosity.mesh import RadMesh
from scanray.scene import layout as L


@dataclass
class Solution:
    """Element radiances after ``shots`` shots.

    L      : (ne, 3) float64 radiance leaving each element (emitted + reflected)
    unshot : (ne, 3) float64 radiance not shot yet
    direct : (ne, 3) float64 of L, reflected from point / directional lights (None: none)
    history: unshot / emitted power after each shot (index 0: before the first)
    """

    mesh: RadMesh
    L: np.ndarray
    unshot: np.ndarray
    emitted_power: float
    direct: np.ndarray | None = None
    shots: int = 0
    hemicubes: int = 0
    history: list = field(default_factory=list)
    seconds: dict = field(default_factory=dict)

    @property
    def unshot_fraction(self) -> float:
        if self.emitted_power <= 0:
            return 0.0
        return float(unshot_power(self.mesh, self.unshot).sum() / self.emitted_power)

    def ambient(self) -> np.ndarray:
        """(3,) the ambient radiance of the unshot energy (Cohen et al. 1988, section 4)."""
        m = self.mesh
        at = m.area.sum()
        if at <= 0:
            return np.zeros(3)
        rho = (m.area[:, None] * m.rho).sum(0) / at
        return (m.area[:, None] * self.unshot).sum(0) / at / np.maximum(1.0 - rho, 1e-6)

    def shown(self, ambient: bool = True) -> np.ndarray:
        """(ne, 3) the radiance to display: L, plus the ambient term if asked."""
        if not ambient:
            return self.L
        return self.L + self.mesh.rho * self.ambient()[None, :]


def unshot_power(mesh: RadMesh, unshot: np.ndarray) -> np.ndarray:
    """(np,) each patch's unshot power, sum over its elements of A * mean(dL)."""
    pw = mesh.area * unshot.mean(axis=1)
    return np.add.reduceat(pw, mesh.patch_first[:-1]) if mesh.n else np.zeros(0)


def direct_light(mesh: RadMesh, packed, accel) -> np.ndarray:
    """(ne, 3) radiance reflected from the scene's point and directional lights: the Whitted
    diffuse term kd C (L.N) Il at each element's centroid, 0 where a shadow ray from there
    is blocked (through ``accel``, the ray tracer's accelerator over ``packed``)."""
    from scanray.raycaster import _blocks, occluded_batch
    from scanray.shading.lights import light_at_points
    from scanray.tolerances import ORIGIN_OFFSET_ABS, ORIGIN_OFFSET_REL

    lights = packed.arrays[L.S_LIGHTS]
    out = np.zeros((mesh.n, 3))
    if not len(lights) or not mesh.n:
        return out
    c = mesh.P.reshape(-1, 3, 3).mean(axis=1)
    eps = np.maximum(ORIGIN_OFFSET_ABS, ORIGIN_OFFSET_REL * np.abs(c).max(axis=1))
    o = np.ascontiguousarray(c + eps[:, None] * mesh.normal)
    d = np.empty((mesh.n, 3))
    dist = np.empty(mesh.n)
    atten = np.empty(mesh.n)
    for lt in lights:
        # the ray tracer's rule for the light's direction and falloff (an area light at
        # its centre)
        light_at_points(lt, o, d, dist, atten)
        cos = np.einsum("ij,ij->i", d, mesh.normal)
        lit = cos > 0
        idx = np.flatnonzero(lit)
        blocked = np.empty(len(idx), np.bool_)
        if len(idx):
            occluded_batch(accel, packed.arrays, o[idx], np.ascontiguousarray(d[idx]),
                           np.zeros(1), np.ascontiguousarray(dist[idx]), False, blocked,
                           _blocks(len(idx)))
        vis = np.zeros(mesh.n)
        vis[idx] = ~blocked
        out += (mesh.rho * (cos * atten * vis)[:, None]) * lt[L.LIGHT_COLOR:L.LIGHT_COLOR + 3]
    return out


#: receivers closer to the shooter's centre than this many patch edges take the closed form
NEAR_PATCHES = 2.0
#: the largest correction (two unit squares at a right angle need 1.43)
NEAR_RATIO_MAX = 3.0
#: F_jp, the share of receiver j's view taken by the shooter, is at most this: where the
#: reciprocity estimate F_pj A_p / A_j of a small element right next to a large patch's
#: centre says more, it is the estimate that is wrong
F_MAX = 1.0
#: the receiver's area mean by the 3-point rule of degree 2 on a triangle (Strang & Fix),
#: each point's corner weights; not its centroid alone: next to a shared edge the factor
#: varies steeply across the element
QUADRATURE = ((2 / 3, 1 / 6, 1 / 6), (1 / 6, 2 / 3, 1 / 6), (1 / 6, 1 / 6, 2 / 3))


def near_receivers(mesh: RadMesh, p: int, seen: np.ndarray, F: np.ndarray,
                   f: np.ndarray) -> None:
    """Correct ``f`` (F_jp of the elements ``seen`` from patch p, by reciprocity from the
    hemicube at p's centre) for receivers near p: scale it by the closed-form area mean of
    F(j -> p) over the closed-form F(p's centre -> j) A_p / A_j (radiosity/analytic.py),
    each taken over the part of the other in front of it (a floor patch reaching under a
    block is seen by the block's wall only where it lies in front of the wall; a point of j
    behind p's plane sees nothing of it). The hemicube still decides what is hidden (and
    keeps its unbiased pixel noise); the ratio removes the bias of seeing a whole patch from
    its centre.

    The reference, one receiver at a time in NumPy; the solver runs :func:`shoot`."""
    from scanray.radiosity.analytic import clip_to_front, point_to_polygon

    x, nrm = mesh.patch_centre[p], mesh.patch_normal[p]
    edge = np.sqrt(4.0 * mesh.patch_area[p])
    tol = 1e-9 * mesh.size
    PT = mesh.patch_P[p].reshape(3, 3)
    for k, j in enumerate(seen):
        V = mesh.P[j].reshape(3, 3)
        c = V.mean(axis=0)
        if np.linalg.norm(c - x) >= NEAR_PATCHES * edge:
            continue
        jc = clip_to_front(V, x, nrm, tol)  # j above p's plane
        pc = clip_to_front(PT, c, mesh.normal[j], tol)  # p in front of j
        if len(jc) < 3 or len(pc) < 3:
            continue
        f_open = point_to_polygon(x, nrm, jc)
        g = 0.0
        for w in QUADRATURE:
            q = w[0] * V[0] + w[1] * V[1] + w[2] * V[2]
            if (q - x) @ nrm >= -tol:
                g += point_to_polygon(q, mesh.normal[j], pc) / 3.0
        # the correction of the reciprocity estimate, capped: an element seen almost edge-on
        # from p's centre has f_open ~ 0 and a noisy F
        ratio = g * mesh.area[j] / max(f_open * mesh.patch_area[p], 1e-300)
        f[k] *= min(ratio, NEAR_RATIO_MAX)


class ShotMesh(NamedTuple):
    """The mesh arrays a shot reads (radiosity/mesh.py's RadMesh; centroids added)."""

    P: np.ndarray  # (ne, 9) float64
    normal: np.ndarray  # (ne, 3) float64
    centroid: np.ndarray  # (ne, 3) float64
    area: np.ndarray  # (ne,) float64
    rho: np.ndarray  # (ne, 3) float64
    patch_first: np.ndarray  # (np + 1,) int64
    patch_area: np.ndarray  # (np,) float64
    patch_centre: np.ndarray  # (np, 3) float64
    patch_normal: np.ndarray  # (np, 3) float64
    patch_P: np.ndarray  # (np, 9) float64


def shot_mesh(mesh: RadMesh) -> ShotMesh:
    c = np.ascontiguousarray(mesh.P.reshape(-1, 3, 3).mean(axis=1))
    return ShotMesh(mesh.P, mesh.normal, c, mesh.area, mesh.rho,
                    mesh.patch_first.astype(np.int64), mesh.patch_area, mesh.patch_centre,
                    mesh.patch_normal, mesh.patch_P)


@jit
def _near_ratio(m, p, j, tol, jc, pc):
    """:func:`near_receivers`' correction of receiver j of patch p (1 where it makes none);
    jc, pc : (4, 3) float64 scratch for the clipped polygons."""
    x = m.patch_centre[p]
    nrm = m.patch_normal[p]
    nj = m.normal[j]
    Pj = m.P[j]
    nv = clip_to_front_jit(Pj, x, nrm, tol, jc)  # j above p's plane
    mp = clip_to_front_jit(m.patch_P[p], m.centroid[j], nj, tol, pc)  # p in front of j
    if nv < 3 or mp < 3:
        return 1.0
    f_open = point_to_polygon_jit(x[0], x[1], x[2], nrm[0], nrm[1], nrm[2], jc, nv)
    g = 0.0
    for w in QUADRATURE:
        q0 = w[0] * Pj[0] + w[1] * Pj[3] + w[2] * Pj[6]
        q1 = w[0] * Pj[1] + w[1] * Pj[4] + w[2] * Pj[7]
        q2 = w[0] * Pj[2] + w[1] * Pj[5] + w[2] * Pj[8]
        if (q0 - x[0]) * nrm[0] + (q1 - x[1]) * nrm[1] + (q2 - x[2]) * nrm[2] >= -tol:
            g += point_to_polygon_jit(q0, q1, q2, nj[0], nj[1], nj[2], pc, mp) / 3.0
    ratio = g * m.area[j] / max(f_open * m.patch_area[p], 1e-300)
    return min(ratio, NEAR_RATIO_MAX)


@jit
def shoot(p, F, m, tol, L, U, power):
    """Shoot patch p with the form factors F ((ne,) float64, from its centre's hemicube):
    every element j it sees gains rho_j dL_p F_jp (F_jp by reciprocity, corrected for near
    receivers as :func:`near_receivers` does, at most F_MAX) in L and U ((ne, 3) in/out);
    p's unshot radiance becomes 0. Then ``power`` ((np,) out) is every patch's unshot power.
    Returns the patch with the most, and their sum (the next shot)."""
    a = m.patch_first[p]
    b = m.patch_first[p + 1]
    ap = m.patch_area[p]
    d0 = d1 = d2 = 0.0
    for j in range(a, b):
        d0 += m.area[j] * U[j, 0]
        d1 += m.area[j] * U[j, 1]
        d2 += m.area[j] * U[j, 2]
        U[j, 0] = U[j, 1] = U[j, 2] = 0.0
    d0 /= ap
    d1 /= ap
    d2 /= ap
    x = m.patch_centre[p]
    reach = NEAR_PATCHES * math.sqrt(4.0 * ap)
    jc = stack_f64(12).reshape((4, 3))
    pc = stack_f64(12).reshape((4, 3))
    for j in range(F.shape[0]):
        if F[j] == 0.0:
            continue
        f = F[j] * ap / m.area[j]
        c = m.centroid[j]
        dx, dy, dz = c[0] - x[0], c[1] - x[1], c[2] - x[2]
        if math.sqrt(dx * dx + dy * dy + dz * dz) < reach:
            f *= _near_ratio(m, p, j, tol, jc, pc)
        f = min(f, F_MAX)
        r0 = m.rho[j, 0] * d0 * f
        r1 = m.rho[j, 1] * d1 * f
        r2 = m.rho[j, 2] * d2 * f
        L[j, 0] += r0
        L[j, 1] += r1
        L[j, 2] += r2
        U[j, 0] += r0
        U[j, 1] += r1
        U[j, 2] += r2
    best = 0
    total = 0.0
    for q in range(power.shape[0]):
        s = 0.0
        for j in range(m.patch_first[q], m.patch_first[q + 1]):
            s += m.area[j] * ((U[j, 0] + U[j, 1] + U[j, 2]) / 3.0)
        power[q] = s
        total += s
        if s > power[best]:
            best = q
    return best, total


def solve(mesh: RadMesh, hemicube: int = 128, threshold: float = 1e-3,
          max_shots: int = 100000, direct: np.ndarray | None = None,
          on_shot: Callable[[Solution], None] | None = None) -> Solution:
    """Shoot until ``threshold`` or ``max_shots`` (see the module docstring).

    direct  : (ne, 3) light already reflected from point / directional lights
              (:func:`direct_light`), shot like emission
    on_shot : called after each shot (the progress bar)
    """
    t0 = time.perf_counter()
    L_ = mesh.emit.copy()
    if direct is not None:
        L_ += direct
    U = L_.copy()
    emitted = float(unshot_power(mesh, U).sum())
    sol = Solution(mesh, L_, U, emitted, direct)
    sol.history.append(1.0 if emitted > 0 else 0.0)
    if emitted <= 0 or mesh.n == 0:
        sol.seconds["solve"] = time.perf_counter() - t0
        return sol
    hc = Hemicube(mesh.P, hemicube, mesh.size)
    F = np.zeros(mesh.n)
    m = shot_mesh(mesh)
    tol = 1e-9 * mesh.size
    power = unshot_power(mesh, U)
    p, total = int(np.argmax(power)), float(power.sum())
    t_hc = t_shoot = 0.0
    while sol.shots < max_shots:
        if total < threshold * emitted or power[p] <= 0:
            break
        th = time.perf_counter()
        hc.form_factors(mesh.patch_centre[p], mesh.patch_normal[p], F)
        t_hc += time.perf_counter() - th
        ts = time.perf_counter()
        p, total = shoot(p, F, m, tol, L_, U, power)
        t_shoot += time.perf_counter() - ts
        sol.shots += 1
        sol.history.append(total / emitted)
        if on_shot is not None:
            on_shot(sol)
    sol.hemicubes = hc.drawn
    sol.seconds["hemicubes"] = t_hc
    sol.seconds["shoot"] = t_shoot
    sol.seconds["solve"] = time.perf_counter() - t0
    return sol
