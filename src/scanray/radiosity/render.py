"""Radiosity's two halves: mesh, light and solve once; draw any camera.

    mesh (patches -> elements) -> direct light of point / directional lights (shadow rays)
    -> progressive shooting, a hemicube per shot -> vertex radiances -> one raster pass

:func:`solve_scene` stops before the drawing: a solved scene is view-independent, and
:func:`draw_view` renders any camera from it at rasteriser speed. ``--renderer radiosity``
is the ``radiosity`` kind of :mod:`scanray.renderer`, which keeps the solution.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from scanray.radiosity.display import draw_solution, vertex_radiance
from scanray.radiosity.hemicube import element_soup
from scanray.radiosity.mesh import build_mesh
from scanray.radiosity.options import settings as radiosity_settings
from scanray.radiosity.solve import Solution, direct_light, solve


@dataclass
class Solved:
    solution: Solution
    VL: np.ndarray  # (ne, 3, 3) float32 corner radiances shown
    soup: object  # the element triangles as a raster TriSoup
    background: np.ndarray
    stats: dict
    sky: np.ndarray | None = None  # the scene's S_SKY table (a direction-dependent background)


def _progress(show: bool, threshold: float):
    """A tqdm bar of convergence: digits of unshot energy gone, out of -log10(threshold)."""
    if not show:
        return None, None
    import math

    from tqdm import tqdm

    goal = -math.log10(max(threshold, 1e-12))
    bar = tqdm(total=round(goal, 2), unit="digit", delay=0.5, leave=False, dynamic_ncols=True,
               bar_format="{l_bar}{bar}| {postfix}")

    def on_shot(sol):
        if sol.shots % 16:
            return
        f = max(sol.history[-1], 1e-12)
        bar.n = round(min(goal, -math.log10(f)), 2)
        bar.set_postfix_str(f"shots {sol.shots}, unshot {f:.2e}", refresh=True)

    return bar, on_shot


def solve_scene(scene, packed, options: dict | None = None) -> Solved:
    """Mesh and solve ``scene`` (``packed`` = scene.pack.pack(scene))."""
    options = options or {}
    rs = radiosity_settings(scene.radiosity, options)
    t0 = time.perf_counter()
    mesh = build_mesh(packed, rs.patch_size, rs.elements_per_patch)
    t1 = time.perf_counter()
    direct = None
    from scanray.scene import layout as L

    if len(packed.arrays[L.S_LIGHTS]):
        from scanray.accel import traverse

        direct = direct_light(mesh, packed, traverse.build(packed, "bvh"))
    t2 = time.perf_counter()
    show = options.get("progress")
    if show is None:
        show = not options.get("quiet", True)
    bar, on_shot = _progress(bool(show), rs.threshold)
    try:
        sol = solve(mesh, rs.hemicube, rs.threshold, rs.max_shots, direct, on_shot)
    finally:
        if bar is not None:
            bar.close()
    t3 = time.perf_counter()
    VL = vertex_radiance(mesh, sol.shown(rs.ambient))
    stats = {"renderer": "radiosity", "shots": sol.shots, "patches": mesh.n_patches,
             "elements": mesh.n, "hemicubes": sol.hemicubes, "hemicube": rs.hemicube,
             "patch_size": mesh.patch_size, "unshot_energy": sol.unshot_fraction,
             "threshold": rs.threshold, "max_shots": rs.max_shots, "ambient": rs.ambient,
             "t_mesh": t1 - t0, "t_direct": t2 - t1,
             "t_solve": t3 - t2, "t_hemicubes": sol.seconds.get("hemicubes", 0.0),
             "t_shoot": sol.seconds.get("shoot", 0.0),
             "t_vertices": time.perf_counter() - t3}
    return Solved(sol, VL, element_soup(mesh.P), np.asarray(packed.background, np.float64),
                  stats, packed.arrays[L.S_SKY])


def draw_view(solved: Solved, camera, tile: int = 128,
              spp: int = 1) -> tuple[np.ndarray, np.ndarray, dict]:
    """(image, element buffer, stats) of ``camera`` from a solved scene. ``spp`` > 1 draws
    floor(sqrt(spp))^2 samples a pixel on a regular grid (a frame that many times larger,
    box-filtered in linear radiance, as a path tracer's box filter averages); the element
    buffer is then the larger frame's top-left sample of each pixel."""
    import dataclasses

    t0 = time.perf_counter()
    sub = max(1, int(np.sqrt(spp)))
    camera = dataclasses.replace(camera, width=camera.width * sub, height=camera.height * sub)
    size = solved.solution.mesh.size
    eye = np.asarray(camera.position, dtype=np.float64)
    reach = float(np.sqrt(((solved.soup.P.reshape(-1, 3) - eye) ** 2).sum(1).max())) \
        if solved.soup.n else size
    img, elem, st = draw_solution(solved.soup, solved.VL, camera, solved.background,
                                  1e-4 * max(size, 1e-9), 1.01 * reach + 1e-9, tile,
                                  sky=solved.sky)
    if sub > 1:
        h, w = img.shape[0] // sub, img.shape[1] // sub
        img = np.ascontiguousarray(img.reshape(h, sub, w, sub, 3).mean(axis=(1, 3)))
        elem = np.ascontiguousarray(elem[::sub, ::sub])
    st = {"t_display": time.perf_counter() - t0, "triangles_drawn": st["triangles_drawn"],
          "display_spp": sub * sub}
    return img, elem, st

