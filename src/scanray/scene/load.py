"""Scene files (TOML, JSON) and plain dicts to a validated :class:`Scene`.

Every problem raises :class:`SceneError` naming the source, the field path and what was
expected, e.g. ``scene.toml: objects[2].radius: must be > 0, got -1``. Unknown keys are
errors: a typo must never be silently ignored.
"""

from __future__ import annotations

import copy
import json
import math
import numbers
import os
import warnings
from itertools import repeat
from pathlib import Path
from typing import Any

import numpy as np

from scanray.errors import SceneError, SceneWarning
from scanray.scene import arrays as A
from scanray.scene import builtin
from scanray.scene import model as m
from scanray.scene.meshfiles.base import MESH_SUFFIXES
from scanray.scene.nogc import gc_paused
from scanray.scene.sphere_run import SphereRun
from scanray.tolerances import CAMERA_PARALLEL_REL, DEGENERATE_REL, PLANARITY_REL

#: Largest image a render may ask for (width * height): 16384^2 pixels, 3 GiB of float32
#: RGB. Beyond it an allocation fails in a way the user cannot read.
MAX_PIXELS = 16384 * 16384
#: bytes a pixel of the render's own image (float32 RGB), before AOVs and encoding
IMAGE_BYTES_PER_PIXEL = 12
MAX_SIDE = 65536
MAX_DEPTH = 64
#: TOML files this long or longer have their long arrays of numbers read by a kernel
#: (scene/toml_arrays.py); shorter ones parse in under ~20 ms as they are
MIN_TOML_ARRAYS_BYTES = 256 * 1024
MAX_SPP = 4096
MAX_LIGHT_SAMPLES = 4096
INDIRECT = ("none", "radiosity")


class _Ctx:
    """Where we are: the source name, for every message."""

    def __init__(self, source: str, base: Path | None):
        self.source = source
        self.base = base

    def fail(self, where: str, msg: str) -> SceneError:
        return SceneError(msg, self.source, where)


def _num(ctx, where, v, lo=-math.inf, hi=math.inf, lo_open=False, integer=False):
    # numbers.Real: Python and NumPy scalars alike (bool is an int to Python, not to us)
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real):
        kind = "an integer" if integer else "a number"
        raise ctx.fail(where, f"expected {kind}, got {A.short(v)}")
    try:
        finite = math.isfinite(v)
    except OverflowError:  # an integer beyond float64
        raise ctx.fail(where, f"must be finite (too large for a float), got {A.short(v)}") \
            from None
    if integer and finite and not float(v).is_integer():
        raise ctx.fail(where, f"expected an integer, got {v!r}")
    if not finite:
        raise ctx.fail(where, f"must be finite, got {v!r}")
    if lo_open and not v > lo:
        raise ctx.fail(where, f"must be > {lo:g}, got {v:g}")
    if not lo_open and v < lo:
        raise ctx.fail(where, f"must be >= {lo:g}, got {v:g}")
    if v > hi:
        raise ctx.fail(where, f"must be <= {hi:g}, got {v:g}")
    return int(v) if integer else float(v)


def _vec(ctx, where, v, n=3, nonzero=False, lo=-math.inf):
    if not A.is_sequence(v) or len(v) != n:
        raise ctx.fail(where, f"expected a list of {n} numbers, got {A.short(v)}")
    out = tuple(_num(ctx, f"{where}[{i}]", x, lo=lo) for i, x in enumerate(v))
    if nonzero and all(x == 0.0 for x in out):
        raise ctx.fail(where, "must not be the zero vector")
    return out


def _str(ctx, where, v, choices=None):
    if not isinstance(v, str):
        raise ctx.fail(where, f"expected a string, got {A.short(v)}")
    if choices is not None and v not in choices:
        raise ctx.fail(where, f"expected one of {', '.join(choices)}, got {A.short(v)}")
    return v


def _bool(ctx, where, v):
    if not isinstance(v, (bool, np.bool_)):
        raise ctx.fail(where, f"expected true or false, got {A.short(v)}")
    return v


def _table(ctx, where, v, allowed):
    if not isinstance(v, dict):
        raise ctx.fail(where, f"expected a table, got {A.short(v)}")
    for k in v:
        if k not in allowed:
            near = ", ".join(sorted(allowed))
            raise ctx.fail(f"{where}.{k}" if where else k, f"unknown key (expected one of: {near})")
    return v


def _array(ctx, where, v, cols):
    """(n, cols) float64 from an array or any sequence of rows (:mod:`scanray.scene.arrays`)."""
    return A.floats(ctx.fail, where, v, cols)


CAMERA_KEYS = {"position", "look_at", "up", "fov", "width", "height", "projection",
               "view_height"}
RENDER_KEYS = {"max_depth", "background", "ambient", "spp", "aa", "aa_threshold",
               "weight_cutoff", "cull", "light_samples", "indirect", "sky"}
SKY_KEYS = {"gradient", "offset", "colors"}
LIGHT_KEYS = {"kind", "position", "direction", "color", "falloff", "name", "shadows",
              "highlights", "fade_distance", "fade_power", "point_at", "spot_radius",
              "spot_falloff", "spot_tightness", "area_axis1", "area_axis2", "area_size",
              "area_jitter", "area_illumination"}
#: the most lights one area light is made of
MAX_AREA_LIGHTS = 4096
#: POV-Ray's finish and pigment terms (docs/scene-format.md, "POV-Ray's terms")
POV_MATERIAL_KEYS = {"filter", "transmit", "specular", "roughness", "brilliance", "metallic",
                     "fade_distance", "fade_power"}
