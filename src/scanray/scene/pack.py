"""Flatten a :class:`Scene` once into numeric arrays (struct of arrays) for the kernels."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from scanray.errors import SceneError
from scanray.geometry.axial import axial_boxes
from scanray.scene import layout as L
from scanray.scene import model as m
from scanray.scene.nogc import gc_paused
from scanray.tolerances import CIRCLE_REL


def newell_normal(verts: np.ndarray) -> np.ndarray:
    """Newell's area-weighted normal of a (possibly concave) polygon (unnormalised)."""
    nxt = np.roll(verts, -1, axis=0)
    return np.array([
        np.sum((verts[:, 1] - nxt[:, 1]) * (verts[:, 2] + nxt[:, 2])),
        np.sum((verts[:, 2] - nxt[:, 2]) * (verts[:, 0] + nxt[:, 0])),
        np.sum((verts[:, 0] - nxt[:, 0]) * (verts[:, 1] + nxt[:, 1])),
    ])


@dataclass
class PackedScene:
    """The scene as arrays. ``arrays`` is the tuple ``S`` every kernel takes."""

    arrays: tuple
    material_names: list[str]
    object_names: list[str]
    background: np.ndarray
    ambient: np.ndarray
    bounds: np.ndarray  # (2, 3) of the bounded primitives (zeros if none)
    info: dict = field(default_factory=dict)

    @property
    def n_prims(self) -> int:
        return len(self.arrays[L.S_PRIM_KIND])

    def prim_bounds(self) -> np.ndarray:
        """(n_bounded, 6) float64 min/max box of every bounded primitive, in S_BOUNDED order."""
        return prim_bounds(self.arrays)

    @property
    def nbytes(self) -> int:
        return int(sum(a.nbytes for a in self.arrays))


def triangle_corners(S: tuple, rows=None) -> np.ndarray:
    """(k, 9) float64 v0, v1, v2 of triangle rows ``rows`` of S[S_TRI] (all when None)."""
    F = S[L.S_TRI] if rows is None else S[L.S_TRI][rows]
    return S[L.S_VERTS][F].reshape(-1, 9)


def corner_attributes(S: tuple, pids: np.ndarray, column: int) -> np.ndarray:
    """Per-corner shading normals (``column`` 0: (k, 9)) or uvs (1: (k, 6)) of triangle
    ``pids``, which must all have them (FLAG_SMOOTH / FLAG_UV)."""
    table = S[L.S_TRI_NORMALS] if column == 0 else S[L.S_TRI_UV]
    rows = S[L.S_TRI][S[L.S_PRIM_REF][pids]] \
        + S[L.S_OBJ_ATTR][S[L.S_PRIM_OBJ][pids], column][:, None]
    return table[rows].reshape(len(pids), -1)


def prim_bounds(S: tuple, pids: np.ndarray | None = None) -> np.ndarray:
    """Boxes of the bounded primitives ``pids`` (default ``S[S_BOUNDED]``, in its order).

    The plain NumPy reading of ``accel.bvh_build.prim_boxes`` (the builds use that one);
    kept as the reference the tests hold it to.
    """
    bounded = S[L.S_BOUNDED] if pids is None else pids
    kind = S[L.S_PRIM_KIND][bounded]
    ref = S[L.S_PRIM_REF][bounded]
    out = np.empty((len(bounded), 6))
    sel = kind == L.SPHERE
    if sel.any():
        s = S[L.S_SPH][ref[sel]]
        out[sel, :3] = s[:, :3] - s[:, 3:4]
        out[sel, 3:] = s[:, :3] + s[:, 3:4]
    sel = kind == L.TRIANGLE
    if sel.any():
        t = triangle_corners(S, ref[sel]).reshape(-1, 3, 3)
        out[sel, :3] = t.min(axis=1)
        out[sel, 3:] = t.max(axis=1)
    sel = kind == L.BOX
    if sel.any():
        out[sel] = S[L.S_BOX][ref[sel]]
    for k in (L.CYLINDER, L.CONE, L.DISC):
        sel = kind == k
        if sel.any():
            out[sel] = axial_boxes(*axial_params(S, k, ref[sel]))
    sel = np.flatnonzero(kind == L.POLYGON)
    if len(sel):
        info = S[L.S_POLY_INFO]
        verts = S[L.S_POLY_VERTS]
        for k in sel:
            a, n = info[ref[k]]
            out[k, :3] = verts[a:a + n].min(axis=0)
            out[k, 3:] = verts[a:a + n].max(axis=0)
    return out


