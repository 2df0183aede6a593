"""The SDL's blocks: objects, textures, camera, lights and scene settings (POV-Ray 3.7
reference 3.4-3.6), parsed from the token stream of ``interp.Core``.

Each block starts from POV-Ray's defaults (``#default`` may change the texture's) and
modifiers apply in order, as in POV-Ray: a transform moves the object and the textures it
already has, a later ``pigment`` modifies the object's texture. Features outside the
supported subset (docs/povray.md) are parsed past and recorded on the value with their
``file:line``; the warning is given when the value ends up in the scene, so an include
file's unused declarations cost nothing.
"""

from __future__ import annotations

import math

import numpy as np

from scanray.scene.pov import builtins as B
from scanray.scene.pov import keywords as K
from scanray.scene.pov.interp import Core, fnum, to_color, to_vec3
from scanray.scene.pov.lexer import T_EOF, T_NAME, T_OP
from scanray.scene.pov.values import (
    Camera,
    Finish,
    Function,
    Interior,
    Light,
    Pigment,
    PovArray,
    PovObject,
    Sky,
    Texture,
    Transform,
    clone,
)

OBJECTS = frozenset(("sphere", "box", "plane", "polygon", "triangle", "smooth_triangle",
                     "mesh", "mesh2", "union", "merge", "object", "cylinder", "cone", "disc",
                     "difference", "intersection", "blob", "bicubic_patch", "height_field",
                     "isosurface", "julia_fractal", "lathe", "parametric", "prism", "poly",
                     "polynomial", "cubic", "quartic", "quadric", "sor", "sphere_sweep",
                     "superellipsoid", "text", "torus", "light_group"))
_UNSUPPORTED_OBJECTS = OBJECTS - {"sphere", "box", "plane", "polygon", "triangle",
                                  "smooth_triangle", "mesh", "mesh2", "union", "merge",
                                  "object", "cylinder", "cone", "disc", "difference",
                                  "intersection"}
_PIGMENT_PATTERNS = frozenset((
    "agate", "aoi", "average", "boxed", "bozo", "brick", "bumps", "cells", "crackle",
    "cylindrical", "density_file", "dents", "facets", "function", "gradient", "granite",
    "hexagon", "image_map", "image_pattern", "julia", "leopard", "magnet", "mandel",
    "marble", "onion", "pavement", "pigment_pattern", "planar", "quilted", "radial",
    "ripples", "slope", "spherical", "spiral1", "spiral2", "spotted", "square", "tiling",
    "tiles", "triangular", "waves", "wood", "wrinkles", "object", "cubic", "hexagon"))
_SETTINGS_IGNORED = frozenset(("hf_gray_16", "irid_wavelength", "charset", "noise_generator",
                               "number_of_waves", "mm_per_unit", "subsurface"))


def translation(v) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = v
    return m


def scaling(v) -> np.ndarray:
    return np.diag([v[0], v[1], v[2], 1.0])


def rotating(v) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = B.rotation(v)
    return m


