"""One pixel of a radiosity render, explained: the element it shows and where that element's
light came from.

A radiosity pixel is no ray tree: the camera's pass (radiosity/display.py) draws the
elements, and a pixel interpolates the radiances of its element's three corners (Gouraud).
The element's own radiance is what the solver gave it,

    L = E + R          E emitted (the material's emission), R reflected: every shot's
                       rho dL_p F_jp, point and directional lights' direct term included

and what is drawn adds the ambient term of the energy not shot yet (Cohen et al. 1988,
radiosity/solve.py): shown = L + rho L_amb. Each display corner is the area-weighted mean
of the shown radiances of the elements around it, so the pixel differs from its element's
own value wherever the neighbours differ (across a shadow's edge, say).

With ``spp`` > 1 the pixel is the box-filtered mean of a regular grid of display samples
(radiosity/render.py::draw_view); every sample is listed, with the element it shows.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from scanray.errors import SceneError
from scanray.raytrace.explain import check_pixel
from scanray.scene import layout as L

Vec = tuple[float, float, float]


def _vec(a) -> Vec:
    return (float(a[0]), float(a[1]), float(a[2]))


@dataclass
class ElementInfo:
    """An element of the mesh (radiosity/mesh.py) and its share of the solution; radiances
    in the scene's units, linear RGB."""

    index: int
    patch: int
    prim: int
    prim_kind: str
    object: int
    object_name: str | None
    material: str
    back: bool  # the back copy of a two-sided surface
    area: float
    normal: Vec  # of its lit side
    centroid: Vec
    emitted: Vec  # E
    reflected: Vec  # R = L - E
    direct: Vec  # of R, from point / directional lights' direct term
    radiance: Vec  # L = E + R
    ambient: Vec  # rho L_amb, shown on top of L (zero when the ambient term is off)
    shown: Vec  # L + ambient: what the element's corners average
    unshot: Vec  # received but not shot yet (it shoots with its patch)
    reflectance: Vec  # rho
    corners: tuple[Vec, Vec, Vec]  # display radiance at its three corners

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()} | {
            "corners": [list(c) for c in self.corners]}


@dataclass
class Sample:
    """One display sample of the pixel: where it fell (pixels), the element it shows (-1:
    the background), the Gouraud barycentrics there and the value drawn."""

    position: tuple[float, float]
    element: int
    barycentrics: Vec | None
    value: Vec


@dataclass
class RadiosityPixel:
    """Pixel (x, y) of a radiosity render: its samples, the elements they show, the
    solution's state."""

    x: int
    y: int
    pixel: Vec  # the rendered pixel (linear RGB)
    samples: list[Sample]
    elements: list[ElementInfo]  # the elements the samples show, most samples first
    background: Vec
    solution: dict  # shots, hemicubes, patches, elements, unshot_energy, threshold, ...

    @property
    def element(self) -> ElementInfo | None:
        """The element most of the pixel's samples show, None for the background."""
        return self.elements[0] if self.elements else None

    @property
    def sees_nothing(self) -> bool:
        return all(s.element < 0 for s in self.samples)

    def to_dict(self) -> dict:
        return {"pixel": [self.x, self.y], "renderer": "radiosity",
                "pixel_value": list(self.pixel), "samples_per_pixel": len(self.samples),
                "element": self.element.index if self.element else None,
                "elements": [e.to_dict() for e in self.elements],
                "samples": [{"position": list(s.position), "element": s.element,
                             "barycentrics": list(s.barycentrics) if s.barycentrics
                             else None, "value": list(s.value)} for s in self.samples],
                "background": list(self.background), "solution": dict(self.solution)}

    def to_text(self) -> str:
        from scanray.inspect.explain_text import radiosity_text

        return radiosity_text(self)

    def __repr__(self) -> str:
        return self.to_text()


def _barycentrics(camera, P: np.ndarray, fx: float, fy: float) -> Vec | None:
    """Perspective-correct barycentrics of image point (fx, fy) in the world triangle P
    ((9,)): the camera ray through the point meets P's plane there (what the display's
    interpolation of q / (q0 + q1 + q2) computes in screen space)."""
    from scanray.camera import basis

    f, r, u = basis(camera)
    t = math.tan(math.radians(camera.fov) / 2)
    sx = (2.0 * fx / camera.width - 1.0) * t * camera.width / camera.height
    sy = (1.0 - 2.0 * fy / camera.height) * t
    d = f + sx * r + sy * u
    o = np.asarray(camera.position, dtype=np.float64)
    v0, v1, v2 = P[0:3], P[3:6], P[6:9]
    e1, e2 = v1 - v0, v2 - v0
    h = np.cross(d, e2)
    a = float(e1 @ h)
    if a == 0.0:
        return None
    s = o - v0
    b1 = float(s @ h) / a
    b2 = float(d @ np.cross(s, e1)) / a
    return (1.0 - b1 - b2, b1, b2)


