"""The spheres-N scenes: N random spheres over a checkered plane, one point light.

Seeded (``numpy.random.default_rng(SEED + n)``), so the same N always gives the same file.
Sphere radii shrink as ``R10 * sqrt(10 / N)`` so that the spheres cover about the same share
of the image at every N: the picture keeps the same amount of shading work (primary, shadow
and reflected rays) and only the search for the nearest sphere grows with N.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

SEED = 20240601
#: sphere centres lie in x, z in [-HALF, HALF] and y in [r, r + HEIGHT]
HALF = 4.0
HEIGHT = 2.0
#: radius at N = 10
R10 = 0.7
#: materials the spheres draw from: matte and mirror-like, random colours
N_MATERIALS = 8
MIRROR_SHARE = 0.25
SIZES = (10, 100, 1_000, 10_000, 100_000)


def radius(n: int) -> float:
    """Sphere radius of the spheres-n scene (scene units)."""
    return R10 * math.sqrt(10.0 / n)


def spheres_scene(n: int, width: int = 1280, height: int = 720) -> dict[str, Any]:
    """The spheres-n scene as a scanray scene dict (the JSON schema of scene files)."""
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    rng = np.random.default_rng(SEED + n)
    r = radius(n)
    materials: dict[str, Any] = {
        "floor": {"pattern": "checker", "color": [0.8, 0.8, 0.8], "color2": [0.3, 0.3, 0.35],
                  "scale": 1.0, "ka": 0.1, "kd": 0.8},
    }
    for k in range(N_MATERIALS):
        c = [round(float(x), 4) for x in 0.2 + 0.75 * rng.random(3)]
        if k < N_MATERIALS * MIRROR_SHARE:
            materials[f"m{k}"] = {"color": c, "ka": 0.05, "kd": 0.3, "ks": 0.6,
                                  "shininess": 80, "kr": 0.5}
        else:
            materials[f"m{k}"] = {"color": c, "ka": 0.1, "kd": 0.75, "ks": 0.3,
                                  "shininess": 30}
    xz = rng.uniform(-HALF, HALF, size=(n, 2))
    y = r + HEIGHT * rng.random(n)
    mat = rng.integers(0, N_MATERIALS, size=n)
    objects: list[dict[str, Any]] = [
        {"kind": "plane", "name": "floor", "point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0],
         "material": "floor"}]
    for i in range(n):
        objects.append({"kind": "sphere", "center": [round(float(xz[i, 0]), 6),
                                                     round(float(y[i]), 6),
                                                     round(float(xz[i, 1]), 6)],
                        "radius": round(r, 6), "material": f"m{int(mat[i])}"})
    return {
        "camera": {"position": [0.0, 6.5, -9.5], "look_at": [0.0, 0.6, 0.0],
                   "up": [0.0, 1.0, 0.0], "fov": 40.0, "width": width, "height": height},
        "render": {"max_depth": 3, "background": [0.5, 0.65, 0.85], "ambient": [1.0, 1.0, 1.0]},
        "lights": [{"kind": "point", "position": [-6.0, 10.0, -4.0], "color": [1.0, 1.0, 1.0]}],
        "materials": materials,
        "objects": objects,
    }


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(v)


def to_toml(d: dict[str, Any]) -> str:
    """A scene dict of this module's shape as TOML: scalar keys, tables of tables
    (``[materials.NAME]``) and arrays of tables (``[[objects]]``)."""
    out: list[str] = []

    def keys(t: dict[str, Any]) -> None:
        out.extend(f"{k} = {_toml_value(v)}" for k, v in t.items())

    for name, v in d.items():
        if isinstance(v, list):
            for t in v:
                out.append(f"\n[[{name}]]")
                keys(t)
        elif all(isinstance(x, dict) for x in v.values()):
            for sub, t in v.items():
                out.append(f"\n[{name}.{sub}]")
                keys(t)
        else:
            out.append(f"\n[{name}]")
            keys(v)
    return "\n".join(out).lstrip("\n") + "\n"


def spheres_array_scene(n: int, width: int = 1280, height: int = 720) -> dict[str, Any]:
    """The spheres-n scene with its spheres as one ``kind = "spheres"`` object (the array
    form of docs/scene-format.md): the same spheres, materials and order."""
    d = spheres_scene(n, width, height)
    objs = d["objects"]
    sph = [o for o in objs if o["kind"] == "sphere"]
    d["objects"] = [o for o in objs if o["kind"] != "sphere"] + [{
        "kind": "spheres", "centers": [o["center"] for o in sph],
        "radii": [o["radius"] for o in sph], "materials": [o["material"] for o in sph]}]
    return d