MATERIAL_KEYS = {"color", "color2", "pattern", "scale", "ka", "kd", "ks", "shininess", "kr",
                 "kt", "ior", "texture", "wrap", "two_sided", "casts_shadow",
                 "pattern_matrix", "emission"} | POV_MATERIAL_KEYS
COMMON_KEYS = {"kind", "material", "name", "transform"}
OBJECT_KEYS = {
    "sphere": {"center", "radius"},
    "plane": {"point", "normal"},
    "polygon": {"vertices"},
    "box": {"min", "max"},
    "mesh": {"vertices", "faces", "normals", "uvs", "file", "smooth", "closed"},
    "cylinder": {"base", "cap", "radius", "open"},
    "cone": {"base", "base_radius", "cap", "cap_radius", "open"},
    "disc": {"center", "normal", "radius", "hole_radius"},
    "spheres": {"centers", "radii", "materials", "file"},
}
TOP_KEYS = {"camera", "render", "lights", "materials", "objects", "animation", "radiosity"}
RADIOSITY_KEYS = {"patch_size", "hemicube", "threshold", "max_shots", "elements_per_patch",
                  "ambient"}
MAX_HEMICUBE = 2048


def _camera(ctx, d) -> m.Camera:
    _table(ctx, "camera", d, CAMERA_KEYS)
    c = m.Camera()
    if "position" in d:
        c.position = _vec(ctx, "camera.position", d["position"])
    if "look_at" in d:
        c.look_at = _vec(ctx, "camera.look_at", d["look_at"])
    if "up" in d:
        c.up = _vec(ctx, "camera.up", d["up"], nonzero=True)
    if "fov" in d:
        c.fov = _num(ctx, "camera.fov", d["fov"], 0.0, 179.0, lo_open=True)
    if "width" in d:
        c.width = _num(ctx, "camera.width", d["width"], 1, MAX_SIDE, integer=True)
    if "height" in d:
        c.height = _num(ctx, "camera.height", d["height"], 1, MAX_SIDE, integer=True)
    if "projection" in d:
        c.projection = _str(ctx, "camera.projection", d["projection"],
                            ("perspective", "orthographic"))
    if "view_height" in d:
        c.view_height = _num(ctx, "camera.view_height", d["view_height"], 0.0, lo_open=True)
    check_camera(c, ctx)
    return c


def camera_from_dict(d: dict, source: str = "<camera>") -> m.Camera:
    """A validated Camera from a ``[camera]`` table (missing keys take the defaults)."""
    return _camera(_Ctx(source, None), d)


def check_camera(c: m.Camera, ctx: _Ctx | None = None) -> None:
    """Geometry of the camera and the image size, also after command-line overrides."""
    ctx = ctx or _Ctx("<options>", None)
    f = np.subtract(c.look_at, c.position)
    if not np.any(f):
        raise ctx.fail("camera.look_at", "must differ from camera.position")
    if (np.linalg.norm(np.cross(f, c.up))
            <= CAMERA_PARALLEL_REL * np.linalg.norm(f) * np.linalg.norm(c.up)):
        raise ctx.fail("camera.up", "must not be parallel to the viewing direction")
    n = c.width * c.height
    need = n * IMAGE_BYTES_PER_PIXEL
    have = physical_memory()
    if n > MAX_PIXELS or need > have:
        raise ctx.fail("camera.width", f"{c.width}x{c.height} = {n} pixels exceeds the limit "
                       f"({MAX_PIXELS} pixels, and this machine's {have / 2**30:.1f} GiB): "
                       f"the image alone needs {need / 2**30:.1f} GiB "
                       f"({IMAGE_BYTES_PER_PIXEL} bytes a pixel)")