def element_info(solved, packed, e: int) -> ElementInfo:
    """What element ``e`` of ``solved`` (radiosity/render.py::Solved) is and holds."""
    sol = solved.solution
    m = sol.mesh
    S = packed.arrays
    pid = int(m.pid[e])
    obj = int(S[L.S_PRIM_OBJ][pid])
    mi = int(S[L.S_PRIM_MAT][pid])
    names = list(packed.object_names)
    amb = sol.ambient() if solved.stats.get("ambient", True) else np.zeros(3)
    ambient = m.rho[e] * amb
    direct = sol.direct[e] if sol.direct is not None else np.zeros(3)
    return ElementInfo(
        index=int(e), patch=int(m.patch[e]), prim=pid,
        prim_kind=L.KIND_NAMES[int(S[L.S_PRIM_KIND][pid])], object=obj,
        object_name=names[obj] if obj < len(names) else None,
        material=packed.material_names[mi] if mi < len(packed.material_names) else str(mi),
        back=bool(m.back[e]) if m.back is not None else False, area=float(m.area[e]),
        normal=_vec(m.normal[e]),
        centroid=_vec(m.P[e].reshape(3, 3).mean(axis=0)), emitted=_vec(m.emit[e]),
        reflected=_vec(sol.L[e] - m.emit[e]), direct=_vec(direct), radiance=_vec(sol.L[e]),
        ambient=_vec(ambient), shown=_vec(sol.L[e] + ambient), unshot=_vec(sol.unshot[e]),
        reflectance=_vec(m.rho[e]),
        corners=tuple(_vec(c) for c in solved.VL[e].astype(np.float64)))


def solution_state(solved) -> dict:
    """The solution's progress: shots, hemicubes drawn, unshot over emitted energy left."""
    s = solved.stats
    sol = solved.solution
    unshot = float(sol.unshot_fraction)
    state = {k: s[k] for k in ("shots", "hemicubes", "patches", "elements", "hemicube",
                               "patch_size", "threshold", "max_shots") if k in s}
    state["unshot_energy"] = unshot
    state["converged"] = bool(unshot < s.get("threshold", 0.0) or sol.emitted_power <= 0)
    state["ambient_term"] = bool(s.get("ambient", True))
    state["ambient"] = list(_vec(sol.ambient())) if state["ambient_term"] else [0.0] * 3
    return state




def explain_pixel(solved, packed, camera, x: int, y: int, spp: int = 1,
                  image: np.ndarray | None = None, tile: int = 128) -> RadiosityPixel:
    """Explain pixel (x, y) (column from the left, row from the top) of ``camera``'s view of
    a solved scene (``packed``: the scene.pack.PackedScene it was meshed from). ``spp`` is
    the display's samples a pixel, as given to draw_view; ``image``: the rendered frame, for
    the pixel value (drawn again otherwise)."""
    from scanray.radiosity.render import draw_view

    w, h = int(camera.width), int(camera.height)
    check_pixel(x, y, w, h)
    sub = max(1, int(np.sqrt(spp)))
    if image is None:
        image = draw_view(solved, camera, tile, sub * sub)[0]
    # the display's samples: one frame sub times larger, as draw_view draws it
    big = dataclasses.replace(camera, width=w * sub, height=h * sub)
    frame, elem, _ = draw_view(solved, big, tile, 1)
    samples, counts = [], {}
    for j in range(sub):
        for i in range(sub):
            bx, by = x * sub + i, y * sub + j
            e = int(elem[by, bx])
            b = _barycentrics(big, solved.soup.P[e], bx + 0.5, by + 0.5) if e >= 0 else None
            samples.append(Sample(position=((bx + 0.5) / sub, (by + 0.5) / sub), element=e,
                                  barycentrics=b, value=_vec(frame[by, bx])))
            if e >= 0:
                counts[e] = counts.get(e, 0) + 1
    order = sorted(counts, key=lambda e: (-counts[e], e))
    return RadiosityPixel(x=int(x), y=int(y), pixel=_vec(image[y, x]), samples=samples,
                          elements=[element_info(solved, packed, e) for e in order],
                          background=_vec(solved.background),
                          solution=solution_state(solved) | {"display_spp": sub * sub})


def explain_result(result, x: int, y: int) -> RadiosityPixel:
    """:func:`explain_pixel` for a radiosity :class:`scanray.RenderResult`."""
    job = result.job
    solved = job.info.get("radiosity") if job is not None else None
    if solved is None:
        raise SceneError("not a radiosity render", "explain", "renderer")
    spp = int(result.stats.get("display_spp", 1))
    return explain_pixel(solved, job.packed, job.scene.camera, x, y, spp, result.image,
                         job.options.get("raster_tile", 128))


__all__ = ["ElementInfo", "RadiosityPixel", "Sample", "check_pixel", "element_info",
           "explain_pixel",
           "explain_result"]
