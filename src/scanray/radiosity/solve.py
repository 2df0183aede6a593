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

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from scanray.radiosity.analytic import point_to_triangle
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
    from scanray.tolerances import ORIGIN_OFFSET_ABS, ORIGIN_OFFSET_REL

    lights = packed.arrays[L.S_LIGHTS]
    out = np.zeros((mesh.n, 3))
    if not len(lights) or not mesh.n:
        return out
    c = mesh.P.reshape(-1, 3, 3).mean(axis=1)
    eps = np.maximum(ORIGIN_OFFSET_ABS, ORIGIN_OFFSET_REL * np.abs(c).max(axis=1))
    o = np.ascontiguousarray(c + eps[:, None] * mesh.normal)
    for lt in lights:
        if lt[L.LIGHT_KIND] == L.LIGHT_POINT:
            d = lt[L.LIGHT_POS:L.LIGHT_POS + 3] - o
            dist = np.linalg.norm(d, axis=1)
            d = d / np.where(dist > 0, dist, 1.0)[:, None]
            atten = 1.0 / np.maximum(dist, 1e-300) ** 2 if lt[L.LIGHT_FALLOFF] > 0 else \
                np.ones(mesh.n)
        else:
            d = np.broadcast_to(-lt[L.LIGHT_DIR:L.LIGHT_DIR + 3], (mesh.n, 3))
            dist = np.full(mesh.n, np.inf)
            atten = np.ones(mesh.n)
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


def near_receivers(mesh: RadMesh, p: int, seen: np.ndarray, F: np.ndarray,
                   f: np.ndarray) -> None:
    """Correct ``f`` (F_jp of the elements ``seen`` from patch p, by reciprocity from the
    hemicube at p's centre) for receivers near p: scale it by the closed-form area mean of
    F(j -> p) over the closed-form F(p's centre -> j) A_p / A_j (radiosity/analytic.py).
    The hemicube still decides what is hidden (and keeps its unbiased pixel noise); the
    ratio removes the bias of seeing a whole patch from its centre. Only where each lies
    wholly above the other's plane."""
    c = mesh.P[seen].reshape(-1, 3, 3).mean(axis=1)
    x, nrm = mesh.patch_centre[p], mesh.patch_normal[p]
    edge = np.sqrt(4.0 * mesh.patch_area[p])
    near = np.flatnonzero(np.linalg.norm(c - x, axis=1) < NEAR_PATCHES * edge)
    if not len(near):
        return
    j = seen[near]
    tol = 1e-9 * mesh.size
    PT = mesh.patch_P[p].reshape(3, 3)
    above = ((mesh.P[j].reshape(-1, 3, 3) - x) @ nrm).min(axis=1) >= -tol
    above &= np.einsum("kvi,ki->kv", PT[None] - c[near][:, None, :],
                       mesh.normal[j]).min(axis=1) >= -tol
    near, j = near[above], j[above]
    if not len(near):
        return
    k = len(j)
    f_open = point_to_triangle(np.broadcast_to(x, (k, 3)), np.broadcast_to(nrm, (k, 3)),
                               mesh.P[j])
    # the receiver's area mean by the 3-point rule of degree 2 (Strang & Fix), not its
    # centroid alone: next to a shared edge the factor varies steeply across the element
    V = mesh.P[j].reshape(-1, 3, 3)
    PTk = np.broadcast_to(mesh.patch_P[p], (k, 9))
    g = np.zeros(k)
    for w in ((2 / 3, 1 / 6, 1 / 6), (1 / 6, 2 / 3, 1 / 6), (1 / 6, 1 / 6, 2 / 3)):
        q = w[0] * V[:, 0] + w[1] * V[:, 1] + w[2] * V[:, 2]
        g += point_to_triangle(q, mesh.normal[j], PTk) / 3.0
    # the correction of the reciprocity estimate, capped: an element seen almost edge-on
    # from p's centre has f_open ~ 0 and a noisy F
    ratio = g * mesh.area[j] / np.maximum(f_open * mesh.patch_area[p], 1e-300)
    f[near] *= np.minimum(ratio, NEAR_RATIO_MAX)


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
    first = mesh.patch_first
    power = unshot_power(mesh, U)
    t_hc = 0.0
    while sol.shots < max_shots:
        p = int(np.argmax(power))
        if power.sum() < threshold * emitted or power[p] <= 0:
            break
        a, b = first[p], first[p + 1]
        dLp = (mesh.area[a:b, None] * U[a:b]).sum(0) / mesh.patch_area[p]
        U[a:b] = 0.0
        th = time.perf_counter()
        hc.form_factors(mesh.patch_centre[p], mesh.patch_normal[p], F)
        t_hc += time.perf_counter() - th
        seen = np.flatnonzero(F)
        f = F[seen] * mesh.patch_area[p] / mesh.area[seen]  # F_jp by reciprocity
        near_receivers(mesh, p, seen, F, f)
        dL = mesh.rho[seen] * dLp[None, :] * f[:, None]
        L_[seen] += dL
        U[seen] += dL
        power = unshot_power(mesh, U)
        sol.shots += 1
        sol.history.append(float(power.sum() / emitted))
        if on_shot is not None:
            on_shot(sol)
    sol.hemicubes = hc.drawn
    sol.seconds["hemicubes"] = t_hc
    sol.seconds["solve"] = time.perf_counter() - t0
    return sol
