"""One pixel's Whitted ray tree (its intersection tree), as the render traced it.

The integrator (:func:`scanray.raytrace.integrator.trace`) writes one row per ray into a
record buffer when it is given one with rows (layout in :mod:`scanray.raytrace.record`);
:func:`scanray.raytrace.kernel.trace_sample` runs one camera sample of a pixel through the
same kernel code as the render with such a buffer. This module turns those rows into a tree
of :class:`RayNode` and prints it as text, JSON-ready data, or an SVG drawing
(:mod:`scanray.inspect.explain_svg`).

Every ray carries its weight w, the product of the kr / kt factors above it, so the pixel is

    I = sum over hit rays of w (ambient + diffuse + specular) + sum over missed rays of w bg

(Whitted 1980, eq. 1 unrolled). Summed in the order the rows were written, this is the same
floating-point sum the kernel made, so :attr:`RayTree.total` equals the traced sample to
the last bit; the nested per-node totals group the same terms by subtree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from scanray import stats
from scanray.errors import SceneError
from scanray.raytrace import record as R
from scanray.raytrace.settings import AA_MODES, SET_AA, SET_JITTER, SET_SEED, SET_SPP
from scanray.scene import layout as L

#: First size of the record buffer; it grows (x8) while the tree fills it.
REC_ROWS_START = 1024
#: Largest record buffer tried (rows of REC_N float64: 21 MB); a bigger tree is truncated.
REC_ROWS_MAX = 1 << 16

Vec = tuple[float, float, float]
ZERO: Vec = (0.0, 0.0, 0.0)


def _v(row: np.ndarray, col: int) -> Vec:
    return (float(row[col]), float(row[col + 1]), float(row[col + 2]))


def _add(a: Vec, b: Vec) -> Vec:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _mul(w: Vec, a: Vec) -> Vec:
    return (w[0] * a[0], w[1] * a[1], w[2] * a[2])


@dataclass
class RayNode:
    """One ray of the tree (one record row).

    Local terms (``ambient``, ``diffuse``, ``specular``) are unweighted, as the shading model
    computed them at the hit; ``weight`` scales them. ``reflected`` / ``transmitted`` /
    ``total`` are weighted contributions to the pixel (linear RGB).
    """

    index: int  # record row: the order the integrator followed the rays
    kind: str  # primary | reflected | transmitted | shadow
    depth: int
    origin: Vec
    direction: Vec
    weight: Vec  # product of the kr / kt factors down to this ray
    t: float  # hit distance, inf on a miss; shadow rays: distance to the light
    prim: int  # primitive hit, -1 on a miss; shadow rays: the blocker, -1 for none
    object: int = -1  # scene object of ``prim``
    object_name: str | None = None
    prim_kind: str | None = None
    material: str | None = None
    normal: Vec = ZERO  # shading normal, facing the ray
    entering: bool = False  # the ray hit the outside of the surface
    ambient: Vec = ZERO
    diffuse: Vec = ZERO
    specular: Vec = ZERO
    emission: Vec = ZERO  # an emitter's own radiance
    background: Vec | None = None  # missed: the background it saw
    kr: float = 0.0  # factor of the reflected child (kr + kt after total internal reflection)
    kt: float = 0.0  # factor of the transmitted child
    tir: bool = False
    stop: list[str] = field(default_factory=list)  # why branches that could exist do not
    light: int = -1  # shadow rays: light index
    light_kind: str | None = None
    light_through: Vec = ZERO  # shadow rays: fraction of the light let through
    children: list[RayNode] = field(default_factory=list)
    reflected: Vec = ZERO
    transmitted: Vec = ZERO
    total: Vec = ZERO

    def __repr__(self) -> str:
        what = self.label() if self.kind != "shadow" else f"light {self.light}"
        return f"<RayNode {self.index} {self.kind} -> {what}, {len(self.children)} children>"

    @property
    def hit(self) -> bool:
        return self.kind != "shadow" and self.prim >= 0

    @property
    def local(self) -> Vec:
        """Weighted local contribution: w (ambient + diffuse + specular + emission), or w bg
        on a miss."""
        if self.kind == "shadow":
            return ZERO
        if self.background is not None:
            return _mul(self.weight, self.background)
        s = _add(_add(self.ambient, self.diffuse), _add(self.specular, self.emission))
        return _mul(self.weight, s)

    @property
    def blocked(self) -> bool:
        return self.kind == "shadow" and max(self.light_through) <= 0.0

    def label(self) -> str:
        """What the ray hit, in words: 'mirror sphere (sphere, prim 1)'."""
        if self.prim < 0:
            return "nothing"
        name = self.object_name or f"{self.prim_kind} {self.object}"
        return f"{name} ({self.prim_kind}, prim {self.prim})"

    def to_dict(self) -> dict:
        """The node as JSON-ready data (inf becomes None)."""
        d: dict = {"kind": self.kind, "depth": self.depth, "row": self.index,
                   "origin": list(self.origin), "direction": list(self.direction),
                   "weight": list(self.weight)}
        if self.kind == "shadow":
            d["light"] = self.light
            d["light_kind"] = self.light_kind
            d["distance"] = _finite(self.t)
            d["light_through"] = list(self.light_through)
            d["blocker"] = _object_dict(self) if self.prim >= 0 else None
            return d
        if self.prim >= 0:
            d["hit"] = {**_object_dict(self), "t": self.t, "material": self.material,
                        "normal": list(self.normal), "entering": self.entering}
        else:
            d["hit"] = None
            d["background"] = list(self.background or ZERO)
        d["factors"] = {"weight": list(self.weight), "kr": self.kr, "kt": self.kt}
        d["local_terms"] = {"ambient": list(self.ambient), "diffuse": list(self.diffuse),
                            "specular": list(self.specular), "emission": list(self.emission)}
        w = self.weight
        d["contribution"] = {
            "ambient": list(_mul(w, self.ambient)), "diffuse": list(_mul(w, self.diffuse)),
            "specular": list(_mul(w, self.specular)),
            "emission": list(_mul(w, self.emission)),
            "background": list(_mul(w, self.background)) if self.background else [0.0] * 3,
            "reflected": list(self.reflected), "transmitted": list(self.transmitted),
            "total": list(self.total)}
        d["total_internal_reflection"] = self.tir
        d["stop"] = list(self.stop)
        d["children"] = [c.to_dict() for c in self.children]
        return d


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


def _object_dict(n: RayNode) -> dict:
    return {"prim": n.prim, "prim_kind": n.prim_kind, "object": n.object,
            "object_name": n.object_name}


@dataclass
class RayTree:
    """The ray tree of one camera sample of pixel (x, y).

    total : linear RGB of this sample, summed from the rows as the kernel summed them
    pixel : the rendered pixel (the mean of ``spp`` samples), None where not known
    """

    x: int
    y: int
    sample: int
    spp: int
    position: tuple[float, float]  # where in the image plane the sample went (pixels)
    root: RayNode
    nodes: list[RayNode]
    total: Vec
    pixel: Vec | None
    counters: dict
    aa: str = "none"
    accel: str = ""
    truncated: bool = False

    def to_dict(self) -> dict:
        """JSON-ready data: the root object carries ``total``, the tree hangs off ``tree``."""
        return {"pixel": [self.x, self.y], "sample": self.sample,
                "samples_per_pixel": self.spp, "sample_position": list(self.position),
                "aa": self.aa, "accel": self.accel, "total": list(self.total),
                "pixel_value": list(self.pixel) if self.pixel is not None else None,
                "rays": len(self.nodes), "truncated": self.truncated,
                "counters": self.counters, "tree": self.root.to_dict()}

    def to_text(self) -> str:
        from scanray.inspect.explain_text import tree_text

        return tree_text(self)

    def to_svg(self) -> str:
        from scanray.inspect.explain_svg import tree_svg

        return tree_svg(self)

    def __repr__(self) -> str:
        return self.to_text()

    def _repr_html_(self) -> str:
        import html

        return (f"<div>{self.to_svg()}</div><details><summary>ray tree as text</summary>"
                f"<pre>{html.escape(self.to_text())}</pre></details>")


def _nodes_from_rows(rows: np.ndarray, S: tuple, object_names: list[str],
                     material_names: list[str]) -> list[RayNode]:
    """One :class:`RayNode` per record row, children linked, in row order."""
    kinds = S[L.S_PRIM_KIND]
    objs = S[L.S_PRIM_OBJ]
    lights = S[L.S_LIGHTS]
    nodes: list[RayNode] = []
    for i, r in enumerate(rows):
        kind = R.RAY_NAMES[int(r[R.REC_KIND])]
        pid = int(r[R.REC_PID])
        n = RayNode(index=i, kind=kind, depth=int(r[R.REC_DEPTH]), origin=_v(r, R.REC_ORIGIN),
                    direction=_v(r, R.REC_DIR), weight=_v(r, R.REC_WEIGHT),
                    t=float(r[R.REC_T]), prim=pid)
        if pid >= 0:
            n.object = int(objs[pid])
            n.prim_kind = L.KIND_NAMES[int(kinds[pid])]
            if n.object < len(object_names):
                n.object_name = object_names[n.object]
        if kind == "shadow":
            n.light = int(r[R.REC_LIGHT])
            if r[R.REC_AREA] > 0:  # an area light or emitter: one record for its rays
                n.light_kind = "area"
            else:
                lk = int(lights[n.light, L.LIGHT_KIND])
                n.light_kind = "point" if lk == L.LIGHT_POINT else "directional"
            n.light_through = _v(r, R.REC_TRANSMIT)
        elif pid >= 0:
            mi = int(r[R.REC_MAT])
            n.material = material_names[mi] if mi < len(material_names) else str(mi)
            n.normal = _v(r, R.REC_NORMAL)
            n.entering = bool(r[R.REC_ENTERING] > 0)
            n.ambient = _v(r, R.REC_AMBIENT)
            n.diffuse = _v(r, R.REC_DIFFUSE)
            n.specular = _v(r, R.REC_SPECULAR)
            n.emission = _v(r, R.REC_EMISSION)
            n.tir = bool(r[R.REC_TIR] > 0)
            n.kr = float(r[R.REC_KR]) + (float(r[R.REC_KT]) if n.tir else 0.0)
            n.kt = float(r[R.REC_KT])
        else:
            n.background = _v(r, R.REC_BACKGROUND)
        parent = int(r[R.REC_PARENT])
        if 0 <= parent < len(nodes):
            nodes[parent].children.append(n)
        nodes.append(n)
    return nodes


def _stop_reasons(n: RayNode, code: int) -> list[str]:
    """Why the branches this node could have spawned are missing (per branch, in words)."""
    if n.kind == "shadow":
        return []
    if n.prim < 0:
        return ["miss: background"]
    kinds = {c.kind for c in n.children}
    out = []
    if n.kr <= 0.0 and n.kt <= 0.0:
        return ["no secondary rays (kr = kt = 0)"]
    if code == R.STOP_MAX_DEPTH:
        return ["max depth"]
    if n.tir:
        out.append("total internal reflection: no transmitted ray")
    elif n.kt > 0.0 and "transmitted" not in kinds:
        out.append("transmitted ray: weight cut-off")
    if n.kr > 0.0 and "reflected" not in kinds:
        out.append("reflected ray: weight cut-off")
    return out


def _sum_subtrees(n: RayNode) -> Vec:
    """Fill reflected / transmitted / total of ``n`` and below (post-order)."""
    refl = ZERO
    trans = ZERO
    for c in n.children:
        if c.kind == "shadow":
            continue
        s = _sum_subtrees(c)
        if c.kind == "reflected":
            refl = _add(refl, s)
        else:
            trans = _add(trans, s)
    n.reflected = refl
    n.transmitted = trans
    n.total = _add(_add(n.local, refl), trans)
    return n.total


def row_sum(nodes: list[RayNode]) -> Vec:
    """The pixel sum in row order, term by term as the integrator added it."""
    r = g = b = 0.0
    for n in nodes:
        if n.kind == "shadow":
            continue
        w = n.weight
        if n.background is not None:
            r += w[0] * n.background[0]
            g += w[1] * n.background[1]
            b += w[2] * n.background[2]
        else:
            a, d, s, e = n.ambient, n.diffuse, n.specular, n.emission
            r += w[0] * (a[0] + d[0] + s[0] + e[0])
            g += w[1] * (a[1] + d[1] + s[1] + e[1])
            b += w[2] * (a[2] + d[2] + s[2] + e[2])
    return (r, g, b)


def build_tree(rows: np.ndarray, S: tuple, object_names: list[str],
               material_names: list[str]) -> tuple[RayNode, list[RayNode]]:
    """The tree of record rows ``rows`` ((n, REC_N) float64, row 0 the camera ray)."""
    if len(rows) == 0:
        raise ValueError("empty ray record")
    nodes = _nodes_from_rows(rows, S, object_names, material_names)
    for n, r in zip(nodes, rows, strict=True):
        n.stop = _stop_reasons(n, int(r[R.REC_STOP]))
    _sum_subtrees(nodes[0])
    return nodes[0], nodes


def check_pixel(x, y, w: int, h: int) -> None:
    """SceneError unless (x, y) are integers inside a w x h image."""
    for name, v in (("x", x), ("y", y)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise SceneError(f"must be an integer, got {v!r}", "explain", name)
    if not (0 <= x < w and 0 <= y < h):
        raise SceneError(f"pixel ({x}, {y}) is outside the {w}x{h} image "
                         f"(x in 0..{w - 1} from the left, y in 0..{h - 1} from the top)",
                         "explain", "pixel")


def _check_pixel(job, x: int, y: int, sample: int) -> int:
    if isinstance(sample, bool) or not isinstance(sample, (int, np.integer)):
        raise SceneError(f"must be an integer, got {sample!r}", "explain", "sample")
    check_pixel(x, y, job.width, job.height)
    spp = int(job.settings[SET_SPP])
    if not 0 <= sample < spp:
        raise SceneError(f"sample {sample} does not exist: the pixel has {spp} sample(s) "
                         f"(0..{spp - 1})", "explain", "sample")
    if job.options.get("renderer") == "raster":
        raise SceneError("explain follows ray trees: use the ray tracer (--renderer raytrace)",
                         "explain", "renderer")
    if job.options.get("renderer") == "radiosity":
        raise SceneError("a radiosity pixel has no ray tree: explain a radiosity render's "
                         "result (RenderResult.explain, scanray.radiosity.explain)", "explain",
                         "renderer")
    return spp


def _trace_sample(job):
    """The kernel of one recorded sample, compiled for the job's accelerator."""
    from scanray.accel.traverse import specialised
    from scanray.raytrace.kernel import trace_sample

    return specialised(trace_sample, job.accel)


