"""A :class:`Scene` written back as scanray's own TOML scene format (docs/scene-format.md),
so that an imported POV-Ray scene can be read, edited and rendered as TOML. Only keys that
differ from their defaults are written; meshes are written inline (vertices, faces,
normals), so the TOML file stands alone."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from scanray.scene import model as m

#: Object keys the scene format reads, by kind (anything else in the dataclass is derived).
_SKIP = {"kind", "material", "name", "transform", "file"}


def _clean(v):
    if isinstance(v, np.ndarray):
        return _clean(v.tolist())
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    if isinstance(v, (np.floating, float)):
        f = float(v)
        return int(f) if f.is_integer() and abs(f) < 1e15 else f
    if isinstance(v, (np.integer,)):
        return int(v)
    return v


def _non_default(obj, skip=()) -> dict:
    out = {}
    for f in dataclasses.fields(obj):
        if f.name in skip:
            continue
        v = getattr(obj, f.name)
        if f.default is not dataclasses.MISSING:
            d = f.default
        elif f.default_factory is not dataclasses.MISSING:
            d = f.default_factory()
        else:
            d = dataclasses.MISSING
        same = False
        if d is not dataclasses.MISSING:
            if isinstance(v, np.ndarray) or isinstance(d, np.ndarray):
                same = isinstance(v, np.ndarray) and isinstance(d, np.ndarray) and \
                    v.shape == d.shape and np.array_equal(v, d)
            else:
                same = v == d
        if not same and v is not None:
            out[f.name] = _clean(v)
    return out


def scene_to_dict(sc: m.Scene) -> dict:
    """The scene as the dict the TOML/JSON loader reads (scene.load.scene_from_dict)."""
    d: dict = {}
    cam = _non_default(sc.camera)
    if cam:
        d["camera"] = cam
    rs = _non_default(sc.render, skip=("sky",))
    if sc.render.sky:
        rs["sky"] = [_sky_layer(lay) for lay in sc.render.sky]
    if rs:
        d["render"] = rs
    if sc.lights:
        lights = []
        for lt in sc.lights:
            x = _non_default(lt)
            x["kind"] = lt.kind
            if lt.kind in ("point", "spot"):
                x["position"] = _clean(lt.position)
                x.pop("direction", None)
            else:
                x["direction"] = _clean(lt.direction)
                x.pop("position", None)
            lights.append(x)
        d["lights"] = lights
    mats = {k: _non_default(v) for k, v in sc.materials.items() if k != "default"}
    if mats:
        d["materials"] = mats
    objs = []
    for o in sc.objects:
        x = {"kind": o.kind}
        if o.material != "default":
            x["material"] = o.material
        if o.name:
            x["name"] = o.name
        x.update(_non_default(o, skip=_SKIP))
        if isinstance(o, m.Mesh):
            x["vertices"] = _clean(o.vertices)
            x["faces"] = _clean(o.faces)
        if o.transform is not None and not o.transform.is_identity:
            x["transform"] = _non_default(o.transform)
        objs.append(x)
    d["objects"] = objs
    return d


def _sky_layer(lay: m.SkyLayer) -> dict:
    """A sky layer as the ``[[render.sky]]`` table: colour rows [value, r, g, b], with
    filter and transmit only where some entry has them."""
    x = _non_default(lay, skip=("colors",))
    rows = np.asarray(lay.colors, dtype=float).reshape(-1, 6)
    x["colors"] = _clean(rows if rows[:, 4:].any() else rows[:, :4])
    return x


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, list):
        if v and isinstance(v[0], list):  # rows of numbers: one a line
            return "[\n" + "".join(f"  {_toml_value(x)},\n" for x in v) + "]"
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else _toml_value(k)


def to_toml(d: dict, header: str = "") -> str:
    """The scene dict as TOML text (tables, then arrays of tables)."""
    lines = [f"# {line}" for line in header.splitlines()]
    for table in ("camera", "render"):
        if table in d:
            items = {k: v for k, v in d[table].items() if k != "sky"}
            lines += ["", f"[{table}]"] + [f"{_key(k)} = {_toml_value(v)}"
                                          for k, v in items.items()]
    for layer in d.get("render", {}).get("sky", []):  # bottom layer first
        lines += ["", "[[render.sky]]"] + [f"{_key(k)} = {_toml_value(v)}"
                                           for k, v in layer.items()]
    for name, mt in d.get("materials", {}).items():
        lines += ["", f"[materials.{_key(name)}]"] + [f"{_key(k)} = {_toml_value(v)}"
                                                      for k, v in mt.items()]
    for arr in ("lights", "objects"):
        for x in d.get(arr, []):
            lines += ["", f"[[{arr}]]"] + [f"{_key(k)} = {_toml_value(v)}" for k, v in x.items()]
    return "\n".join(lines) + "\n"