def scene_bounds(S: tuple) -> np.ndarray:
    """(2, 3) min and max over the bounded primitives (zeros if none), without a box per
    triangle or sphere: a mesh contributes the vertices its faces use, the spheres their
    table."""
    bounded = S[L.S_BOUNDED]
    if not len(bounded):
        return np.zeros((2, 3))
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    V = S[L.S_VERTS]
    if len(S[L.S_TRI]):
        used = np.zeros(len(V), np.bool_)
        used[S[L.S_TRI].ravel()] = True
        pts = V if used.all() else V[used]
        lo = np.minimum(lo, pts.min(axis=0))
        hi = np.maximum(hi, pts.max(axis=0))
    sph = S[L.S_SPH]  # every row a sphere primitive's: their boxes without a table of them
    if len(sph):
        lo = np.minimum(lo, (sph[:, :3] - sph[:, 3:4]).min(axis=0))
        hi = np.maximum(hi, (sph[:, :3] + sph[:, 3:4]).max(axis=0))
    kinds = S[L.S_PRIM_KIND][bounded]
    others = bounded[(kinds != L.TRIANGLE) & (kinds != L.SPHERE)]
    if len(others):
        pb = prim_bounds(S, others)
        lo = np.minimum(lo, pb[:, :3].min(axis=0))
        hi = np.maximum(hi, pb[:, 3:].max(axis=0))
    return np.array([lo, hi])


def axial_params(S: tuple, kind: int, ref: np.ndarray) -> tuple:
    """The end circles of rows ``ref`` of the cylinder, cone or disc table, the form every
    bound is built from (:mod:`scanray.geometry.axial`): base (n, 3), unit axis (n, 3),
    height (n,), base radius (n,), cap radius (n,), float64, contiguous. A disc is one
    circle: height 0, both radii its radius (its hole does not shrink its bounds)."""
    c = np.ascontiguousarray
    if kind == L.CYLINDER:
        t = S[L.S_CYL][ref]
        return (c(t[:, L.CYL_BASE:L.CYL_BASE + 3]), c(t[:, L.CYL_AXIS:L.CYL_AXIS + 3]),
                c(t[:, L.CYL_HEIGHT]), c(t[:, L.CYL_RADIUS]), c(t[:, L.CYL_RADIUS]))
    if kind == L.CONE:
        t = S[L.S_CONE][ref]
        return (c(t[:, L.CONE_BASE:L.CONE_BASE + 3]), c(t[:, L.CONE_AXIS:L.CONE_AXIS + 3]),
                c(t[:, L.CONE_HEIGHT]), c(t[:, L.CONE_R0]), c(t[:, L.CONE_R1]))
    t = S[L.S_DISC][ref]
    return (c(t[:, L.DISC_CENTER:L.DISC_CENTER + 3]), c(t[:, L.DISC_NORMAL:L.DISC_NORMAL + 3]),
            np.zeros(len(t)), c(t[:, L.DISC_RADIUS]), c(t[:, L.DISC_RADIUS]))