def record_sample(job, x: int, y: int, sample: int = 0,
                  rows: int | None = None) -> tuple[Vec, np.ndarray, np.ndarray, bool]:
    """Trace sample ``sample`` of pixel (x, y) of a prepared :class:`scanray.job.Job`,
    recording its rays. Returns (rgb, rows (n, REC_N) float64, counters (N_COUNTERS,)
    int64, truncated)."""
    trace_sample = _trace_sample(job)
    rows = REC_ROWS_START if rows is None else rows
    while True:
        rec = np.zeros((rows, R.REC_N))
        rgb, n, cnt = trace_sample(job.accel, job.packed.arrays, job.cam, job.settings,
                                   int(x), int(y), int(sample), rec)
        if n < rows or rows >= REC_ROWS_MAX:
            return tuple(float(c) for c in rgb), rec[:n].copy(), cnt, n >= rows
        rows = min(rows * 8, REC_ROWS_MAX)


def pixel_mean(job, x: int, y: int) -> Vec:
    """The rendered value of pixel (x, y) for stratified sampling: the mean of its samples,
    added in the render kernel's order."""
    trace_sample = _trace_sample(job)
    spp = int(job.settings[SET_SPP])
    empty = np.zeros((0, R.REC_N))
    r = g = b = 0.0
    for si in range(spp):
        c, _, _ = trace_sample(job.accel, job.packed.arrays, job.cam, job.settings, int(x),
                               int(y), si, empty)
        r += c[0]
        g += c[1]
        b += c[2]
    inv = 1.0 / spp
    return (r * inv, g * inv, b * inv)