def physical_memory() -> int:
    """Bytes of RAM on this machine (a large number where the OS does not say)."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 2**62


def _render(ctx, d) -> m.RenderSettings:
    _table(ctx, "render", d, RENDER_KEYS)
    r = m.RenderSettings()
    if "max_depth" in d:
        r.max_depth = _num(ctx, "render.max_depth", d["max_depth"], 0, MAX_DEPTH, integer=True)
    if "background" in d:
        r.background = _vec(ctx, "render.background", d["background"], lo=0.0)
    if "ambient" in d:
        r.ambient = _vec(ctx, "render.ambient", d["ambient"], lo=0.0)
    if "spp" in d:
        r.spp = _num(ctx, "render.spp", d["spp"], 1, MAX_SPP, integer=True)
    if "aa" in d:
        r.aa = _str(ctx, "render.aa", d["aa"], ("none", "stratified", "adaptive"))
    if "aa_threshold" in d:
        r.aa_threshold = _num(ctx, "render.aa_threshold", d["aa_threshold"], 0.0)
    if "weight_cutoff" in d:
        r.weight_cutoff = _num(ctx, "render.weight_cutoff", d["weight_cutoff"], 0.0, 1.0)
    if "cull" in d:
        r.cull = _bool(ctx, "render.cull", d["cull"])
    if "light_samples" in d:
        r.light_samples = _num(ctx, "render.light_samples", d["light_samples"], 1,
                               MAX_LIGHT_SAMPLES, integer=True)
    if "indirect" in d:
        r.indirect = _str(ctx, "render.indirect", d["indirect"], INDIRECT)
    if "sky" in d:
        v = d["sky"]
        layers = [("render.sky", v)] if isinstance(v, dict) else \
            [(f"render.sky[{i}]", x) for i, x in enumerate(v)] if A.is_sequence(v) else None
        if layers is None:
            raise ctx.fail("render.sky", f"expected a table or a list of tables, got "
                           f"{A.short(v)}")
        r.sky = [_sky_layer(ctx, w, x) for w, x in layers]
    return r


def _sky_layer(ctx, w, d) -> m.SkyLayer:
    """One ``render.sky`` layer: ``colors`` rows [value, r, g, b] or [value, r, g, b,
    filter, transmit], values ascending; ``gradient`` and ``offset`` (docs/scene-format.md)."""
    _table(ctx, w, d, SKY_KEYS)
    s = m.SkyLayer()
    if "gradient" in d:
        s.gradient = _vec(ctx, f"{w}.gradient", d["gradient"])
    if "offset" in d:
        s.offset = _num(ctx, f"{w}.offset", d["offset"])
    if "colors" not in d:
        raise ctx.fail(f"{w}.colors", "missing: a layer needs at least one colour "
                       "([value, r, g, b] rows)")
    rows = d["colors"]
    if not A.is_sequence(rows) or len(rows) == 0:
        raise ctx.fail(f"{w}.colors", f"expected a non-empty list of [value, r, g, b] rows, "
                       f"got {A.short(rows)}")
    out = []
    for i, row in enumerate(rows):
        wi = f"{w}.colors[{i}]"
        if not A.is_sequence(row) or len(row) not in (4, 6):
            raise ctx.fail(wi, f"expected [value, r, g, b] or [value, r, g, b, filter, "
                           f"transmit], got {A.short(row)}")
        vals = [_num(ctx, f"{wi}[0]", row[0])]
        vals += [_num(ctx, f"{wi}[{k}]", row[k], lo=0.0) for k in range(1, len(row))]
        if out and vals[0] < out[-1][0]:
            raise ctx.fail(f"{wi}[0]", f"values must be ascending, got {vals[0]:g} after "
                           f"{out[-1][0]:g}")
        out.append(tuple(vals + [0.0] * (6 - len(vals))))
    s.colors = tuple(out)
    return s


def _radiosity(ctx, d) -> m.RadiositySettings:
    _table(ctx, "radiosity", d, RADIOSITY_KEYS)
    r = m.RadiositySettings()
    if "patch_size" in d:
        r.patch_size = _num(ctx, "radiosity.patch_size", d["patch_size"], 0.0, lo_open=True)
    if "hemicube" in d:
        r.hemicube = _num(ctx, "radiosity.hemicube", d["hemicube"], 8, MAX_HEMICUBE,
                          integer=True)
        if r.hemicube % 2:
            raise ctx.fail("radiosity.hemicube", f"must be even, got {r.hemicube}")
    if "threshold" in d:
        r.threshold = _num(ctx, "radiosity.threshold", d["threshold"], 0.0, 1.0)
    if "max_shots" in d:
        r.max_shots = _num(ctx, "radiosity.max_shots", d["max_shots"], 0, 10**9, integer=True)
    if "elements_per_patch" in d:
        r.elements_per_patch = _num(ctx, "radiosity.elements_per_patch",
                                    d["elements_per_patch"], 1, 16, integer=True)
    if "ambient" in d:
        r.ambient = _bool(ctx, "radiosity.ambient", d["ambient"])
    return r


def _light(ctx, i, d) -> m.Light:
    w = f"lights[{i}]"
    _table(ctx, w, d, LIGHT_KEYS)
    lt = m.Light()
    lt.kind = _str(ctx, f"{w}.kind", d.get("kind", "point"), ("point", "directional", "spot"))
    if lt.kind in ("point", "spot"):
        if "direction" in d:
            raise ctx.fail(f"{w}.direction", "a point light has no direction (use position)")
        if "position" not in d:
            raise ctx.fail(f"{w}.position", "missing (a point light needs a position)")
        lt.position = _vec(ctx, f"{w}.position", d["position"])
    else:
        if "position" in d:
            raise ctx.fail(f"{w}.position", "a directional light has no position")
        if "direction" not in d:
            raise ctx.fail(f"{w}.direction", "missing (a directional light needs a direction)")
        lt.direction = _vec(ctx, f"{w}.direction", d["direction"], nonzero=True)
    if "color" in d:
        lt.color = _vec(ctx, f"{w}.color", d["color"], lo=0.0)
    if "falloff" in d:
        lt.falloff = _str(ctx, f"{w}.falloff", d["falloff"], ("none", "inverse_square"))
    if "shadows" in d:
        lt.shadows = _bool(ctx, f"{w}.shadows", d["shadows"])
    if "highlights" in d:
        lt.highlights = _bool(ctx, f"{w}.highlights", d["highlights"])
    if "fade_distance" in d:
        lt.fade_distance = _num(ctx, f"{w}.fade_distance", d["fade_distance"], 0.0)
    if "fade_power" in d:
        lt.fade_power = _num(ctx, f"{w}.fade_power", d["fade_power"], 0.0)
    _spot_and_area(ctx, w, d, lt)
    return lt


def _spot_and_area(ctx, w: str, d: dict, lt: m.Light) -> None:
    """A light's spot and area keys (docs/scene-format.md, ``[[lights]]``)."""
    spot = ("point_at", "spot_radius", "spot_falloff", "spot_tightness")
    if lt.kind != "spot":
        for k in spot:
            if k in d:
                raise ctx.fail(f"{w}.{k}", 'only a spot light has it (kind = "spot")')
    else:
        if "point_at" not in d:
            raise ctx.fail(f"{w}.point_at", "missing (a spot light needs a point to aim at)")
        lt.point_at = _vec(ctx, f"{w}.point_at", d["point_at"])
        if np.allclose(lt.point_at, lt.position):
            raise ctx.fail(f"{w}.point_at", "must differ from the position")
        for k in ("spot_radius", "spot_falloff"):
            if k in d:
                setattr(lt, k, _num(ctx, f"{w}.{k}", d[k], 0.0, 180.0))
        if "spot_tightness" in d:
            lt.spot_tightness = _num(ctx, f"{w}.spot_tightness", d["spot_tightness"], 0.0)
    area = ("area_axis1", "area_axis2", "area_size", "area_jitter", "area_illumination")
    if lt.kind == "directional":
        for k in area:
            if k in d:
                raise ctx.fail(f"{w}.{k}", "a directional light cannot be an area light")
        return
    for k in ("area_axis1", "area_axis2"):
        if k in d:
            setattr(lt, k, _vec(ctx, f"{w}.{k}", d[k]))
    if "area_size" in d:
        v = d["area_size"]
        if not (isinstance(v, (list, tuple)) and len(v) == 2):
            raise ctx.fail(f"{w}.area_size", f"expected [n1, n2], got {v!r}")
        n = tuple(_num(ctx, f"{w}.area_size[{i}]", x, 1, MAX_AREA_LIGHTS, integer=True)
                  for i, x in enumerate(v))
        if n[0] * n[1] > MAX_AREA_LIGHTS:
            raise ctx.fail(f"{w}.area_size", f"at most {MAX_AREA_LIGHTS} lights, got "
                           f"{n[0] * n[1]}")
        lt.area_size = n
    for k in ("area_jitter", "area_illumination"):
        if k in d:
            setattr(lt, k, _bool(ctx, f"{w}.{k}", d[k]))