class SceneParser(Core):
    """The interpreter with POV-Ray's blocks; ``run`` reads a scene file."""

    def __init__(self, **kw):
        super().__init__(**kw)
        self.objects: list[PovObject] = []
        self.camera: Camera | None = None
        self.lights: list[Light] = []
        self.background: tuple | None = None
        self.sky: Sky | None = None
        self.settings: dict = {}
        self.default_texture = Texture(Pigment(), Finish())

    # ---- the top level -----------------------------------------------------------
    def run(self, path: str) -> None:
        from pathlib import Path

        self.scene_dir = Path(path).resolve().parent
        self.push_file(path)
        while True:
            t = self.cur()
            if t[0] is T_EOF:
                break
            self.statement(t)
        if self.f.conds:
            raise self.error(f"#{self.f.conds[-1][0]} is never closed (expected #end)")

    def statement(self, t) -> None:
        if t[0] is T_OP and t[1] == ";":
            self.f.pos += 1
            return
        if t[0] is not T_NAME:
            raise self.expected("an object, light_source, camera or directive", t)
        w = t[1]
        if w == "camera":
            self.camera = self.parse_camera()
        elif w == "light_source":
            self.lights.append(self.parse_light())
        elif w == "background":
            self.f.pos += 1
            self.expect_op("{")
            c = self.cur()
            self.background = to_color(self.color_spec(), self, c)
            self.expect_op("}")
        elif w == "sky_sphere":
            self.sky = self.parse_sky()
        elif w == "default":  # POV-Ray 3.0's spelling of #default, still read by 3.7
            self.f.pos += 1
            self.parse_default(t)
        elif w == "global_settings":
            self.parse_global_settings()
        elif w in OBJECTS:
            self.objects.append(self.parse_object())
        elif w in ("fog", "media", "rainbow", "photons", "radiosity"):
            self.f.pos += 1
            self.unsupported(w, self.where(t))
            self.skip_balanced("{", "}")
        else:
            v = self.lookup(w)
            if isinstance(v, (PovObject, Light)):
                # a bare object identifier at the top level is placed as POV-Ray does
                self.f.pos += 1
                self.objects.append(v.copy()) if isinstance(v, PovObject) else \
                    self.lights.append(clone(v))
                return
            raise self.expected("an object, light_source, camera or directive", t)

    # ---- #declare right-hand sides -----------------------------------------------------
    def rvalue(self):
        t = self.cur()
        if t[0] is T_NAME:
            w = t[1]
            if w in OBJECTS:
                return self.parse_object()
            if w == "texture":
                tex = self.parse_texture_block(None)
                while True:  # layered textures: the first (bottom) layer is kept
                    nt = self.peek()
                    if not (nt[0] is T_NAME and nt[1] == "texture"):
                        return tex
                    tex.unsupported.append(("layered textures (the bottom one is used)",
                                            self.where(nt)))
                    self.parse_texture_block(None)
            if w == "pigment":
                return self.parse_pigment_block(None)
            if w == "finish":
                return self.parse_finish_block(None)
            if w == "interior":
                return self.parse_interior_block(None)
            if w == "camera":
                return self.parse_camera()
            if w == "light_source":
                return self.parse_light()
            if w == "transform":
                self.f.pos += 1
                return Transform(self.parse_transform_body())
            if w == "array":
                return self.parse_array()
            if w in ("color_map", "colour_map"):
                self.f.pos += 1
                return self.parse_color_map()
            if w == "function":
                return self.parse_function()
            if w == "sky_sphere":
                return self.parse_sky()
            if w in ("normal", "material", "media", "density", "spline",
                     "pigment_map", "normal_map", "texture_map", "slope_map", "photons",
                     "fog", "rainbow", "interior_texture"):
                self.f.pos += 1
                where = self.where(t)
                if self.is_op(self.f.toks[self.f.pos], "("):
                    self.skip_balanced("(", ")")
                self.skip_balanced("{", "}")
                return Unsupported(w, where)
        v = self.expr()  # a sum: POV-Ray reads comparisons, & | and ? : in ( ) only
        if isinstance(v, PovObject):
            return v.copy()
        if isinstance(v, (Texture, Pigment, Finish, Interior, Camera, Light)):
            return clone(v)
        return v

    def parse_function(self) -> Function:
        t = self.next()  # 'function'
        params = ["x", "y", "z"]
        if self.accept_op("("):
            params = []
            while not self.accept_op(")"):
                pt = self.raw_next()
                if pt[0] is not T_NAME:
                    raise self.expected("a parameter name", pt)
                params.append(pt[1])
                self.accept_op(",")
        self.expect_op("{")
        f = self.f
        fn = Function(params, f.toks, f.pos, f.file, self.where(t))
        f.pos -= 1
        self.skip_balanced("{", "}")
        return fn

    def parse_array(self) -> PovArray:
        t = self.next()  # 'array'
        dims = []
        while self.accept_op("["):
            dims.append(int(self.float_full()))
            self.expect_op("]")
        if not dims or any(d < 1 for d in dims):
            raise self.error("array needs positive sizes: array[N] or array[N][M]", t)
        n = int(np.prod(dims))
        arr = PovArray(tuple(dims), [None] * n)
        if self.accept_op("{"):
            items = []
            self._array_items(items)
            if len(items) != n:
                raise self.error(f"array of {n} elements initialised with {len(items)}", t)
            arr.items = items
        return arr

    def _array_items(self, out) -> None:
        while True:
            t = self.cur()
            if self.is_op(t, "}"):
                self.f.pos += 1
                return
            if self.is_op(t, "{"):
                self.f.pos += 1
                self._array_items(out)
            else:
                out.append(self.rvalue())
            self.accept_op(",")  # optional, as POV-Ray's Parse_Comma is

    # ---- transforms ------------------------------------------------------------------
    def transform_item(self, w, t) -> np.ndarray | None:
        """The matrix of a transform modifier whose keyword ``w`` was just consumed."""
        if w == "translate":
            return translation(to_vec3(self.expr(), self, t))
        if w == "scale":
            s = to_vec3(self.expr(), self, t)
            if any(c == 0.0 for c in s):
                self.warn_fn(f"{self.where(t)}: scale by 0 changed to 1 (as POV-Ray does)")
                s = tuple(c if c != 0.0 else 1.0 for c in s)
            return scaling(s)
        if w == "rotate":
            return rotating(to_vec3(self.expr(), self, t))
        if w == "matrix":
            v = self.expr()
            if not isinstance(v, tuple) or len(v) != 12:
                raise self.error("matrix expects <12 numbers>", t)
            m = np.eye(4)
            # POV-Ray's rows are the images of x, y, z and the translation (row vectors)
            m[:3, :3] = np.array(v[:9]).reshape(3, 3).T
            m[:3, 3] = v[9:12]
            return m
        if w == "transform":
            return self.parse_transform_body()
        return None

    def parse_transform_body(self) -> np.ndarray:
        t = self.cur()
        if t[0] is T_NAME and not self.is_op(self.f.toks[self.f.pos + 1], "{") and \
                isinstance(self.lookup(t[1]), Transform):
            self.f.pos += 1
            return self.lookup(t[1]).matrix.copy()
        self.expect_op("{")
        m = np.eye(4)
        while True:
            t = self.next()
            if self.is_op(t, "}"):
                return m
            if t[0] is T_NAME:
                if t[1] == "inverse":
                    m = np.linalg.inv(m)
                    continue
                v = self.lookup(t[1])
                if isinstance(v, Transform):
                    m = v.matrix @ m
                    continue
                mm = self.transform_item(t[1], t)
                if mm is not None:
                    m = mm @ m
                    continue
            raise self.expected("a transform (translate, rotate, scale, matrix, inverse)", t)

    # ---- objects ---------------------------------------------------------------------
    def parse_object(self) -> PovObject:
        t = self.next()
        w = t[1]
        where = self.where(t)
        self.expect_op("{")
        if w == "object":
            nt = self.cur()
            v = self.rvalue() if nt[0] is T_NAME else None
            if not isinstance(v, PovObject):
                raise self.expected("an object identifier", nt)
            o = v.copy()
        elif w in _UNSUPPORTED_OBJECTS:
            self.f.pos -= 1
            self.skip_balanced("{", "}")
            return PovObject("unsupported", where, unsupported=[(w, where)])
        else:
            o = PovObject(w, where)
            getattr(self, "obj_" + w)(o)
        self.object_mods(o)
        return o

    def obj_sphere(self, o):
        o.params["center"] = self.vec()
        self.accept_op(",")
        o.params["radius"] = self.num()

    def obj_box(self, o):
        o.params["corner1"] = self.vec()
        self.accept_op(",")
        o.params["corner2"] = self.vec()

    def obj_plane(self, o):
        o.params["normal"] = self.vec()
        self.accept_op(",")
        o.params["distance"] = self.num()

    def obj_cylinder(self, o):
        o.params["base"] = self.vec()
        self.accept_op(",")
        o.params["cap"] = self.vec()
        self.accept_op(",")
        o.params["radius"] = self.num()

    def obj_cone(self, o):
        o.params["base"] = self.vec()
        self.accept_op(",")
        o.params["base_radius"] = self.num()
        self.accept_op(",")
        o.params["cap"] = self.vec()
        self.accept_op(",")
        o.params["cap_radius"] = self.num()

    def obj_disc(self, o):
        o.params["center"] = self.vec()
        self.accept_op(",")
        o.params["normal"] = self.vec()
        self.accept_op(",")
        o.params["radius"] = self.num()
        o.params["hole_radius"] = 0.0
        if self.accept_op(","):
            o.params["hole_radius"] = self.num()

    def obj_polygon(self, o):
        t = self.cur()
        n = int(self.num())
        pts = []
        for _ in range(n):
            self.accept_op(",")
            pts.append(to_vec3(self.expr(), self, t))
        if n < 3:
            raise self.error("a polygon needs at least 3 points", t)
        o.params["points"] = np.array(pts, dtype=float)

    def obj_triangle(self, o):
        vs = []
        for k in range(3):
            if k:
                self.accept_op(",")
            vs.append(self.vec())
        o.kind = "mesh"
        o.params["triangles"] = [(vs, None)]

    def obj_smooth_triangle(self, o):
        vs, ns = [], []
        for k in range(3):
            if k:
                self.accept_op(",")
            vs.append(self.vec())
            self.accept_op(",")
            ns.append(self.vec())
        o.kind = "mesh"
        o.params["triangles"] = [(vs, ns)]

    def obj_mesh(self, o):
        tris = []
        while True:
            t = self.cur()
            if t[0] is T_NAME and t[1] in ("triangle", "smooth_triangle"):
                self.f.pos += 1
                self.expect_op("{")
                tmp = PovObject("mesh", self.where(t))
                getattr(self, "obj_" + t[1])(tmp)
                # a triangle's own texture (per-face textures) is not kept
                while not self.is_op(self.cur(), "}"):
                    nt = self.next()
                    if nt[0] is T_NAME and nt[1] in ("texture", "uv_vectors"):
                        o.unsupported.append((f"{t[1]} {nt[1]}", self.where(nt)))
                        if nt[1] == "texture":
                            self.f.pos -= 1
                            self.parse_texture_block(None)
                        else:
                            for _ in range(3):
                                self.expr()
                                self.accept_op(",")
                self.f.pos += 1
                tris.extend(tmp.params["triangles"])
            elif t[0] is T_NAME and t[1] == "inside_vector":
                self.f.pos += 1
                self.vec()
            else:
                break
        o.params["triangles"] = tris

    def _vector_list(self, t, n_comp=None):
        self.expect_op("{")
        ct = self.cur()
        n = int(self.num())
        out = []
        for _ in range(n):
            self.accept_op(",")
            v = self.expr()
            if isinstance(v, float):
                v = (v,)
            out.append(v)
            # face_indices may carry texture indices after each face: <a,b,c>, i [, j, k]
            while n_comp == "face" and self.is_op(self.peek(), ",") and \
                    self.f.toks[self.f.pos + 1][0] == "num":
                self.f.pos += 1
                self.expr()
                self.mesh_notes.append(("mesh2 texture_list indices", self.where(ct)))
        self.accept_op(",")
        self.expect_op("}")
        return out

    def obj_mesh2(self, o):
        self.mesh_notes = o.unsupported
        verts = norms = uvs = faces = nidx = None
        while True:
            t = self.cur()
            if t[0] is not T_NAME:
                break
            w = t[1]
            if w == "vertex_vectors":
                self.f.pos += 1
                verts = self._vector_list(t)
            elif w == "normal_vectors":
                self.f.pos += 1
                norms = self._vector_list(t)
            elif w == "uv_vectors":
                self.f.pos += 1
                uvs = self._vector_list(t)
            elif w == "face_indices":
                self.f.pos += 1
                faces = self._vector_list(t, "face")
            elif w == "normal_indices":
                self.f.pos += 1
                nidx = self._vector_list(t)
            elif w in ("uv_indices", "texture_list"):
                self.f.pos += 1
                o.unsupported.append((f"mesh2 {w}", self.where(t)))
                self.skip_balanced("{", "}")
            elif w == "inside_vector":
                self.f.pos += 1
                self.vec()
            else:
                break
        if verts is None or faces is None:
            raise self.error("mesh2 needs vertex_vectors and face_indices")
        o.kind = "mesh"
        o.params["vertices"] = np.array([to_vec3(v, self, None) for v in verts])
        o.params["faces"] = np.array([[int(c) for c in f[:3]] for f in faces], dtype=np.int64)
        if norms is not None:
            o.params["normals"] = np.array([to_vec3(v, self, None) for v in norms])
            o.params["normal_faces"] = np.array([[int(c) for c in f[:3]] for f in nidx],
                                                dtype=np.int64) if nidx is not None \
                else o.params["faces"]
        if uvs is not None:
            o.params["uvs"] = np.array([tuple(v[:2]) for v in uvs])
        nv = len(o.params["vertices"])
        if len(o.params["faces"]) and (o.params["faces"].min() < 0 or
                                       o.params["faces"].max() >= nv):
            raise self.error(f"mesh2 face_indices out of range 0..{nv - 1}")

    def obj_union(self, o):
        while True:
            t = self.cur()
            if t[0] is T_NAME and t[1] in OBJECTS:
                o.children.append(self.parse_object())
            elif t[0] is T_NAME and t[1] == "light_source":
                # a light in a union: placed where it is (later transforms of the union
                # do not move it)
                self.lights.append(self.parse_light())
                o.unsupported.append(("light_source inside an object (not moved with it)",
                                      self.where(t)))
            elif t[0] is T_NAME and isinstance(self.lookup(t[1]), PovObject) and \
                    not self.is_op(self.f.toks[self.f.pos + 1], "{"):
                self.f.pos += 1
                o.children.append(self.lookup(t[1]).copy())
            else:
                break

    def obj_merge(self, o):
        o.unsupported.append(("merge (rendered as union)", o.where))
        o.kind = "union"
        self.obj_union(o)

    def obj_difference(self, o):
        o.unsupported.append((o.kind, o.where))
        self.obj_union(o)

    obj_intersection = obj_difference

    def object_mods(self, o: PovObject) -> None:
        """Modifiers up to the object's closing '}'."""
        while True:
            t = self.next()
            if self.is_op(t, "}"):
                return
            if t[0] is not T_NAME:
                raise self.expected("an object modifier or '}'", t)
            w = t[1]
            m = self.transform_item(w, t)
            if m is not None:
                o.transform(m)
            elif w == "texture":
                self.f.pos -= 1
                if o.texture is not None and o.texture is not None and \
                        getattr(o, "_textured", False):
                    self.unsupported("layered textures (the last one is used)", self.where(t))
                o.texture = self.parse_texture_block(None)
                o._textured = True
            elif w == "pigment" or w == "finish":
                self.f.pos -= 1
                if o.texture is None:  # a fresh default texture: its parts are private
                    o.texture = tex = Texture(self.default_texture.pigment,
                                              self.default_texture.finish)
                else:
                    tex = o.texture = clone(o.texture)  # never write a shared texture
                if w == "pigment":
                    tex.pigment = self.parse_pigment_block(tex.pigment)
                else:
                    tex.finish = self.parse_finish_block(tex.finish)
            elif w == "interior":
                self.f.pos -= 1
                o.interior = self.parse_interior_block(o.interior)
            elif w == "no_shadow":
                o.no_shadow = True
            elif w in ("hollow", "no_image", "no_reflection", "double_illuminate",
                       "no_radiosity", "sturm", "smooth", "open"):
                if w == "open" and o.kind in ("cylinder", "cone"):
                    o.params["open"] = True
                elif w in ("no_image", "no_reflection"):
                    o.unsupported.append((w, self.where(t)))
                nt = self.peek()
                if nt[0] in ("num",) or (nt[0] is T_NAME and nt[1] in ("on", "off", "true",
                                                                         "false", "yes",
                                                                         "no")):
                    v = self.expr()
                    if w == "open" and o.kind in ("cylinder", "cone"):
                        o.params["open"] = bool(v)
            elif w == "inverse":
                o.unsupported.append(("inverse", self.where(t)))
            elif w in ("normal", "material", "photons", "bounded_by", "clipped_by",
                       "interior_texture", "radiosity", "split_union", "hierarchy",
                       "uv_mapping", "cutaway_textures"):
                where = self.where(t)
                o.unsupported.append((w, where))
                if self.is_op(self.f.toks[self.f.pos], "{"):
                    self.skip_balanced("{", "}")
                elif w in ("split_union", "hierarchy"):
                    self.expr()
            else:
                v = self.lookup(w)
                if isinstance(v, Transform):
                    o.transform(v.matrix)
                    continue
                if isinstance(v, Texture):
                    o.texture = clone(v)
                    o._textured = True
                    continue
                raise self.expected("an object modifier or '}'", t)

    # ---- textures --------------------------------------------------------------------
    def new_texture(self) -> Texture:
        d = self.default_texture
        return Texture(clone(d.pigment), clone(d.finish))

    def parse_texture_block(self, base: Texture | None) -> Texture:
        self.next()  # 'texture'
        self.expect_op("{")
        tex = base or self.new_texture()
        t = self.cur()
        v = self._declared(t, Texture)
        if v is not None:
            tex = clone(v)
        while True:
            t = self.next()
            if self.is_op(t, "}"):
                return tex
            if t[0] is not T_NAME:
                raise self.expected("pigment, finish or '}' in texture", t)
            w = t[1]
            m = self.transform_item(w, t)
            if m is not None:
                tex = tex.transformed(m)
            elif w == "pigment":
                self.f.pos -= 1
                tex.pigment = self.parse_pigment_block(tex.pigment)
            elif w == "finish":
                self.f.pos -= 1
                tex.finish = self.parse_finish_block(tex.finish)
            elif w in ("normal", "texture_map", "material_map", "uv_mapping", "texture") or \
                    w in _PIGMENT_PATTERNS or w in K.WORDS:
                # a pattern of textures (checker texture { } texture { }, gradient x
                # texture_map { }), its textures and modifiers: not read
                if w != "texture":  # the pattern's textures: its keyword warned
                    tex.unsupported.append((f"texture {w}", self.where(t)))
                if self.is_op(self.f.toks[self.f.pos], "{"):
                    self.skip_balanced("{", "}")
                    self.accept_op(",")
                elif w not in ("uv_mapping",):
                    self._skip_pattern_args()
            else:
                raise self.expected("pigment, finish or '}' in texture", t)

    def parse_pigment_block(self, base: Pigment | None) -> Pigment:
        self.next()  # 'pigment'
        self.expect_op("{")
        p = clone(base) if base is not None else \
            clone(self.default_texture.pigment)
        t = self.cur()
        v = self._declared(t, Pigment)
        if v is not None:
            p = clone(v)
        while True:
            t = self.cur()
            if self.is_op(t, "}"):
                self.f.pos += 1
                return p
            w = t[1] if t[0] is T_NAME else None
            if w == "checker":
                self.f.pos += 1
                p.pattern = "checker"
                p.color, p.color2 = (0.0, 0.0, 1.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0, 0.0)
                nt = self.peek()
                if nt[0] is T_NAME and nt[1] == "pigment":  # a checker of pigments
                    p.unsupported.append(("pigment checker of pigments", self.where(t)))
                    while self.peek()[1] == "pigment":
                        self.f.pos += 1
                        self.skip_balanced("{", "}")
                        self.accept_op(",")
                    continue
                if not self._pigment_keyword(self.peek()):
                    c1 = self.cur()
                    p.color = to_color(self.color_spec(), self, c1)
                    self.accept_op(",")
                    if not self._pigment_keyword(self.peek()):
                        c2 = self.cur()
                        p.color2 = to_color(self.color_spec(), self, c2)
                continue
            if w is not None and (w in ("translate", "rotate", "scale", "matrix",
                                        "transform")):
                self.f.pos += 1
                p.matrix = self.transform_item(w, t) @ p.matrix
                continue
            if w == "gradient":  # read for sky_sphere; on objects toscene warns
                self.f.pos += 1
                p.pattern, p.where = "gradient", self.where(t)
                p.gradient = to_vec3(self.expr(), self, t)
                continue
            if w in ("color_map", "colour_map"):
                self.f.pos += 1
                p.color_map = self.parse_color_map()
                continue
            if w is not None and isinstance(self.lookup(w), list):  # a declared colour map
                self.f.pos += 1
                p.color_map = self.lookup(w)
                continue
            if w in _PIGMENT_PATTERNS or w == "pigment_map":
                # not read: the pigment keeps its colour (a sky_sphere leaves it out)
                p.pattern, p.where = w, self.where(t)
            if w in _PIGMENT_PATTERNS or w in ("pigment_map",
                                                "turbulence", "octaves", "omega", "lambda",
                                                "frequency", "phase", "warp", "ramp_wave",
                                                "sine_wave", "triangle_wave", "scallop_wave",
                                                "cubic_wave", "poly_wave", "quick_color",
                                                "quick_colour", "noise_generator"):
                self.f.pos += 1
                p.unsupported.append((f"pigment {w}", self.where(t)))
                self._skip_pattern_args()
                continue
            if w == "image_map":
                self.f.pos += 1
                p.unsupported.append(("pigment image_map", self.where(t)))
                self.skip_balanced("{", "}")
                continue
            if w is not None and w in K.WORDS and w not in ("color", "colour"):
                self.f.pos += 1  # another pattern modifier (agate_turb, ...)
                p.unsupported.append((f"pigment {w}", self.where(t)))
                self._skip_pattern_args()
                continue
            # a colour: rgb ..., color ..., an identifier
            p.pattern = "solid"
            p.color = to_color(self.color_spec(), self, t)

    def _pigment_keyword(self, t) -> bool:
        return self.is_op(t, "}") or (t[0] is T_NAME and t[1] in (
            "translate", "rotate", "scale", "matrix", "transform", "turbulence", "warp"))

    def _skip_pattern_args(self) -> None:
        """Operands of an unsupported pattern keyword: a block, or values up to the next
        keyword."""
        t = self.f.toks[self.f.pos]
        if self.is_op(t, "{"):
            self.skip_balanced("{", "}")
            return
        while True:
            t = self.peek()
            if t[0] is T_OP and t[1] in ("}",):
                return
            if t[0] is T_NAME and t[1] not in ("x", "y", "z", "pi", "rgb", "rgbf", "rgbt",
                                                "rgbft", "color", "colour") and \
                    not isinstance(self.lookup(t[1]), (float, tuple)):
                return
            if t[0] is T_OP and t[1] == ",":
                self.f.pos += 1
                continue
            self.expr()

    def parse_finish_block(self, base: Finish | None) -> Finish:
        self.next()  # 'finish'
        self.expect_op("{")
        f = clone(base) if base is not None else \
            clone(self.default_texture.finish)
        t = self.cur()
        v = self._declared(t, Finish)
        if v is not None:
            f = clone(v)
        while True:
            t = self.next()
            if self.is_op(t, "}"):
                return f
            if t[0] is not T_NAME:
                raise self.expected("a finish keyword or '}'", t)
            w = t[1]
            if w == "ambient" or w == "emission":
                c = to_color(self.color_spec(), self, t)[:3]
                setattr(f, w, c)
            elif w in ("diffuse", "brilliance", "phong", "phong_size", "specular"):
                if w in ("diffuse", "specular", "phong") and self.peek()[1] == "albedo":
                    self.f.pos += 1
                    f.unsupported.append((f"{w} albedo", self.where(t)))
                v = self.num()
                if w == "diffuse" and self.accept_op(","):
                    self.num()
                    f.unsupported.append(("diffuse backside", self.where(t)))
                setattr(f, w, v)
            elif w == "roughness":
                f.roughness = max(self.num(), 1e-6)
            elif w == "metallic":
                f.metallic = self._optional_amount(1.0)
            elif w == "conserve_energy":
                f.conserve_energy = bool(self._optional_amount(1.0))
            elif w == "reflection":
                self._reflection(f, t)
            elif w in ("crand", "irid", "subsurface", "fresnel", "reflection_exponent",
                       "translucency", "specular albedo"):
                f.unsupported.append((f"finish {w}", self.where(t)))
                if self.is_op(self.f.toks[self.f.pos], "{"):
                    self.skip_balanced("{", "}")
                else:
                    self.expr()
            else:
                raise self.expected("a finish keyword or '}'", t)

    def _optional_amount(self, default) -> float:
        t = self.peek()
        if t[0] == "num" or (t[0] is T_NAME and (t[1] in ("on", "off", "true", "false", "yes",
                                                             "no") or
                                                  isinstance(self.lookup(t[1]), float))):
            return self.num()
        return default

    def _reflection(self, f: Finish, t) -> None:
        if self.is_op(self.f.toks[self.f.pos], "{"):
            self.f.pos += 1
            c = self.cur()
            r = to_color(self.color_spec(), self, c)[:3]
            self.accept_op(",")
            if not (self.cur()[0] is T_NAME or self.is_op(self.cur(), "}")):
                r2 = to_color(self.color_spec(), self, c)[:3]
                f.unsupported.append(("variable reflection (the maximum is used)",
                                      self.where(t)))
                r = r2
            while True:
                k = self.next()
                if self.is_op(k, "}"):
                    break
                if k[0] is T_NAME and k[1] == "metallic":
                    f.metallic = self._optional_amount(1.0)
                elif k[0] is T_NAME and k[1] in ("fresnel", "falloff", "exponent"):
                    f.unsupported.append((f"reflection {k[1]}", self.where(k)))
                    self._optional_amount(1.0)
                else:
                    raise self.expected("metallic, fresnel, falloff, exponent or '}'", k)
            f.reflection = r
        else:
            c = self.cur()
            f.reflection = to_color(self.color_spec(), self, c)[:3]

    def parse_interior_block(self, base: Interior | None) -> Interior:
        self.next()
        self.expect_op("{")
        it = clone(base) if base is not None else Interior()
        t = self.cur()
        if t[0] is T_NAME and isinstance(self.lookup(t[1]), Interior):
            self.f.pos += 1
            it = clone(self.lookup(t[1]))
        while True:
            t = self.next()
            if self.is_op(t, "}"):
                return it
            w = t[1] if t[0] is T_NAME else None
            if w in ("ior", "fade_distance", "fade_power"):
                setattr(it, w, self.num())
            elif w in ("caustics", "dispersion", "dispersion_samples", "fade_color",
                       "fade_colour"):
                it.unsupported.append((f"interior {w}", self.where(t)))
                self.color_spec() if w.startswith("fade_c") else self.expr()
            elif w == "media":
                it.unsupported.append(("media", self.where(t)))
                self.skip_balanced("{", "}")
            else:
                raise self.expected("ior, fade_distance, fade_power or '}'", t)

    def parse_color_map(self) -> list:
        self.expect_op("{")
        t = self.cur()
        if t[0] is T_NAME and isinstance(self.lookup(t[1]), list):  # color_map { Declared }
            self.f.pos += 1
            self.expect_op("}")
            return self.lookup(t[1])
        out = []
        while True:
            t = self.next()
            if self.is_op(t, "}"):
                return out
            if not self.is_op(t, "["):
                raise self.expected("'[' (a colour map entry) or '}'", t)
            v = self.num()
            self.accept_op(",")
            c1 = self.cur()
            if c1[0] == "num":  # the old form: [v1, v2 color c1 color c2]
                v2 = self.num()
                a = to_color(self.color_spec(), self, c1)
                self.accept_op(",")
                b = to_color(self.color_spec(), self, c1)
                out += [(v, a), (v2, b)]
                self.expect_op("]")
                continue
            if not self.is_op(c1, "]"):
                c = to_color(self.color_spec(), self, c1)
                self.accept_op(",")
                if not self.is_op(self.cur(), "]"):  # the old two-colour entry form
                    c2 = to_color(self.color_spec(), self, c1)
                    out.append((v, c))
                    c = c2
                out.append((v, c))
            self.expect_op("]")

    def parse_default(self, t) -> None:
        self.expect_op("{")
        while True:
            nt = self.cur()
            if self.is_op(nt, "}"):
                self.f.pos += 1
                return
            w = nt[1] if nt[0] is T_NAME else None
            d = self.default_texture
            if w == "texture":
                self.default_texture = self.parse_texture_block(None)
            elif w == "pigment":
                d.pigment = self.parse_pigment_block(d.pigment)
            elif w == "finish":
                d.finish = self.parse_finish_block(d.finish)
            elif w in ("normal", "radiosity"):
                self.f.pos += 1
                self.unsupported(f"#default {w}", self.where(nt))
                self.skip_balanced("{", "}")
            else:
                raise self.expected("texture, pigment or finish in #default", nt)

    # ---- camera, lights, settings ---------------------------------------------------
    def parse_camera(self) -> Camera:
        t = self.next()
        self.expect_op("{")
        c = Camera(where=self.where(t))
        nt = self.cur()
        if nt[0] is T_NAME and isinstance(self.lookup(nt[1]), Camera):
            self.f.pos += 1
            c = clone(self.lookup(nt[1]))
        while True:
            t = self.next()
            if self.is_op(t, "}"):
                return c
            w = t[1] if t[0] is T_NAME else None
            if w in ("perspective", "orthographic"):
                c.kind = w
            elif w in ("location", "direction", "up", "right", "sky", "look_at"):
                v = to_vec3(self.expr(), self, t)
                if w == "look_at":
                    c.look_at = v
                else:
                    setattr(c, w, v)
                    c.given = (*c.given, w)
            elif w == "angle":
                c.angle = self.num()
                self.accept_op(",")
                if self.peek()[0] == "num":
                    self.num()  # vertical angle of non-perspective cameras
            elif w in ("fisheye", "ultra_wide_angle", "omnimax", "panoramic", "cylinder",
                       "spherical", "mesh_camera"):
                c.unsupported.append((f"camera {w}", self.where(t)))
                c.kind = w  # drawn as a perspective one
                if w == "cylinder":
                    self.num()
                elif w == "mesh_camera":
                    self.skip_balanced("{", "}")
            elif w in ("aperture", "blur_samples", "focal_point", "confidence", "variance"):
                c.unsupported.append((f"camera {w}", self.where(t)))
                self.expr()
                if w == "blur_samples" and self.accept_op(","):
                    self.expr()
            elif w == "normal":
                c.unsupported.append(("camera normal", self.where(t)))
                self.skip_balanced("{", "}")
            else:
                m = self.transform_item(w, t) if w else None
                if m is None:
                    raise self.expected("a camera keyword or '}'", t)
                c.matrix = m @ c.matrix

    def parse_light(self) -> Light:
        t = self.next()
        where = self.where(t)
        self.expect_op("{")
        lt = Light(where)
        nt = self.cur()
        if nt[0] is T_NAME and isinstance(self.lookup(nt[1]), Light):
            self.f.pos += 1
            lt = clone(self.lookup(nt[1]))
        else:
            lt.location = self.vec()
            self.accept_op(",")
            c = self.cur()
            lt.color = to_color(self.color_spec(), self, c)
        while True:
            t = self.next()
            if self.is_op(t, "}"):
                return lt
            w = t[1] if t[0] is T_NAME else None
            if w == "parallel":
                lt.parallel = True
            elif w == "point_at":
                lt.point_at = self.vec()
            elif w == "shadowless":
                lt.shadowless = True
            elif w in ("fade_distance", "fade_power", "radius", "falloff", "tightness"):
                setattr(lt, w, self.num())
            elif w == "spotlight":
                lt.spotlight = True
            elif w == "area_light":
                a1 = self.vec()
                self.accept_op(",")
                a2 = self.vec()
                self.accept_op(",")
                n1 = self.num()
                self.accept_op(",")
                lt.area = (a1, a2, n1, self.num())
            elif w == "jitter":
                lt.jitter = True
            elif w == "adaptive":
                self.num()  # every light of the grid is sampled: adaptive's finest level
            elif w == "area_illumination":
                lt.area_illumination = self._optional_amount(1.0) > 0
            elif w in ("cylinder", "looks_like", "projected_through", "photons",
                       "media_interaction", "media_attenuation", "circular", "orient"):
                lt.unsupported.append((f"light_source {w}", self.where(t)))
                if w in ("looks_like", "projected_through", "photons"):
                    self.skip_balanced("{", "}")
                elif w in ("media_interaction", "media_attenuation"):
                    self._optional_amount(1.0)
            else:
                m = self.transform_item(w, t) if w else None
                if m is None:
                    raise self.expected("a light_source keyword or '}'", t)
                lt.matrix = m @ lt.matrix

    def parse_sky(self) -> Sky:
        t = self.next()
        self.expect_op("{")
        s = Sky()
        nt = self.cur()
        if nt[0] is T_NAME and isinstance(self.lookup(nt[1]), Sky):
            self.f.pos += 1
            s = clone(self.lookup(nt[1]))
        while True:
            t = self.cur()
            if self.is_op(t, "}"):
                self.f.pos += 1
                return s
            w = t[1] if t[0] is T_NAME else None
            if w == "pigment":  # each pigment a layer over the ones before
                s.pigments.append(self.parse_pigment_block(Pigment()))
                continue
            self.f.pos += 1
            m = self.transform_item(w, t) if w else None
            if m is not None:
                s.matrix = m @ s.matrix
            elif w == "emission":
                s.unsupported.append(("sky_sphere emission", self.where(t)))
                self.color_spec()
            else:
                raise self.expected("pigment, a transform or '}' in sky_sphere", t)

    def parse_global_settings(self) -> None:
        self.next()
        self.expect_op("{")
        while True:
            t = self.next()
            if self.is_op(t, "}"):
                return
            w = t[1] if t[0] is T_NAME else None
            if w in ("ambient_light", "irid_wavelength"):
                self.settings[w] = to_color(self.color_spec(), self, t)[:3]
            elif w in ("max_trace_level", "adc_bailout", "assumed_gamma", "max_intersections"):
                self.settings[w] = self.num()
            elif w in ("radiosity", "photons", "subsurface"):
                self.unsupported(f"global_settings {w}", self.where(t))
                self.skip_balanced("{", "}")
            elif w == "charset":
                self.raw_next()
            elif w in _SETTINGS_IGNORED:
                if self.is_op(self.f.toks[self.f.pos], "{"):
                    self.skip_balanced("{", "}")
                elif w == "hf_gray_16":  # its on/off is optional
                    self._optional_amount(1.0)
                else:
                    self.expr()
            else:
                raise self.expected("a global_settings keyword or '}'", t)

    def _declared(self, t, cls):
        """A declared value of type ``cls`` named by token t (an array element too), read;
        else None with nothing consumed."""
        if t[0] is not T_NAME:
            return None
        v = self.lookup(t[1])
        if isinstance(v, cls):
            self.f.pos += 1
            return v
        if isinstance(v, PovArray) and self.is_op(self.f.toks[self.f.pos + 1], "["):
            save = self.f.pos
            v = self.primary()
            if isinstance(v, cls):
                return v
            self.f.pos = save
        return None

    # ---- small readers -------------------------------------------------------------
    def num(self) -> float:
        t = self.cur()
        return fnum(self.expr(), self, t)

    def vec(self) -> tuple:
        t = self.cur()
        return to_vec3(self.expr(), self, t)


class Unsupported:
    """A declared value of an unsupported kind (a function, a normal, a material...)."""

    def __init__(self, kind: str, where: str):
        self.kind = kind
        self.where = where


def angle_to_fov(right_len: float, up_len: float, angle: float) -> float:
    """Vertical field of view (degrees) of POV-Ray's horizontal ``angle``."""
    return math.degrees(2 * math.atan(math.tan(math.radians(angle) / 2) * up_len / right_len))
