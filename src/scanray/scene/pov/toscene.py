"""The interpreted POV-Ray scene as a scanray :class:`Scene` (docs/povray.md, "What maps
how").

POV-Ray's space is left-handed (x right, y up, z into the screen); scanray's is
right-handed. Mirroring z (``F = diag(1, 1, -1)``) maps one onto the other and keeps the
picture: every point, normal, camera vector and pattern transform goes through ``F``.
Each distinct texture (pigment, finish, interior, no_shadow) becomes one material.
"""

from __future__ import annotations

import math

import numpy as np

from scanray.errors import SceneError
from scanray.scene import model as m
from scanray.scene.load import MAX_AREA_LIGHTS
from scanray.scene.pov.objects import SceneParser
from scanray.scene.pov.values import IDENTITY, Camera, Light, Pigment, PovObject, Texture

F = np.diag([1.0, 1.0, -1.0, 1.0])
#: Segments round the axis when a sphere, cylinder, cone or disc under a transform that
#: makes it elliptic is tessellated: the silhouette then lies within 1 - cos(pi / 48)
#: = 0.2% of the radius of the true one.
ROUND_SEGMENTS = 48
_MESH_NOTE = f"a smooth triangle mesh ({ROUND_SEGMENTS} segments round)"
#: POV-Ray's default colour map of a pattern given none (pattern.cpp): black to white
DEFAULT_COLOR_MAP = [(0.0, (0.0, 0.0, 0.0, 0.0, 0.0)), (1.0, (1.0, 1.0, 1.0, 0.0, 0.0))]


def _pt(mx: np.ndarray, p) -> tuple:
    q = mx[:3, :3] @ np.asarray(p, dtype=float) + mx[:3, 3]
    return tuple(float(c) for c in q)


def _dirv(mx: np.ndarray, d) -> np.ndarray:
    return mx[:3, :3] @ np.asarray(d, dtype=float)


def _similarity(lin: np.ndarray) -> float | None:
    """The uniform scale of a rotation-and-uniform-scale matrix, else None."""
    g = lin.T @ lin
    s2 = g[0, 0]
    if s2 <= 0 or np.abs(g - s2 * np.eye(3)).max() > 1e-9 * s2:
        return None
    return math.sqrt(s2)


#: |cos| between two of a camera's direction, up and right above which they are taken
#: as not perpendicular (a shear scanray's camera cannot make): 1e-3 rad, far below a
#: pixel's angle at any picture size a scene is rendered at
CAMERA_PERPENDICULAR_TOL = 1e-3
#: relative difference of the camera's right/up ratio from the picture's aspect above
#: which POV-Ray's stretched picture is not the one scanray draws: 1% (POV-Ray's own
#: default right, 1.33, is within 0.25% of 4/3)
CAMERA_ASPECT_TOL = 0.01


def _pov_camera(c: Camera) -> tuple:
    """POV-Ray 3.7's camera vectors (location, direction, up, right; POV-Ray's space) as
    Parser::Parse_Camera leaves them: the angle sets the direction's length from the
    right's, look_at turns the three about the location (keeping their lengths and the
    right's handedness), an orthographic camera given neither up nor right, or given an
    angle, is sized to the distance to the look_at point, and last the transforms."""
    loc = np.asarray(c.location, dtype=float)
    d = np.asarray(c.direction, dtype=float)
    up = np.asarray(c.up, dtype=float)
    right = np.asarray(c.right, dtype=float)
    if c.angle is not None and c.angle > 0 and c.kind in ("perspective", "orthographic"):
        if c.angle >= 180:
            raise SceneError("camera angle has to be smaller than 180 degrees", c.where)
        d = d / np.linalg.norm(d) * (np.linalg.norm(right) / math.tan(
            math.radians(c.angle) / 2) / 2)
    look_at = np.array([0.0, 0.0, 1.0])  # POV-Ray's default look_at
    if c.look_at is not None:
        look_at = np.asarray(c.look_at, dtype=float)
        dl, ul, rl = (float(np.linalg.norm(v)) for v in (d, up, right))
        hand = float(np.cross(up, d) @ right)
        d = look_at - loc
        if d @ d < 1e-10:
            raise SceneError("camera location and look_at point must be different", c.where)
        d = d / np.linalg.norm(d)
        r = np.cross(np.asarray(c.sky, dtype=float), d)
        if np.abs(r).max() < 1e-10:  # look_at along the sky: POV-Ray keeps the right
            r = right
        r = r / np.linalg.norm(r)
        up = np.cross(d, r) * ul
        right = r * (rl if hand > 0 else -rl)
        d = d * dl
    if c.kind == "orthographic" and (
            not {"up", "right"} & set(c.given) or c.angle is not None):
        k1, k2 = float(np.linalg.norm(look_at - loc)), float(np.linalg.norm(d))
        if k1 > 1e-10 and k2 > 1e-10:
            up, right = up * (k1 / k2), right * (k1 / k2)
    lin = c.matrix[:3, :3]
    return _pt(c.matrix, loc), lin @ d, lin @ up, lin @ right