def explain(job, x: int, y: int, sample: int = 0, image: np.ndarray | None = None) -> RayTree:
    """The ray tree of camera sample ``sample`` of pixel (x, y) (column from the left, row
    from the top) of a prepared job (``render(...).job`` or :func:`scanray.job.prepare`).

    ``image``: the rendered (H, W, 3) frame, if there is one, for the pixel value; otherwise
    it is computed (stratified sampling) or left None (adaptive sampling).
    """
    from scanray.raytrace.samples import stratified_offset

    spp = _check_pixel(job, x, y, sample)
    rgb, rows, cnt, truncated = record_sample(job, x, y, sample)
    root, nodes = build_tree(rows, job.packed.arrays, list(job.packed.object_names),
                             list(job.packed.material_names))
    total = row_sum(nodes)
    aa = {v: k for k, v in AA_MODES.items()}[int(job.settings[SET_AA])]
    if image is not None:
        pixel = tuple(float(c) for c in image[y, x])
    elif aa == "adaptive":
        pixel = None
    elif spp == 1:
        pixel = rgb
    else:
        pixel = pixel_mean(job, x, y)
    ox, oy = stratified_offset(x, y, sample, spp, job.settings[SET_JITTER] > 0.0,
                               int(job.settings[SET_SEED]))
    return RayTree(x=int(x), y=int(y), sample=int(sample), spp=spp, position=(x + ox, y + oy),
                   root=root, nodes=nodes, total=total, pixel=pixel,
                   counters=stats.to_dict(cnt[None, :]), aa=aa,
                   accel=str(job.options.get("accel", "")), truncated=truncated)