def _material(ctx, name, d) -> m.Material:
    w = f"materials.{name}"
    _table(ctx, w, d, MATERIAL_KEYS)
    mt = m.Material()
    for k in ("color", "color2", "emission"):
        if k in d:
            setattr(mt, k, _vec(ctx, f"{w}.{k}", d[k], lo=0.0))
    if "pattern" in d:
        mt.pattern = _str(ctx, f"{w}.pattern", d["pattern"], ("solid", "checker", "texture"))
    if "scale" in d:
        mt.scale = _num(ctx, f"{w}.scale", d["scale"], 0.0, lo_open=True)
    for k in ("ka", "kd", "ks", "kr", "kt"):
        if k in d:
            setattr(mt, k, _num(ctx, f"{w}.{k}", d[k], 0.0))
    if "shininess" in d:
        mt.shininess = _num(ctx, f"{w}.shininess", d["shininess"], 0.0)
    if "ior" in d:
        mt.ior = _num(ctx, f"{w}.ior", d["ior"], 0.0, 10.0, lo_open=True)
    if "texture" in d:
        tex = _str(ctx, f"{w}.texture", d["texture"])
        mt.texture = str(ctx.base / tex) if ctx.base is not None else tex
    if "wrap" in d:
        mt.wrap = _str(ctx, f"{w}.wrap", d["wrap"], ("repeat", "clamp"))
    if "two_sided" in d:
        mt.two_sided = _bool(ctx, f"{w}.two_sided", d["two_sided"])
    for k in ("filter", "transmit"):
        if k in d:
            setattr(mt, k, _num(ctx, f"{w}.{k}", d[k], 0.0, 1.0))
    if mt.filter + mt.transmit > 1.0:
        raise ctx.fail(f"{w}.transmit", f"filter + transmit must be <= 1, got "
                       f"{mt.filter + mt.transmit:g}")
    for k in ("specular", "brilliance", "fade_distance", "fade_power"):
        if k in d:
            setattr(mt, k, _num(ctx, f"{w}.{k}", d[k], 0.0))
    if "roughness" in d:
        mt.roughness = _num(ctx, f"{w}.roughness", d["roughness"], 0.0, 1.0, lo_open=True)
    if "metallic" in d:
        mt.metallic = _num(ctx, f"{w}.metallic", d["metallic"], 0.0, 1.0)
    if "casts_shadow" in d:
        mt.casts_shadow = _bool(ctx, f"{w}.casts_shadow", d["casts_shadow"])
    if "pattern_matrix" in d:
        pm = _vec(ctx, f"{w}.pattern_matrix", d["pattern_matrix"], n=12)
        if abs(np.linalg.det(np.reshape(pm, (3, 4))[:, :3])) < 1e-300:
            raise ctx.fail(f"{w}.pattern_matrix", "must be invertible")
        mt.pattern_matrix = pm
    if mt.pattern == "texture" and mt.texture is None:
        raise ctx.fail(f"{w}.texture", "missing (pattern = \"texture\" needs a texture file)")
    return mt


def _transform(ctx, w, d) -> m.Transform:
    _table(ctx, w, d, {"scale", "rotate", "translate"})
    t = m.Transform()
    if "scale" in d:
        s = d["scale"]
        if isinstance(s, (int, float)) and not isinstance(s, bool):
            s = [s, s, s]
        t.scale = _vec(ctx, f"{w}.scale", s)
        if any(x == 0.0 for x in t.scale):
            raise ctx.fail(f"{w}.scale", f"must not be zero, got {list(t.scale)}")
    if "rotate" in d:
        t.rotate = _vec(ctx, f"{w}.rotate", d["rotate"])
    if "translate" in d:
        t.translate = _vec(ctx, f"{w}.translate", d["translate"])
    return t


def _polygon_vertices(ctx, w, v) -> np.ndarray:
    verts = _array(ctx, w, v, 3)
    if len(verts) < 3:
        raise ctx.fail(w, f"a polygon needs at least 3 vertices, got {len(verts)}")
    from scanray.scene.pack import newell_normal

    n = newell_normal(verts)
    size = float(np.ptp(verts, axis=0).max())
    if np.linalg.norm(n) <= DEGENERATE_REL * size * size:
        raise ctx.fail(w, "degenerate polygon (zero area)")
    n = n / np.linalg.norm(n)
    off = np.abs((verts - verts.mean(axis=0)) @ n).max()
    if off > PLANARITY_REL * size:
        raise ctx.fail(w, f"polygon is not planar (a vertex is {off:.3g} off its plane)")
    return verts