class Builder:
    def __init__(self, p: SceneParser, width: int, height: int, source: str):
        self.p = p
        self.width = width
        self.height = height
        self.source = source
        self.materials: dict[str, m.Material] = {}
        self.mat_keys: dict[tuple, str] = {}
        self.objects: list[m.Object] = []
        self.memo: dict = {}  # (texture, interior, no_shadow) -> material name
        #: a scene whose #version is older than 3.7: POV-Ray keeps some 3.6 shading
        self.legacy = p.version_set and p.version < 3.7 - 1e-9

    # ---- warnings ------------------------------------------------------------------
    def notes(self, *items) -> None:
        for it in items:
            for feature, where in getattr(it, "unsupported", ()) or ():
                self.p.unsupported(feature, where)

    # ---- materials -----------------------------------------------------------------
    def material(self, tex: Texture, o: PovObject) -> str:
        memo = (id(tex), id(o.interior), o.no_shadow)
        hit = self.memo.get(memo)
        if hit is not None and hit[0] is tex:
            return hit[1]
        name = self._material(tex, o)
        self.memo[memo] = (tex, name)
        return name

    def _material(self, tex: Texture, o: PovObject) -> str:
        pig, fin = tex.pigment, tex.finish
        self.notes(tex, pig, fin, o.interior)
        c = pig.color
        mt = m.Material()
        mt.color = tuple(float(v) for v in c[:3])
        mt.filter = float(c[3])
        mt.transmit = float(c[4])
        if pig.pattern == "gradient":  # read for sky_sphere only: the colour is kept
            self.p.unsupported("pigment gradient", pig.where)
        if pig.pattern == "checker":
            mt.pattern = "checker"
            mt.color2 = tuple(float(v) for v in pig.color2[:3])
            pm = np.linalg.inv(pig.matrix) @ F  # pattern space from scanray's world
            mt.pattern_matrix = tuple(float(v) for v in pm[:3, :4].ravel())
        amb = fin.ambient
        mt.ka = float(amb[0]) if amb[0] == amb[1] == amb[2] else float(np.mean(amb))
        mt.kd = float(fin.diffuse)
        if mt.filter > 0 and self.legacy:
            # a pre-3.7 scene: POV-Ray weighs ambient and diffuse by its old
            # 1 - (filter max(r, g, b) + transmit), not 1 - filter - transmit
            # (Trace::ComputeLightedTexture), scanray's: the ratio folded into ka, kd
            old = 1.0 - (mt.filter * max(mt.color) + mt.transmit)
            new = 1.0 - mt.filter - mt.transmit
            if new > 0:
                mt.ka *= old / new
                mt.kd *= old / new
            elif abs(old) > 1e-9:
                self.p.unsupported("filter of a pre-3.7 scene's fully see-through pigment "
                                   "(POV-Ray's legacy weighting)", pig.where)
        mt.brilliance = float(fin.brilliance)
        mt.ks = float(fin.phong)
        mt.shininess = float(fin.phong_size)
        mt.specular = float(fin.specular)
        mt.roughness = float(fin.roughness)
        ref = fin.reflection
        mt.kr = float(ref[0]) if ref[0] == ref[1] == ref[2] else float(max(ref))
        mt.metallic = float(fin.metallic)
        if any(fin.emission):
            self.p.unsupported("finish emission", o.where)
        it = o.interior
        if it is not None:
            mt.ior = float(it.ior)
            mt.fade_distance = float(it.fade_distance)
            mt.fade_power = float(it.fade_power)
        mt.casts_shadow = not o.no_shadow
        key = tuple(vars(mt).values())  # the dataclass's fields, in their fixed order
        name = self.mat_keys.get(key)
        if name is None:
            name = f"pov{len(self.mat_keys)}"
            self.mat_keys[key] = name
            self.materials[name] = mt
        return name

    # ---- objects -------------------------------------------------------------------
    def add(self, o: PovObject, parent_tex: Texture | None, parent_no_shadow: bool) -> None:
        self.notes(o)
        if o.kind in ("unsupported", "difference", "intersection"):
            return
        tex = o.texture or parent_tex or self.p.default_texture
        if parent_no_shadow:
            o.no_shadow = True
        if o.kind == "union":
            for c in o.children:
                if c.interior is None:
                    c.interior = o.interior
                self.add(c, o.texture or parent_tex, o.no_shadow)
            return
        mat = self.material(tex, o)
        w = F @ o.matrix
        name = None
        getattr(self, "add_" + o.kind)(o, w, mat, name)

    def add_sphere(self, o, w, mat, name):
        c, r = o.params["center"], o.params["radius"]
        if o.matrix is IDENTITY:  # no transform: only the mirror
            self.objects.append(m.Sphere("sphere", material=mat, center=(
                float(c[0]), float(c[1]), -float(c[2])), radius=float(r)))
            return
        s = _similarity(w[:3, :3])
        if s is not None:
            self.objects.append(m.Sphere("sphere", material=mat, center=_pt(w, c),
                                         radius=float(r * s)))
            return
        # an ellipsoid: a smooth UV sphere through the full matrix
        self.p.approximated("sphere under a non-uniform scale", _MESH_NOTE, o.where)
        n = ROUND_SEGMENTS
        th = np.linspace(0, np.pi, n // 2 + 1)
        ph = np.linspace(0, 2 * np.pi, n + 1)
        tt, pp = np.meshgrid(th, ph, indexing="ij")
        unit = np.stack([np.sin(tt) * np.cos(pp), np.cos(tt), np.sin(tt) * np.sin(pp)], -1)
        verts = (np.asarray(c) + r * unit).reshape(-1, 3)
        faces = _grid_faces(len(th), len(ph))
        self._mesh(w, verts, faces, unit.reshape(-1, 3), mat, closed=True)

    def add_box(self, o, w, mat, name):
        a = np.asarray(o.params["corner1"], dtype=float)
        b = np.asarray(o.params["corner2"], dtype=float)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        lin = w[:3, :3]
        if np.count_nonzero(lin - np.diag(np.diag(lin))) == 0:
            p0, p1 = np.array(_pt(w, lo)), np.array(_pt(w, hi))
            mn, mx = np.minimum(p0, p1), np.maximum(p0, p1)
            if np.all(mx > mn):
                self.objects.append(m.Box("box", material=mat, min=tuple(map(float, mn)),
                                          max=tuple(map(float, mx))))
            return
        from scanray.scene.pack import _box_triangles

        tris = _box_triangles(lo, hi).reshape(-1, 3)
        faces = np.arange(len(tris)).reshape(-1, 3)
        self._mesh(w, tris, faces, None, mat, closed=True)

    def add_plane(self, o, w, mat, name):
        n = np.asarray(o.params["normal"], dtype=float)
        ln = np.linalg.norm(n)
        if ln == 0:
            raise self.p.error("plane normal is the zero vector")
        n = n / ln
        p = n * o.params["distance"]
        nw = np.linalg.inv(w[:3, :3]).T @ n
        self.objects.append(m.Plane("plane", material=mat, point=_pt(w, p),
                                    normal=tuple(float(c) for c in nw / np.linalg.norm(nw))))

    def add_polygon(self, o, w, mat, name):
        pts = o.params["points"]
        v = pts @ w[:3, :3].T + w[:3, 3]
        self.objects.append(m.Polygon("polygon", material=mat, vertices=v))

    def add_mesh(self, o, w, mat, name):
        pr = o.params
        if "triangles" in pr:
            tris = pr["triangles"]
            if not tris:
                return
            verts = np.array([v for vs, _ in tris for v in vs], dtype=float)
            faces = np.arange(len(verts)).reshape(-1, 3)
            normals = None
            if any(ns is not None for _, ns in tris):
                normals = []
                for vs, ns in tris:
                    if ns is None:
                        fn = np.cross(np.subtract(vs[1], vs[0]), np.subtract(vs[2], vs[0]))
                        ns = [fn] * 3
                    normals.extend(ns)
                normals = np.array(normals, dtype=float)
            self._mesh(w, verts, faces, normals, mat)
            return
        verts, faces = pr["vertices"], pr["faces"]
        normals = None
        if "normals" in pr:
            nf = pr["normal_faces"]
            if nf.shape == faces.shape and np.array_equal(nf, faces):
                normals = pr["normals"]
            else:  # normals indexed apart from the vertices: one vertex per corner
                verts = verts[faces].reshape(-1, 3)
                normals = pr["normals"][nf].reshape(-1, 3)
                faces = np.arange(len(verts)).reshape(-1, 3)
        self._mesh(w, verts, faces, normals, mat, uvs=pr.get("uvs"))

    def _mesh(self, w, verts, faces, normals, mat, closed=False, uvs=None):
        v = np.asarray(verts, dtype=float) @ w[:3, :3].T + w[:3, 3]
        mesh = m.Mesh("mesh", material=mat, vertices=v, faces=np.asarray(faces, np.int64))
        if normals is not None:
            nn = np.asarray(normals, dtype=float) @ np.linalg.inv(w[:3, :3])
            ln = np.linalg.norm(nn, axis=1, keepdims=True)
            mesh.normals = np.where(ln > 0, nn / np.where(ln > 0, ln, 1), 0.0)
            mesh.smooth = True
        if uvs is not None and len(uvs) == len(v):
            mesh.uvs = np.asarray(uvs, dtype=float)
        mesh.closed = closed
        self.objects.append(mesh)

    def _round(self, o, w, mat, kind):
        """Cylinder, cone and disc: scanray's own primitive while the transform keeps its
        cross-sections circles (a rotation, a uniform scale, a stretch along the axis);
        under any other (elliptic or oblique) a smooth triangle mesh, capped as it is."""
        from scanray.scene.pack import circle_scale

        pr = o.params
        lin = w[:3, :3]
        if kind == "disc":
            axis = np.asarray(pr["normal"], dtype=float)
        else:
            axis = np.subtract(pr["cap"], pr["base"]).astype(float)
        ln = np.linalg.norm(axis)
        s = circle_scale(lin, axis / ln, kind != "disc") if ln > 0 else None
        if s is not None:
            if kind == "disc":
                nw = np.linalg.inv(lin).T @ axis
                obj = m.Disc(kind, material=mat, center=_pt(w, pr["center"]),
                             normal=tuple(float(c) for c in nw / np.linalg.norm(nw)),
                             radius=float(pr["radius"] * s),
                             hole_radius=float(pr["hole_radius"] * s))
            elif kind == "cylinder":
                obj = m.Cylinder(kind, material=mat, base=_pt(w, pr["base"]),
                                 cap=_pt(w, pr["cap"]), radius=float(pr["radius"] * s),
                                 open=bool(pr.get("open", False)))
            else:
                obj = m.Cone(kind, material=mat, base=_pt(w, pr["base"]),
                             base_radius=float(pr["base_radius"] * s), cap=_pt(w, pr["cap"]),
                             cap_radius=float(pr["cap_radius"] * s),
                             open=bool(pr.get("open", False)))
            self.objects.append(obj)
            return
        self.p.approximated(f"{kind} made elliptic or oblique by its transform", _MESH_NOTE,
                            o.where)
        verts, faces, normals = _round_mesh(kind, pr)
        self._mesh(w, verts, faces, normals, mat, closed=not pr.get("open", False))

    def add_cylinder(self, o, w, mat, name):
        self._round(o, w, mat, "cylinder")

    def add_cone(self, o, w, mat, name):
        self._round(o, w, mat, "cone")

    def add_disc(self, o, w, mat, name):
        self._round(o, w, mat, "disc")

    # ---- camera and lights ----------------------------------------------------------
    def camera(self, c: Camera | None) -> m.Camera:
        c = c or Camera()
        self.notes(c)
        loc, d, up, right = _pov_camera(c)
        # scanray's camera is a pinhole (or parallel rays) with square pixels and the
        # picture's aspect: POV-Ray's vectors must make one, or the picture differs
        lens = [float(np.linalg.norm(v)) for v in (d, up, right)]
        if min(lens) <= 0:
            raise self.p.error(f"{c.where}: camera direction, up or right is zero")
        cos = max(abs(float(a @ b)) / (la * lb) for (a, la), (b, lb) in
                  (((d, lens[0]), (up, lens[1])), ((d, lens[0]), (right, lens[2])),
                   ((up, lens[1]), (right, lens[2]))))
        if cos > CAMERA_PERPENDICULAR_TOL:
            self.p.unsupported("camera whose direction, up and right are not perpendicular "
                               "(a shear)", c.where)
        if float(np.cross(up, d) @ right) < 0:
            self.p.unsupported("camera right of the other handedness (a mirrored picture)",
                               c.where)
        aspect = lens[2] / lens[1]
        if abs(aspect / (self.width / self.height) - 1) > CAMERA_ASPECT_TOL:
            self.p.unsupported(f"camera right/up aspect {aspect:.4g} unlike the picture's "
                               f"{self.width / self.height:.4g} (POV-Ray stretches it)",
                               c.where)
        pos = _pt(F, loc)
        fwd = _dirv(F, d)
        out = m.Camera(position=pos, look_at=tuple(float(a + b) for a, b in zip(pos, fwd,
                                                                                  strict=True)),
                       up=tuple(float(u) for u in _dirv(F, up)), width=self.width,
                       height=self.height)
        if c.kind == "orthographic":
            out.projection = "orthographic"
            out.view_height = lens[1]
        else:
            out.fov = math.degrees(2 * math.atan(0.5 * lens[1] / lens[0]))
        return out

    def light(self, lt: Light) -> m.Light:
        self.notes(lt)
        mx = F @ lt.matrix
        col = tuple(float(max(v, 0.0)) for v in lt.color[:3])
        if lt.parallel:
            d = _dirv(mx, np.subtract(lt.point_at, lt.location))
            out = m.Light(kind="directional", direction=tuple(float(v) for v in d), color=col)
        elif lt.spotlight:
            out = m.Light(kind="spot", position=_pt(mx, lt.location),
                          point_at=_pt(mx, lt.point_at), color=col,
                          spot_radius=float(min(max(lt.radius, 0.0), 180.0)),
                          spot_falloff=float(min(max(lt.falloff, 0.0), 180.0)),
                          spot_tightness=float(max(lt.tightness, 0.0)))
        else:
            out = m.Light(kind="point", position=_pt(mx, lt.location), color=col)
        if lt.area is not None and not lt.parallel:
            # POV-Ray's area_light: n1 x n2 lights over the axes (reference 3.4.6.2)
            a1, a2, n1, n2 = lt.area
            n1, n2 = max(int(n1), 1), max(int(n2), 1)
            while n1 * n2 > MAX_AREA_LIGHTS:
                n1, n2 = max(n1 // 2, 1), max(n2 // 2, 1)
            out.area_axis1 = tuple(float(v) for v in _dirv(mx, a1))
            out.area_axis2 = tuple(float(v) for v in _dirv(mx, a2))
            out.area_size = (n1, n2)
            out.area_jitter = bool(lt.jitter)
            out.area_illumination = bool(lt.area_illumination)
        out.shadows = out.highlights = not lt.shadowless  # POV-Ray's fill light
        if lt.fade_distance > 0 and lt.fade_power > 0:
            out.fade_distance = float(lt.fade_distance)
            out.fade_power = float(lt.fade_power)
        return out


def _grid_faces(nr: int, nc: int) -> np.ndarray:
    i, j = np.meshgrid(np.arange(nr - 1), np.arange(nc - 1), indexing="ij")
    a = (i * nc + j).ravel()
    b, c, d = a + 1, a + nc, a + nc + 1
    return np.concatenate([np.stack([a, c, d], 1), np.stack([a, d, b], 1)])


def _round_mesh(kind, pr):
    """(vertices, faces, normals) of a cylinder, cone or disc (caps flat, sides smooth)."""
    n = ROUND_SEGMENTS
    if kind == "disc":
        c = np.asarray(pr["center"], dtype=float)
        ax = np.asarray(pr["normal"], dtype=float)
        r0, r1 = pr["hole_radius"], pr["radius"]
        base = cap = c
        ax = ax / np.linalg.norm(ax)
    else:
        base = np.asarray(pr["base"], dtype=float)
        cap = np.asarray(pr["cap"], dtype=float)
        ax = cap - base
        ax = ax / np.linalg.norm(ax)
        r0 = pr.get("base_radius", pr.get("radius"))
        r1 = pr.get("cap_radius", pr.get("radius"))
    e1 = np.cross(ax, [1.0, 0, 0] if abs(ax[0]) < 0.9 else [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(ax, e1)
    ang = np.linspace(0, 2 * np.pi, n + 1)
    ring = np.cos(ang)[:, None] * e1 + np.sin(ang)[:, None] * e2
    if kind == "disc":
        verts = np.concatenate([c + r0 * ring, c + r1 * ring])
        faces = _grid_faces(2, n + 1)
        return verts, faces, np.repeat(ax[None], len(verts), 0)
    h = np.linalg.norm(cap - base)
    slope = (r0 - r1) / h
    side_n = ring + slope * ax
    verts = np.concatenate([base + r0 * ring, cap + r1 * ring])
    normals = np.concatenate([side_n, side_n])
    faces = [_grid_faces(2, n + 1)]
    vs, ns = [verts], [normals]
    off = len(verts)
    if not pr.get("open", False):
        for p0, rr, nn in ((base, r0, -ax), (cap, r1, ax)):
            if rr <= 0:
                continue
            centre = off
            vs.append(np.concatenate([p0[None], p0 + rr * ring]))
            ns.append(np.repeat(nn[None], n + 2, 0))
            k = np.arange(n)
            faces.append(np.stack([np.full(n, centre), centre + 1 + k, centre + 2 + k], 1))
            off += n + 2
    return np.concatenate(vs), np.concatenate(faces), np.concatenate(ns)


def _sky_layer(b: Builder, pig: Pigment, world_from_sky: np.ndarray) -> m.SkyLayer | None:
    """A sky_sphere pigment as a scanray sky layer, None (with a warning) for a pattern
    other than a solid colour or a gradient.

    POV-Ray evaluates the pigment at the unit ray direction taken through the inverse of
    the sky_sphere's transforms and then the pigment's own (Trace::ComputeSky), and the
    gradient pattern's value is the point's coordinate along the normalised axis a. That
    is linear in scanray's direction d: v = a . (P d + t) = (P^T a) . d + a . t, with
    (P, t) = pattern_from_world, z mirrored (F)."""
    b.notes(pig)
    if pig.pattern == "solid":
        c = pig.color
        return m.SkyLayer(colors=((0.0, *_nonneg(c)),))
    if pig.pattern != "gradient":
        b.p.unsupported(f"sky_sphere pigment {pig.pattern} (the layer is left out)",
                        pig.where)
        return None
    a = np.asarray(pig.gradient, dtype=float)
    la = np.linalg.norm(a)
    a = a / la if la > 0 else a  # POV-Ray normalises the axis (a zero one gives 0)
    pm = np.linalg.inv(world_from_sky @ pig.matrix) @ F  # pattern space from scanray's world
    g = pm[:3, :3].T @ a
    entries = sorted(pig.color_map or DEFAULT_COLOR_MAP, key=lambda e: e[0])
    return m.SkyLayer(gradient=tuple(float(x) for x in g), offset=float(a @ pm[:3, 3]),
                      colors=tuple((float(v), *_nonneg(c)) for v, c in entries))


def _nonneg(c) -> tuple:
    return tuple(max(float(x), 0.0) for x in c[:5])


def _constant(lay: m.SkyLayer) -> bool:
    return len(lay.colors) == 1 or not any(lay.gradient)


def _composite(layers: list, bg: tuple) -> tuple:
    """The colour of constant sky layers (bottom first) over ``bg``, composited as
    shading/sky.py does: a lone opaque colour gives that colour exactly."""
    from scanray.shading.sky import RAMP_PERIOD

    col = [0.0, 0.0, 0.0]
    fil = [1.0, 1.0, 1.0]
    for lay in reversed(layers):
        v = math.fmod(lay.offset, RAMP_PERIOD)
        v = v - math.floor(v) if v < 0 else v
        vals = [e[0] for e in lay.colors]
        rgbft = _map_at(lay.colors, vals, v)
        op = 1.0 - rgbft[3] - rgbft[4]
        for k in range(3):
            col[k] += rgbft[k] * op * fil[k]
            fil[k] *= rgbft[k] * rgbft[3] + rgbft[4]
    return tuple(col[k] + bg[k] * fil[k] for k in range(3))


def _map_at(colors, vals, v) -> tuple:
    """The colour map's (r, g, b, filter, transmit) at v (shading/sky.py's color_map)."""
    if v <= vals[0]:
        return colors[0][1:]
    for j in range(1, len(vals)):
        if v <= vals[j]:
            w = (v - vals[j - 1]) / (vals[j] - vals[j - 1])
            return tuple(a + w * (c - a) for a, c in zip(colors[j - 1][1:], colors[j][1:],
                                                         strict=True))
    return colors[-1][1:]


def build_scene(p: SceneParser, width: int, height: int, source: str) -> m.Scene:
    b = Builder(p, width, height, source)
    for o in p.objects:
        b.add(o, None, False)
    sc = m.Scene(source=source)
    sc.camera = b.camera(p.camera)
    sc.lights = [b.light(lt) for lt in p.lights]
    rs = m.RenderSettings()
    rs.background = tuple(float(c) for c in (p.background or (0.0, 0.0, 0.0))[:3])
    if p.sky is not None:
        b.notes(p.sky)
        rs.sky = [lay for pig in p.sky.pigments
                  if (lay := _sky_layer(b, pig, p.sky.matrix)) is not None]
        if b.legacy and len(rs.sky) > 1 and any(
                e[4] > 0 or e[5] > 0 for lay in rs.sky for e in lay.colors):
            p.unsupported("sky_sphere of several see-through layers in a pre-3.7 scene "
                          "(POV-Ray's legacy compositing)", p.sky.pigments[-1].where)
        if all(_constant(lay) for lay in rs.sky):  # one colour everywhere: a background
            rs.background, rs.sky = _composite(rs.sky, rs.background), []
    s = p.settings
    rs.ambient = tuple(float(c) for c in s.get("ambient_light", (1.0, 1.0, 1.0)))
    rs.max_depth = int(s.get("max_trace_level", 5))
    rs.weight_cutoff = float(s.get("adc_bailout", 1.0 / 255.0))
    g = s.get("assumed_gamma")
    if g is not None and abs(g - 1.0) > 1e-6:
        p.unsupported(f"assumed_gamma {g:g} (colours are read as linear, as with 1.0)",
                      source)
    # POV-Ray 3.7 turns gamma correction off in a scene of an older #version that sets
    # no assumed_gamma: the shaded values go to the file unencoded (Parser::Run,
    # kPOVList_GammaMode_None). A scene without #version is read as 3.7 here (POV-Ray
    # takes 3.62 and warns): snippets and scanray's own scenes keep linear shading.
    if g is None and p.version_set and p.version < 3.7 - 1e-9:
        p.unsupported(f"no assumed_gamma in a #version {p.version:g} scene (POV-Ray "
                      "turns gamma correction off)", source)
    sc.render = rs
    sc.materials = {"default": m.Material(), **b.materials}
    sc.objects = b.objects
    return sc