def perpendicular(a: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to the unit vector ``a`` (a cylinder's phi = 0)."""
    t = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
    return t / np.linalg.norm(t)


def circle_scale(lin: np.ndarray, axis: np.ndarray, right: bool) -> float | None:
    """The factor by which the 3x3 linear map ``lin`` scales circles about the unit ``axis``,
    or None where it makes them ellipses -- a non-uniform scale across the axis, a shear --
    or, with ``right``, tilts the axis off their plane's normal (an oblique cylinder).

    Two perpendicular radii must map to perpendicular vectors of equal length (and, right,
    perpendicular to the axis's image), within CIRCLE_REL.
    """
    e1 = perpendicular(axis)
    e2 = np.cross(axis, e1)
    u1, u2, w = lin @ e1, lin @ e2, lin @ axis
    l1, l2 = float(np.linalg.norm(u1)), float(np.linalg.norm(u2))
    tol = CIRCLE_REL * max(l1, l2)
    if abs(l1 - l2) > tol or abs(float(u1 @ u2)) > tol * max(l1, l2):
        return None
    if right:
        lw = float(np.linalg.norm(w))
        if max(abs(float(u1 @ w)), abs(float(u2 @ w))) > tol * lw:
            return None
    return l1


def _axial_row(o: m.Object, xf: np.ndarray | None, where: str, source: str) -> list[float]:
    """The packed row of a Cylinder, Cone or Disc under the world_from_object matrix xf.

    A transform that keeps the shape circular moves its end points and scales its radii
    (:func:`circle_scale`); any other is refused: the quadric routines know only circular
    shapes, and a silent tessellation would change what the ray tracer draws."""
    if isinstance(o, m.Disc):
        p0 = np.asarray(o.center, dtype=float)
        axis = np.asarray(o.normal, dtype=float)
        p1 = p0
    else:
        p0, p1 = np.asarray(o.base, dtype=float), np.asarray(o.cap, dtype=float)
        axis = p1 - p0
    axis = axis / np.linalg.norm(axis)
    ref = perpendicular(axis)
    s = 1.0
    if xf is not None:
        s = circle_scale(xf[:3, :3], axis, not isinstance(o, m.Disc))
        if s is None:
            raise SceneError(f"a {o.kind} must stay circular: scale it uniformly or along its "
                             f"axis only, with no shear (got scale {list(o.transform.scale)})",
                             source, where)
        ref = xf[:3, :3] @ ref
        p0, p1 = _xform_points(xf, np.array([p0, p1]))
        axis = _xform_normals(xf, axis[None])[0] if isinstance(o, m.Disc) else p1 - p0
        axis = axis / np.linalg.norm(axis)
        ref = ref - (ref @ axis) * axis
        ref = ref / np.linalg.norm(ref)
    if isinstance(o, m.Disc):
        if not (o.radius > 0.0 and 0.0 <= o.hole_radius < o.radius):
            raise SceneError(f"a disc needs 0 <= hole_radius < radius, got {o.hole_radius:g} "
                             f"and {o.radius:g}", source, where)
        return [*p0, *axis, o.radius * s, o.hole_radius * s, *ref]
    h = float(np.linalg.norm(p1 - p0))
    if isinstance(o, m.Cylinder):
        radii = [o.radius * s]
        ok = o.radius > 0.0
    else:
        radii = [o.base_radius * s, o.cap_radius * s]
        ok = min(o.base_radius, o.cap_radius) >= 0.0 and max(o.base_radius, o.cap_radius) > 0.0
    if not (h > 0.0 and ok):
        raise SceneError(f"a degenerate {o.kind} (zero height or radius)", source, where)
    return [*p0, *axis, h, *radii, *ref, 0.0 if o.open else 1.0]


def _material_row(mt: m.Material, tex_index: int) -> np.ndarray:
    row = np.zeros(L.MAT_N)
    row[L.MAT_COLOR:L.MAT_COLOR + 3] = mt.color
    row[L.MAT_COLOR2:L.MAT_COLOR2 + 3] = mt.color2
    row[L.MAT_PATTERN] = {"solid": L.PATTERN_SOLID, "checker": L.PATTERN_CHECKER,
                          "texture": L.PATTERN_TEXTURE}[mt.pattern]
    row[L.MAT_SCALE] = mt.scale
    row[L.MAT_KA], row[L.MAT_KD], row[L.MAT_KS] = mt.ka, mt.kd, mt.ks
    row[L.MAT_SHININESS] = mt.shininess
    row[L.MAT_KR], row[L.MAT_KT], row[L.MAT_IOR] = mt.kr, mt.kt, mt.ior
    row[L.MAT_TEXTURE] = tex_index
    row[L.MAT_TWO_SIDED] = 1.0 if mt.two_sided else 0.0
    row[L.MAT_FILTER], row[L.MAT_TRANSMIT] = mt.filter, mt.transmit
    row[L.MAT_SPECULAR], row[L.MAT_ROUGHNESS] = mt.specular, mt.roughness
    row[L.MAT_BRILLIANCE], row[L.MAT_METALLIC] = mt.brilliance, mt.metallic
    row[L.MAT_FADE_DIST], row[L.MAT_FADE_POW] = mt.fade_distance, mt.fade_power
    row[L.MAT_CASTS] = 1.0 if mt.casts_shadow else 0.0
    row[L.MAT_PASSES] = 1.0 if (mt.kt > 0 or mt.filter > 0 or mt.transmit > 0
                                or not mt.casts_shadow) else 0.0
    row[L.MAT_EXT] = 1.0 if (mt.filter > 0 or mt.transmit > 0 or mt.specular > 0
                             or mt.brilliance != 1.0 or mt.metallic > 0) else 0.0
    if mt.pattern_matrix is not None:
        row[L.MAT_PATTERN_XF] = 1.0
        row[L.MAT_PXF:L.MAT_PXF + 12] = mt.pattern_matrix
    row[L.MAT_EMISSION:L.MAT_EMISSION + 3] = mt.emission
    return row


def _xform_points(mat: np.ndarray | None, p: np.ndarray) -> np.ndarray:
    if mat is None:
        return p
    return p @ mat[:3, :3].T + mat[:3, 3]


def _xform_normals(mat: np.ndarray | None, n: np.ndarray) -> np.ndarray:
    if mat is None:
        return n
    out = n @ np.linalg.inv(mat[:3, :3])  # inverse transpose, applied to row vectors
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def _box_triangles(lo, hi) -> np.ndarray:
    """12 outward-wound triangles of an axis-aligned box, (12, 3, 3)."""
    c = np.array([[lo[0] if i & 1 == 0 else hi[0], lo[1] if i & 2 == 0 else hi[1],
                   lo[2] if i & 4 == 0 else hi[2]] for i in range(8)])
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    tris = []
    for a, b, cc, d in quads:
        tris += [(a, b, cc), (a, cc, d)]
    return c[np.array(tris)]


def load_texture(path: str) -> np.ndarray:
    """An image file as (h, w, 3) linear float RGB (sRGB decoded)."""
    from PIL import Image

    from scanray.image.tonemap import srgb_to_linear

    with Image.open(path) as im:
        a = np.asarray(im.convert("RGB"), dtype=np.float64) / 255.0
    return srgb_to_linear(a)


def pack(scene: m.Scene) -> PackedScene:
    """Flatten ``scene``: one row per primitive, meshes split into their triangles."""
    with gc_paused():  # a scene of 100,000 objects: see scene/nogc.py
        return _pack(scene)


def object_name(o: m.Object, oi: int) -> str:
    """Object ``oi``'s name in the packed scene: its own, else its kind and index."""
    return o.name or f"{o.kind}[{oi}]"


#: untransformed spheres in a row from which pack() takes them in one step
STRETCH_MIN = 64


def _sphere_stretches(objects: list) -> dict[int, int]:
    """{first: end} of the stretches of STRETCH_MIN or more consecutive objects that are
    spheres without a transform."""
    plain = np.fromiter((type(o) is m.Sphere and o.transform is None for o in objects),
                        bool, len(objects))
    edges = np.flatnonzero(np.diff(np.concatenate([[False], plain, [False]]).astype(np.int8)))
    return {int(a): int(b) for a, b in zip(edges[::2], edges[1::2], strict=True)
            if b - a >= STRETCH_MIN}


def _sphere_stretch(objects: list, first: int, end: int, oi: int, n_sph: int,
                    mat_index: dict, names: list) -> tuple[np.ndarray, np.ndarray]:
    """Objects [first, end) of the list (untransformed spheres; objects oi.. of the scene)
    as the (k, 4) rows of S_SPH and the (k, 6) runs of _pack, one run a sphere as the loop
    would make them; their names are appended to ``names``."""
    run = objects[first:end]
    k = len(run)
    names.extend([object_name(o, i) for i, o in enumerate(run, oi)])
    block = np.empty((k, 4))
    block[:, :3] = [o.center for o in run]
    block[:, 3] = np.fromiter((o.radius for o in run), np.float64, k)
    mats = np.fromiter((mat_index[o.material] for o in run), np.int64, k)
    return block, _sphere_each(n_sph, mats, oi)


def _sphere_each(n_sph: int, mats: np.ndarray, oi: int) -> np.ndarray:
    """The (k, 6) runs of _pack of k spheres from row ``n_sph`` on, each its own object
    from ``oi`` on, of materials ``mats``."""
    k = len(mats)
    rb = np.empty((k, 6), np.int64)
    rb[:, 0] = L.SPHERE
    rb[:, 1] = np.arange(n_sph, n_sph + k)
    rb[:, 2] = 1
    rb[:, 3] = mats
    rb[:, 4] = np.arange(oi, oi + k)
    rb[:, 5] = L.FLAG_CLOSED
    return rb


def _pack(scene: m.Scene) -> PackedScene:
    # materials, and the textures they name (each image once)
    mat_names = list(scene.materials)
    mat_index = {n: i for i, n in enumerate(mat_names)}
    textures: list[np.ndarray] = []
    tex_wrap: list[int] = []  # 0 repeat, 1 clamp (S_TEX_INFO column 3)
    tex_of: dict[tuple[str, str], int] = {}
    mat_rows = []
    for name in mat_names:
        mt = scene.materials[name]
        ti = -1
        if mt.pattern == "texture" and mt.texture:
            key = (mt.texture, mt.wrap)
            if key not in tex_of:
                try:
                    textures.append(load_texture(mt.texture))
                except (OSError, ValueError) as e:
                    raise SceneError(f"cannot read texture {mt.texture!r}: {e}", scene.source,
                                     f"materials.{name}.texture") from None
                tex_of[key] = len(textures) - 1
                tex_wrap.append(1 if mt.wrap == "clamp" else 0)
            ti = tex_of[key]
        mat_rows.append(_material_row(mt, ti))

    sph, pln, boxes = [], [], []
    cyls, cones, discs = [], [], []
    sph_blocks: list[tuple[int, np.ndarray]] = []  # (rows of sph before it, (k, 4) block)
    n_sph = 0  # rows so far: len(sph) plus the blocks' rows
    # meshes: vertices once each, faces as rows of vertex indices; normals and uvs only for
    # the meshes that have them (S_OBJ_ATTR maps a vertex row to their rows)
    verts, tri, tri_n, tri_uv = [], [], [], []
    attr: list[tuple[int, int, int]] = []  # (object, S_OBJ_ATTR column, value)
    n_verts = n_normals = n_uvs = 0
    poly_verts, poly_info, poly_plane = [], [], []
    # one run of primitives per object: (kind, first row, count, material, object, flags);
    # expanded to per-primitive arrays once at the end (a scene of 100,000 spheres must not
    # build 500,000 tiny arrays)
    runs: list[tuple[int, int, int, int, int, int]] = []
    run_blocks: list[np.ndarray] = []  # (k, 6) runs made in bulk, in order with runs'
    n_poly_verts = 0
    n_tris = 0

    def add(kind, ref, mat, obj, flag=0, count=1):
        runs.append((kind, ref, count, mat, obj, flag))

    def add_block(block):
        """Runs made in bulk ((k, 6)), after those added one at a time so far."""
        run_blocks.append(np.asarray(runs, np.int64).reshape(-1, 6))
        run_blocks.append(block)
        runs.clear()

    # every object into its kind's rows, and one run of primitive ids; a long stretch of
    # untransformed spheres (a file of 100,000 sphere tables) in one NumPy step
    names = []
    bulk = _sphere_stretches(scene.objects)
    skip_to = 0
    shift = 0  # objects so far beyond the list's entries (Spheres.separate: k an entry)
    for li, o in enumerate(scene.objects):
        if li < skip_to:
            continue
        oi = li + shift  # the object's index in the scene
        if li in bulk:
            skip_to = bulk[li]
            block, rb = _sphere_stretch(scene.objects, li, skip_to, oi, n_sph, mat_index,
                                        names)
            sph_blocks.append((len(sph), block))
            add_block(rb)
            n_sph += len(block)
            continue
        if isinstance(o, m.Spheres) and o.separate:
            names.extend([o.name] * len(o.radii) if o.name else
                         [f"sphere[{j}]" for j in range(oi, oi + len(o.radii))])
            shift += len(o.radii) - 1
        else:
            names.append(object_name(o, oi))
        mi = mat_index[o.material]
        xf = o.transform.matrix() if o.transform is not None and not o.transform.is_identity \
            else None
        if isinstance(o, m.Sphere):
            if xf is None:
                sph.append([*o.center, o.radius])
            else:
                c = _xform_points(xf, np.array([o.center]))[0]
                sph.append([*c, o.radius * abs(o.transform.scale[0])])
            add(L.SPHERE, n_sph, mi, oi, L.FLAG_CLOSED)
            n_sph += 1
        elif isinstance(o, m.Spheres):
            k = len(o.radii)
            block = np.empty((k, 4))
            block[:, :3] = _xform_points(xf, o.centers)
            block[:, 3] = o.radii * (abs(o.transform.scale[0]) if xf is not None else 1.0)
            sph_blocks.append((len(sph), block))
            mats = None if o.material_index is None else \
                np.array([mat_index[p] for p in o.palette], np.int64)[o.material_index]
            if o.separate:  # one run a sphere, as its tables would make
                add_block(_sphere_each(n_sph, np.full(k, mi) if mats is None else mats, oi))
            # else one run per stretch of spheres sharing a material
            elif mats is None:
                add(L.SPHERE, n_sph, mi, oi, L.FLAG_CLOSED, count=k)
            else:
                cut = np.flatnonzero(np.diff(mats)) + 1
                first = np.concatenate([[0], cut])
                size = np.diff(np.concatenate([first, [k]]))
                block = np.empty((len(first), 6), np.int64)
                block[:, 0] = L.SPHERE
                block[:, 1] = first + n_sph
                block[:, 2] = size
                block[:, 3] = mats[first]
                block[:, 4] = oi
                block[:, 5] = L.FLAG_CLOSED
                add_block(block)
            n_sph += k
        elif isinstance(o, m.Plane):
            p = _xform_points(xf, np.array([o.point]))[0]
            n = _xform_normals(xf, np.array([o.normal], dtype=float))[0]
            n = n / np.linalg.norm(n)
            add(L.PLANE, len(pln), mi, oi)
            pln.append([*p, *n])
        elif isinstance(o, m.Polygon):
            v = _xform_points(xf, o.vertices)
            n = newell_normal(v)
            n = n / np.linalg.norm(n)
            add(L.POLYGON, len(poly_info), mi, oi)
            poly_info.append([n_poly_verts, len(v)])
            poly_plane.append([*n, float(n @ v[0])])
            poly_verts.append(v)
            n_poly_verts += len(v)
        elif isinstance(o, (m.Cylinder, m.Cone, m.Disc)):
            row = _axial_row(o, xf, f"objects[{oi}]", scene.source)
            if isinstance(o, m.Disc):
                add(L.DISC, len(discs), mi, oi)
                discs.append(row)
            else:
                table, kind = (cyls, L.CYLINDER) if isinstance(o, m.Cylinder) else \
                    (cones, L.CONE)
                add(kind, len(table), mi, oi, 0 if o.open else L.FLAG_CLOSED)
                table.append(row)
        elif isinstance(o, m.Box) and xf is None:
            add(L.BOX, len(boxes), mi, oi, L.FLAG_CLOSED)
            boxes.append([*o.min, *o.max])
        else:
            # meshes, and boxes under a transform (no longer axis-aligned): triangles
            if isinstance(o, m.Box):
                v = _xform_points(xf, _box_triangles(o.min, o.max).reshape(-1, 3))
                f = np.arange(len(v)).reshape(-1, 3)
                fl = L.FLAG_CLOSED
            else:
                v = _xform_points(xf, o.vertices)
                f = o.faces
                fl = L.FLAG_CLOSED if o.closed else 0
                vn = o.normals
                if vn is None and o.smooth:
                    vn = vertex_normals(o.vertices, o.faces)
                if vn is not None:
                    tri_n.append(_xform_normals(xf, vn))
                    attr.append((oi, 0, n_normals - n_verts))
                    n_normals += len(vn)
                    fl |= L.FLAG_SMOOTH
                if o.uvs is not None:
                    tri_uv.append(o.uvs)
                    attr.append((oi, 1, n_uvs - n_verts))
                    n_uvs += len(o.uvs)
                    fl |= L.FLAG_UV
            add(L.TRIANGLE, n_tris, mi, oi, fl, count=len(f))
            n_tris += len(f)
            tri.append(np.asarray(f, dtype=np.int64) + n_verts)
            verts.append(v)
            n_verts += len(v)

    def cat(rows, cols, dtype=np.float64):
        if not rows:
            return np.zeros((0, cols), dtype=dtype)
        if isinstance(rows[0], np.ndarray) and rows[0].ndim == 2:
            return np.concatenate(rows, dtype=dtype)  # one copy, converted on the way
        return np.ascontiguousarray(np.asarray(rows, dtype=dtype).reshape(-1, cols))

    # the runs expanded to per-primitive kind and row
    r = np.concatenate([*run_blocks, np.asarray(runs, dtype=np.int64).reshape(-1, 6)])
    counts = r[:, 2]
    prim_kind = np.repeat(r[:, 0], counts)
    # row within the kind's table: the run's first row plus the offset inside the run
    starts = np.cumsum(counts) - counts
    prim_ref = np.repeat(r[:, 1] - starts, counts) + np.arange(counts.sum(), dtype=np.int64)
    if n_verts >= 2**31 or len(prim_ref) >= 2**31:
        raise SceneError(f"{len(prim_ref):,} primitives, {n_verts:,} vertices: at most "
                         f"{2**31 - 1:,} of each", scene.source)
    # textures as one texel table, lights as rows
    tex_info = np.zeros((len(textures), 4), np.int64)
    off = 0
    for i, t in enumerate(textures):
        tex_info[i] = (off, t.shape[1], t.shape[0], tex_wrap[i])
        off += t.shape[0] * t.shape[1]
    texels = np.concatenate([t.reshape(-1, 3) for t in textures]) if textures else \
        np.zeros((0, 3))
    light_rows = np.zeros((len(scene.lights), L.LIGHT_N))
    for i, lt in enumerate(scene.lights):
        light_rows[i, L.LIGHT_KIND] = L.LIGHT_DIRECTIONAL if lt.kind == "directional" \
            else L.LIGHT_POINT
        light_rows[i, L.LIGHT_POS:L.LIGHT_POS + 3] = lt.position
        dvec = np.asarray(lt.direction, dtype=float)
        light_rows[i, L.LIGHT_DIR:L.LIGHT_DIR + 3] = dvec / np.linalg.norm(dvec)
        light_rows[i, L.LIGHT_COLOR:L.LIGHT_COLOR + 3] = lt.color
        light_rows[i, L.LIGHT_FALLOFF] = 1.0 if lt.falloff == "inverse_square" else 0.0
        light_rows[i, L.LIGHT_SHADOWLESS] = 0.0 if lt.shadows else 1.0
        light_rows[i, L.LIGHT_NO_HIGHLIGHTS] = 0.0 if lt.highlights else 1.0
        if lt.fade_distance > 0 and lt.fade_power > 0:
            light_rows[i, L.LIGHT_FADE_DIST] = lt.fade_distance
            light_rows[i, L.LIGHT_FADE_POW] = lt.fade_power
        axis = np.subtract(lt.point_at, lt.position)
        if lt.kind == "spot" and np.linalg.norm(axis) > 0:
            light_rows[i, L.LIGHT_DIR:L.LIGHT_DIR + 3] = axis / np.linalg.norm(axis)
            light_rows[i, L.LIGHT_SPOT] = 1.0
            light_rows[i, L.LIGHT_SPOT_COS_RADIUS] = np.cos(np.radians(lt.spot_radius))
            light_rows[i, L.LIGHT_SPOT_COS_FALLOFF] = np.cos(np.radians(lt.spot_falloff))
            light_rows[i, L.LIGHT_SPOT_TIGHTNESS] = lt.spot_tightness
        light_rows[i, L.LIGHT_AREA_U:L.LIGHT_AREA_U + 3] = lt.area_axis1
        light_rows[i, L.LIGHT_AREA_V:L.LIGHT_AREA_V + 3] = lt.area_axis2
        light_rows[i, L.LIGHT_AREA_NU:L.LIGHT_AREA_NV + 1] = lt.area_size
        light_rows[i, L.LIGHT_AREA_JITTER] = 1.0 if lt.area_jitter else 0.0
        light_rows[i, L.LIGHT_AREA_ILLUM] = 1.0 if lt.area_illumination else 0.0

    # the scene tuple S (scene/layout.py)
    S = [None] * L.S_N
    S[L.S_SPH] = cat(sph, 4)
    if sph_blocks:  # the array-form spheres, in place among the single ones
        parts, at = [], 0
        for before, block in sph_blocks:
            parts += [S[L.S_SPH][at:before], block]
            at = before
        S[L.S_SPH] = np.ascontiguousarray(np.concatenate(parts + [S[L.S_SPH][at:]]))
    S[L.S_PLN] = cat(pln, 6)
    S[L.S_TRI] = cat(tri, 3, np.int32)
    S[L.S_POLY_VERTS] = cat(poly_verts, 3)
    S[L.S_POLY_INFO] = cat(poly_info, 2, np.int64)
    S[L.S_POLY_PLANE] = cat(poly_plane, 4)
    S[L.S_BOX] = cat(boxes, 6)
    # per-primitive columns in the narrowest type that holds them (they are most of the
    # memory of a mesh after its vertices): kinds and flags in a byte, rows in 32 bits
    S[L.S_PRIM_KIND] = prim_kind.astype(np.int8)
    S[L.S_PRIM_REF] = prim_ref.astype(np.int32)
    S[L.S_PRIM_MAT] = np.repeat(r[:, 3], counts).astype(np.int32)
    S[L.S_PRIM_OBJ] = np.repeat(r[:, 4], counts).astype(np.int32)
    S[L.S_PRIM_FLAGS] = np.repeat(r[:, 5], counts).astype(np.int8)
    S[L.S_UNBOUNDED] = np.flatnonzero(prim_kind == L.PLANE).astype(np.int32)
    S[L.S_MAT] = cat(mat_rows, L.MAT_N)
    S[L.S_LIGHTS] = np.ascontiguousarray(light_rows)
    S[L.S_TRI_NORMALS] = cat(tri_n, 3)
    S[L.S_TRI_UV] = cat(tri_uv, 2)
    S[L.S_TEX_INFO] = tex_info
    S[L.S_TEX_TEXELS] = np.ascontiguousarray(texels, dtype=np.float64)
    S[L.S_CYL] = cat(cyls, L.CYL_N)
    S[L.S_CONE] = cat(cones, L.CONE_N)
    S[L.S_DISC] = cat(discs, L.DISC_N)
    S[L.S_VERTS] = cat(verts, 3)
    S[L.S_BOUNDED] = bounded_pids(prim_kind, prim_ref, S[L.S_TRI], S[L.S_VERTS])
    obj_attr = np.zeros((len(scene.objects) + shift, 2), np.int64)
    for oi, col, value in attr:
        obj_attr[oi, col] = value
    S[L.S_OBJ_ATTR] = obj_attr
    S[L.S_EMIT] = np.zeros((0, L.EMIT_N))
    S[L.S_EMITTERS] = np.zeros((0, L.EMITTERS_N))
    S[L.S_RAD_TRI], S[L.S_RAD_VL] = np.zeros((0, L.RAD_N)), np.zeros((0, 9))
    S[L.S_RAD_GRID], S[L.S_RAD_CELLS] = np.zeros(8), np.zeros(1, np.int64)
    S[L.S_RAD_ITEMS] = np.zeros(0, np.int32)
    S[L.S_SKY] = sky_table(scene.render.sky)
    S = tuple(S)
    check_degenerate(S, scene.source)
    packed = PackedScene(arrays=S, material_names=mat_names, object_names=names,
                         background=np.asarray(scene.render.background, dtype=np.float64),
                         ambient=np.asarray(scene.render.ambient, dtype=np.float64),
                         bounds=scene_bounds(S))
    if (S[L.S_MAT][:, L.MAT_EMISSION:L.MAT_EMISSION + 3] > 0).any():
        # emitters as area lights (shading/emitters.py); imported here only when used
        from scanray.shading.emitters import emitter_tables

        S = list(S)
        S[L.S_EMIT], S[L.S_EMITTERS] = emitter_tables(packed)
        packed.arrays = tuple(S)
    return packed


def sky_table(layers: list) -> np.ndarray:
    """(nsky, SKY_N) float64 rows of the sky (scene/layout.py, SKY_*): each layer, top
    layer first (the order shading/sky.py composites them in), as a header row and its
    colour map's rows. No layers: an empty table (the constant background)."""
    rows = []
    for s in reversed(layers):
        head = np.zeros(L.SKY_N)
        head[L.SKY_G:L.SKY_G + 3] = s.gradient
        head[L.SKY_OFFSET] = s.offset
        head[L.SKY_COUNT] = len(s.colors)
        rows += [head, *np.asarray(s.colors, dtype=np.float64).reshape(-1, L.SKY_N)]
    return np.ascontiguousarray(np.array(rows, dtype=np.float64).reshape(-1, L.SKY_N))


def vertex_normals(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals (the cross product's length is twice the area)."""
    fn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    vn = np.zeros_like(v)
    for k in range(3):
        np.add.at(vn, f[:, k], fn)
    ln = np.linalg.norm(vn, axis=1, keepdims=True)
    return np.where(ln > 0, vn / np.where(ln > 0, ln, 1.0), 0.0)


def bounded_pids(kind: np.ndarray, ref: np.ndarray, tri: np.ndarray,
                 verts: np.ndarray) -> np.ndarray:
    """The pids the accelerators hold (S_BOUNDED): every primitive but the planes and the
    triangles flat to rounding (tolerances.FLAT_TRIANGLE_REL), which are never hit."""
    keep = kind != L.PLANE
    if len(tri):
        from scanray.geometry.triangle import flat_triangles

        flat = flat_triangles(verts, tri)
        if flat.any():
            is_tri = kind == L.TRIANGLE
            keep[np.flatnonzero(is_tri)[flat[ref[is_tri]]]] = False
    return np.flatnonzero(keep).astype(np.int32)


def check_degenerate(S: tuple, source: str) -> None:
    """Refuse NaN/inf anywhere in the geometry (zero-area triangles are allowed: never hit);
    a mesh vertex no face uses may be anything."""
    for k, name in ((L.S_SPH, "spheres"), (L.S_PLN, "planes"), (L.S_VERTS, "triangles"),
                    (L.S_POLY_VERTS, "polygons"), (L.S_BOX, "boxes"), (L.S_CYL, "cylinders"),
                    (L.S_CONE, "cones"), (L.S_DISC, "discs")):
        ok = np.isfinite(S[k]).all()
        if not ok and k == L.S_VERTS:
            ok = np.isfinite(S[k][np.unique(S[L.S_TRI])]).all()
        if not ok:
            raise SceneError(f"non-finite coordinates in {name} after transforms", source)


def single_mesh(vertices: np.ndarray, faces: np.ndarray) -> PackedScene:
    """A packed scene of one triangle mesh, pid == face index (for RayCaster)."""
    mesh = m.Mesh("mesh", vertices=np.asarray(vertices, dtype=np.float64),
                  faces=np.asarray(faces, dtype=np.int64))
    sc = m.Scene(materials={"default": m.Material()}, objects=[mesh])
    return pack(sc)