def _object(ctx, i, d, materials) -> m.Object:
    w = f"objects[{i}]"
    if not isinstance(d, dict):
        raise ctx.fail(w, f"expected a table, got {d!r}")
    kind = _str(ctx, f"{w}.kind", d.get("kind", None) if "kind" in d else None,
                tuple(OBJECT_KEYS)) if "kind" in d else None
    if kind is None:
        raise ctx.fail(f"{w}.kind", f"missing (expected one of {', '.join(OBJECT_KEYS)})")
    _table(ctx, w, d, COMMON_KEYS | OBJECT_KEYS[kind])
    mat = _str(ctx, f"{w}.material", d.get("material", "default"))
    if mat not in materials and mat != "default":
        raise ctx.fail(f"{w}.material", f"unknown material {mat!r} (defined: "
                       f"{', '.join(sorted(materials)) or 'none'})")
    common = {"material": mat, "name": d.get("name")}
    if common["name"] is not None:
        _str(ctx, f"{w}.name", common["name"])
    if "transform" in d:
        common["transform"] = _transform(ctx, f"{w}.transform", d["transform"])
    if kind == "sphere":
        o = m.Sphere("sphere", **common)
        if "center" in d:
            o.center = _vec(ctx, f"{w}.center", d["center"])
        if "radius" in d:
            o.radius = _num(ctx, f"{w}.radius", d["radius"], 0.0, lo_open=True)
        tr = o.transform
        if tr is not None and len(set(abs(s) for s in tr.scale)) != 1:
            raise ctx.fail(f"{w}.transform.scale", "a sphere takes a uniform scale only")
    elif kind == "plane":
        o = m.Plane("plane", **common)
        if "point" in d:
            o.point = _vec(ctx, f"{w}.point", d["point"])
        if "normal" in d:
            o.normal = _vec(ctx, f"{w}.normal", d["normal"], nonzero=True)
    elif kind == "polygon":
        if "vertices" not in d:
            raise ctx.fail(f"{w}.vertices", "missing")
        o = m.Polygon("polygon", **common, vertices=_polygon_vertices(ctx, f"{w}.vertices",
                                                                       d["vertices"]))
    elif kind == "box":
        o = m.Box("box", **common)
        if "min" in d:
            o.min = _vec(ctx, f"{w}.min", d["min"])
        if "max" in d:
            o.max = _vec(ctx, f"{w}.max", d["max"])
        if any(a >= b for a, b in zip(o.min, o.max, strict=True)):
            raise ctx.fail(f"{w}.max", f"must exceed min on every axis, got min {list(o.min)}"
                           f" max {list(o.max)}")
    elif kind in ("cylinder", "cone", "disc"):
        o = _axial(ctx, w, kind, d, common)
    elif kind == "spheres":
        o = _spheres(ctx, w, d, common, materials)
    else:
        o = _mesh(ctx, w, d, common, materials)  # a list for multi-material files
    return o


def _axial(ctx, w, kind, d, common) -> m.Cylinder | m.Cone | m.Disc:
    """A cylinder, cone or disc: positive sizes, distinct ends, a transform that keeps it
    circular (scene.pack.circle_scale: uniform, or a stretch along its axis)."""
    from scanray.scene.pack import circle_scale

    if kind == "disc":
        o = m.Disc("disc", **common)
        for k in ("center", "normal"):
            if k in d:
                setattr(o, k, _vec(ctx, f"{w}.{k}", d[k], nonzero=k == "normal"))
        if "radius" in d:
            o.radius = _num(ctx, f"{w}.radius", d["radius"], 0.0, lo_open=True)
        if "hole_radius" in d:
            o.hole_radius = _num(ctx, f"{w}.hole_radius", d["hole_radius"], 0.0)
        if o.hole_radius >= o.radius:
            raise ctx.fail(f"{w}.hole_radius", f"must be < radius ({o.radius:g}), got "
                           f"{o.hole_radius:g}")
        axis = np.asarray(o.normal, dtype=float)
    else:
        o = m.Cylinder("cylinder", **common) if kind == "cylinder" else m.Cone("cone", **common)
        for k in ("base", "cap"):
            if k in d:
                setattr(o, k, _vec(ctx, f"{w}.{k}", d[k]))
        if "open" in d:
            o.open = _bool(ctx, f"{w}.open", d["open"])
        axis = np.subtract(o.cap, o.base)
        if not np.any(axis):
            raise ctx.fail(f"{w}.cap", f"must differ from base (zero height), got {list(o.cap)}")
        if kind == "cylinder":
            if "radius" in d:
                o.radius = _num(ctx, f"{w}.radius", d["radius"], 0.0, lo_open=True)
        else:
            for k in ("base_radius", "cap_radius"):
                if k in d:
                    setattr(o, k, _num(ctx, f"{w}.{k}", d[k], 0.0))
            if o.base_radius == 0.0 and o.cap_radius == 0.0:
                raise ctx.fail(f"{w}.cap_radius", "base_radius and cap_radius must not both "
                               "be 0")
    tr = o.transform
    if tr is not None and not tr.is_identity and \
            circle_scale(tr.matrix()[:3, :3], axis / np.linalg.norm(axis),
                         kind != "disc") is None:
        raise ctx.fail(f"{w}.transform.scale", f"a {kind} takes a uniform scale, or one that "
                       f"stretches it along its axis only, got {list(tr.scale)}")
    return o


def _spheres(ctx, w, d, common, materials) -> m.Spheres:
    """The array form: ``centers`` (n, 3), ``radii`` (n,) or one number, ``materials`` (n,)
    names, or ``file`` = a .npy / .ply point file (docs/scene-format.md)."""
    file_radii = None
    if "file" in d:
        if "centers" in d:
            raise ctx.fail(f"{w}.file", "give either file or centers, not both")
        from scanray.scene.pointfiles import read_points

        f = _str(ctx, f"{w}.file", d["file"])
        path = (ctx.base / f) if ctx.base is not None else Path(f)
        where = f"{w}.file ({path})"
        centers, file_radii = read_points(path, f"{ctx.source}: {where}")
        centers = A.floats(ctx.fail, where, centers, 3)
    elif "centers" in d:
        centers = A.floats(ctx.fail, f"{w}.centers", d["centers"], 3)
    else:
        raise ctx.fail(f"{w}.centers", "missing (or give a point file as file)")
    n = len(centers)
    r = d.get("radii", file_radii)
    if r is None:
        radii = np.ones(n)
    elif isinstance(r, numbers.Real) and not isinstance(r, (bool, np.bool_)):
        radii = np.full(n, _num(ctx, f"{w}.radii", r, 0.0, lo_open=True))
    else:
        radii = A.floats(ctx.fail, f"{w}.radii", r, None, positive=True)
        if len(radii) != n:
            raise ctx.fail(f"{w}.radii", f"expected one radius, or one for each of the {n} "
                                         f"centers, got {len(radii)}")
    o = m.Spheres("spheres", **common, centers=centers, radii=radii)
    if "materials" in d:
        if "material" in d:
            raise ctx.fail(f"{w}.materials", "give either material or materials, not both")
        o.palette, o.material_index = _material_names(ctx, f"{w}.materials", d["materials"],
                                                      n, materials)
    tr = o.transform
    if tr is not None and len(set(abs(s) for s in tr.scale)) != 1:
        raise ctx.fail(f"{w}.transform.scale", "spheres take a uniform scale only")
    return o


def _material_names(ctx, where, names, n, materials) -> tuple[list[str], np.ndarray]:
    """Per-sphere material names as (distinct names in order of first use, (n,) index into
    them), checked. C-level passes over the names (a dict of them, then a map through it):
    100,000 names take ~8 ms, against ~25 ms for a NumPy string array and np.unique."""
    if isinstance(names, np.ndarray) and names.ndim == 1:
        names = names.tolist()
    if not A.is_sequence(names) or len(names) != n:
        got = f"{len(names)} items" if A.is_sequence(names) else A.short(names)
        raise ctx.fail(where, f"expected a list of {n} material names (one a center), got "
                              f"{got}")
    try:
        distinct = dict.fromkeys(names)
    except TypeError:  # a list or a mapping among them
        distinct = None
    if distinct is None or not all(map(isinstance, distinct, repeat(str))):
        i = next(i for i, x in enumerate(names) if not isinstance(x, str))
        raise ctx.fail(f"{where}[{i}]", f"expected a material name, got {A.short(names[i])}")
    for p in distinct:
        if p not in materials:
            i = names.index(p)
            raise ctx.fail(f"{where}[{i}]", f"unknown material {p!r} (defined: "
                                            f"{', '.join(sorted(materials))})")
    slot = {p: k for k, p in enumerate(distinct)}
    return list(distinct), np.fromiter(map(slot.__getitem__, names), np.int64, n)


def _faces(ctx, where, faces, n_vertices) -> np.ndarray:
    """(n, 3) int64 triangles: an (n, 3) array or sequence checked in bulk, or index lists
    of any length >= 3 (polygons, fan-triangulated) as TOML and JSON write them."""
    # C-level passes (map, set): a million faces take ~0.1 s here, generators ~1 s
    if isinstance(faces, list) and faces and all(map(isinstance, faces, repeat(list))) \
            and set(map(len, faces)) != {3}:
        from scanray.scene.meshfiles.base import triangulate_faces

        try:
            return triangulate_faces(faces, n_vertices)
        except ValueError as e:
            raise ctx.fail(where, str(e)) from None
    return A.index_rows(ctx.fail, where, faces, 3, n_vertices)


def _mesh(ctx, w, d, common, materials) -> m.Mesh | list[m.Mesh]:
    from scanray.scene.meshfiles import base as meshes
    from scanray.scene.meshfiles.read import load_mesh_file

    smooth = _bool(ctx, f"{w}.smooth", d["smooth"]) if "smooth" in d else False
    if "file" in d:
        if "vertices" in d or "faces" in d:
            raise ctx.fail(f"{w}.file", "give either file or vertices + faces, not both")
        f = _str(ctx, f"{w}.file", d["file"])
        path = (ctx.base / f) if ctx.base is not None else Path(f)
        # one Mesh per material of the file; the file's materials join the scene's as
        # "<stem>/<name>" unless the object names a material, which then covers every part
        mf = load_mesh_file(path, where=f"{ctx.source}: {w}.file")
        rename = meshes.add_file_materials(mf, materials, path.stem) \
            if common["material"] == "default" else {}
        parts = mf.meshes
        for k, o in enumerate(parts):
            o.material = rename.get(o.material, common["material"])
            if common.get("name"):
                o.name = common["name"] if len(parts) == 1 else f"{common['name']}[{k}]"
            o.transform = common.get("transform")
            o.file = str(path)
            o.smooth = smooth or o.smooth
        return parts if len(parts) > 1 else parts[0]
    else:
        if "vertices" not in d or "faces" not in d:
            raise ctx.fail(w, "a mesh needs file, or vertices and faces")
        o = m.Mesh("mesh", **common)
        o.vertices = _array(ctx, f"{w}.vertices", d["vertices"], 3)
        o.faces = _faces(ctx, f"{w}.faces", d["faces"], len(o.vertices))
        if "normals" in d:
            o.normals = _array(ctx, f"{w}.normals", d["normals"], 3)
            if len(o.normals) != len(o.vertices):
                raise ctx.fail(f"{w}.normals", "needs one normal per vertex")
        if "uvs" in d:
            o.uvs = _array(ctx, f"{w}.uvs", d["uvs"], 2)
            if len(o.uvs) != len(o.vertices):
                raise ctx.fail(f"{w}.uvs", "needs one uv per vertex")
    o.smooth = smooth or o.smooth
    if "closed" in d:
        o.closed = _bool(ctx, f"{w}.closed", d["closed"])
    return o


#: sphere tables of only these keys are validated in bulk (a scene of 100,000 of them)
PLAIN_SPHERE_KEYS = frozenset({"kind", "center", "radius", "material"})


def _plain_spheres(group: list[dict], materials: dict) -> list[m.Sphere] | None:
    """The spheres of ``group`` (tables of :data:`PLAIN_SPHERE_KEYS`) checked with a few
    C-level passes and NumPy instead of a Python call a field; None if any of them fails a
    check, so that the per-object validator finds it and names it."""
    if not group:
        return None
    from itertools import chain

    default = m.Sphere("sphere")
    centers = [x.get("center", default.center) for x in group]
    radii = [x.get("radius", default.radius) for x in group]
    names = [x.get("material", "default") for x in group]
    try:
        if set(map(len, centers)) != {3} or not set(map(type, chain.from_iterable(centers))) \
                <= {int, float} or not set(map(type, radii)) <= {int, float} \
                or not set(map(type, names)) <= {str}:
            return None
        c = np.array(centers, dtype=np.float64)
        r = np.array(radii, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        return None
    return _sphere_objects(names, c, r, materials)


def _spheres_ok(names, c: np.ndarray, r: np.ndarray, materials: dict) -> bool:
    """Whether every one of the material ``names`` is a material, every centre (c) and
    radius (r) finite and every radius > 0."""
    return set(names) <= set(materials) | {"default"} and bool(np.isfinite(c).all()) \
        and bool(np.isfinite(r).all()) and bool((r > 0).all())


def _sphere_objects(names: list[str], c: np.ndarray, r: np.ndarray,
                    materials: dict) -> list[m.Sphere] | None:
    """Spheres of material ``names``, centres c ((k, 3) float64) and radii r ((k,)), or None
    where :func:`_spheres_ok` fails."""
    if c.shape != (len(names), 3) or not _spheres_ok(names, c, r, materials):
        return None
    # positional: kind, material, name, transform, center, radius; zip makes the centres'
    # tuples (100,000 spheres: 52 ms against 69 ms for a tuple() of each row)
    centres = zip(*c.T.tolist(), strict=True)
    return [m.Sphere("sphere", mt, None, None, cc, rr)
            for mt, cc, rr in zip(names, centres, r.tolist(), strict=True)]


class _RunFailed(Exception):
    """A run of sphere tables read as columns failed a check: load_scene parses the file
    again as written, for the per-object validator's message."""


def _run_spheres(run: SphereRun, materials: dict, compact: bool) -> list[m.Object]:
    """The spheres of a run of plain sphere tables (scene/toml_tables.py), as
    :func:`_plain_spheres` makes them of the tables, or with ``compact`` as one
    :class:`~scanray.scene.model.Spheres` that keeps each its own object (``separate``);
    raises _RunFailed where one fails."""
    default = m.Sphere("sphere")
    c = np.where(run.has_center[:, None], run.centers, np.array(default.center, float))
    r = np.where(run.has_radius, run.radii, float(default.radius))
    palette = run.palette + ["default"]
    if compact:
        # the names the tables use, in the palette's order (a table without one: default)
        used, index = np.unique(np.where(run.index < 0, len(run.palette), run.index),
                                return_inverse=True)
        names = [palette[k] for k in used]
        if not _spheres_ok(names, c, r, materials):
            raise _RunFailed
        return [m.Spheres("spheres", centers=c, radii=r, palette=names,
                          material_index=index.astype(np.int64), separate=True)]
    spheres = _sphere_objects(np.array(palette, dtype=object)[run.index].tolist(), c, r,
                              materials)
    if spheres is None:
        raise _RunFailed
    return spheres


def scene_from_dict(d: dict[str, Any], source: str = "<dict>", base: Path | None = None,
                    compact: bool = False) -> m.Scene:
    """Validate a scene given as a plain dict (the TOML/JSON schema) and build it.
    ``compact``: see :func:`load_scene`."""
    ctx = _Ctx(source, base)
    _table(ctx, "", d, TOP_KEYS)
    sc = m.Scene(source=source)
    if "camera" in d:
        sc.camera = _camera(ctx, d["camera"])
    if "render" in d:
        sc.render = _render(ctx, d["render"])
    lights = d.get("lights", [])
    if not isinstance(lights, list):
        raise ctx.fail("lights", "expected a list of light tables")
    sc.lights = [_light(ctx, i, x) for i, x in enumerate(lights)]
    mats = d.get("materials", {})
    if not isinstance(mats, dict):
        raise ctx.fail("materials", "expected a table of named materials")
    sc.materials = {"default": m.Material()}
    for name, md in mats.items():
        sc.materials[name] = _material(ctx, name, md)
    objs = d.get("objects", [])
    if not isinstance(objs, list):
        raise ctx.fail("objects", "expected a list of object tables")
    plain = [type(x) is dict and x.get("kind") == "sphere" and x.keys() <= PLAIN_SPHERE_KEYS
             for x in objs]
    bulk = iter(_plain_spheres([x for x, p in zip(objs, plain, strict=True) if p],
                               sc.materials) or ())
    sc.objects = []
    i = 0  # the object's index in the file: a run of sphere tables read as columns is many
    for k, x in enumerate(objs):
        if type(x) is SphereRun:
            sc.objects.extend(_run_spheres(x, sc.materials, compact))
            i += len(x)
            continue
        o = next(bulk, None) if plain[k] else None
        if o is None:  # everything else, and plain spheres the bulk check did not pass
            o = _object(ctx, i, x, sc.materials)
        sc.objects.extend(o if isinstance(o, list) else [o])
        i += 1
    if "radiosity" in d:
        sc.radiosity = _radiosity(ctx, d["radiosity"])
    if not sc.objects:
        warnings.warn(f"{source}: the scene has no objects ({len(sc.lights)} lights): the "
                      "image will show only the background", SceneWarning, stacklevel=2)
    if "animation" in d:
        sc.animation = d["animation"]  # validated by the animation module
    return sc


def parse_toml(text: str, source: str, sphere_runs: bool = False) -> dict[str, Any]:
    """TOML text to a dict: rtoml (compiled, ~3.5x faster than tomllib on a 10 MB scene,
    benchmarks/scenefile.py) where it is installed, else the standard library's tomllib.
    In a big file, long arrays of numbers come back as NumPy arrays, read by a kernel
    (scene/toml_arrays.py: 4.5 MB of sphere centres and radii in ~25 ms instead of ~0.25 s),
    and with ``sphere_runs`` each run of plain sphere tables as one
    :class:`~scanray.scene.sphere_run.SphereRun` in ``objects``, for scene_from_dict
    (scene/toml_tables.py)."""
    try:
        import rtoml

        loads = rtoml.loads
    except ImportError:
        try:
            import tomllib
        except ModuleNotFoundError:  # Python 3.10
            import tomli as tomllib
        loads = tomllib.loads
    try:
        if len(text) < MIN_TOML_ARRAYS_BYTES:
            return loads(text)
        from scanray.scene import toml_arrays, toml_tables

        def with_arrays(t: str) -> dict[str, Any]:
            return toml_arrays.parse(t, loads)

        return toml_tables.parse(text, with_arrays) if sphere_runs else with_arrays(text)
    except (ValueError, RecursionError) as e:  # rtoml's and tomllib's errors are ValueErrors
        raise SceneError(f"invalid TOML: {' '.join(str(e).split())}", source) from None


def read_scene_file(path: str | Path, sphere_runs: bool = False) -> dict[str, Any]:
    """Parse a TOML or JSON file into a dict; parse errors name the file and line.
    ``sphere_runs``: see :func:`parse_toml`."""
    p = Path(path)
    src = str(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SceneError("no such file", src) from None
    except (OSError, UnicodeDecodeError) as e:
        raise SceneError(f"cannot read: {e}", src) from None
    suffix = p.suffix.lower()
    if suffix == ".json":
        try:
            d = json.loads(text)
        except json.JSONDecodeError as e:
            raise SceneError(f"invalid JSON at line {e.lineno} column {e.colno}: {e.msg}",
                             src) from None
        except (ValueError, RecursionError) as e:  # a number past int's digit limit; nesting
            raise SceneError(f"invalid JSON: {' '.join(str(e).split())}", src) from None
    elif suffix == ".toml":
        d = parse_toml(text, src, sphere_runs)
    else:
        raise SceneError(f"unknown scene format {suffix!r} (expected .toml or .json)", src)
    if not isinstance(d, dict):
        raise SceneError("expected a table at the top level", src)
    return d




def load_scene(source: str | Path | dict | m.Scene | None = None,
               compact: bool = False) -> m.Scene:
    """A scene from a TOML/JSON file, a POV-Ray scene (.pov, docs/povray.md), a mesh file,
    a dict, or (None) the built-in default.

    ``compact``: for a caller that renders the scene and does not look at its objects one
    by one (``scanray render``). A run of plain sphere tables that the reader took in as
    columns (scene/toml_tables.py: a big TOML file) then becomes one
    :class:`~scanray.scene.model.Spheres` with ``separate`` set, which packs in a few NumPy
    steps, instead of a :class:`~scanray.scene.model.Sphere` a table. The packed scene,
    and so every picture, id and name, is the same either way."""
    if source is None:
        return default_scene()
    if isinstance(source, m.Scene):
        return source
    if isinstance(source, dict):
        with gc_paused():
            return scene_from_dict(source)
    path = Path(source)
    if path.suffix.lower() == ".pov":
        from scanray.scene.pov import load_pov

        return load_pov(path)
    if path.suffix.lower() in MESH_SUFFIXES:
        from scanray.scene.meshfiles import scene_for_mesh_file

        return scene_for_mesh_file(path)
    with gc_paused():  # a file of 100,000 tables: see scene/nogc.py
        try:
            d = read_scene_file(path, sphere_runs=True)
            return scene_from_dict(d, source=str(source), base=path.parent, compact=compact)
        except _RunFailed:  # the tables as the parser reads them, for the message
            d = read_scene_file(path)
            return scene_from_dict(d, source=str(source), base=path.parent)


def default_scene() -> m.Scene:
    """The Whitted scene of the README (:data:`builtin.DEFAULT_SCENE`), as a fresh Scene."""
    return scene_from_dict(copy.deepcopy(builtin.DEFAULT_SCENE), source="<default scene>")


def cornell_box() -> m.Scene:
    """The Cornell box (Goral et al. 1984) with a point lamp, as a fresh :class:`Scene`."""
    return scene_from_dict(copy.deepcopy(builtin.CORNELL_BOX), source="<cornell box>")
