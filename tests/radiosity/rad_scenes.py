"""Small radiosity scenes shared by the tests: squares, a closed box."""

from __future__ import annotations

import numpy as np

from scanray.radiosity.mesh import build_mesh
from scanray.scene import layout as L
from scanray.scene.load import scene_from_dict
from scanray.scene.pack import pack


def square(z: float, up: bool, size: float = 1.0) -> list[list[float]]:
    """A size x size square centred on the z axis at height z, facing +z if ``up``."""
    h = size / 2
    v = [[-h, -h, z], [h, -h, z], [h, h, z], [-h, h, z]]
    return v if up else v[::-1]


def scene(objects: list[dict], materials: dict | None = None) -> dict:
    mats = {"m": {"color": [1.0, 1.0, 1.0], "kd": 0.5, "ka": 0.0, "two_sided": False}}
    mats.update(materials or {})
    return {"camera": {"position": [0.0, 0.0, -3.0], "look_at": [0.0, 0.0, 0.0],
                       "width": 16, "height": 16},
            "render": {"background": [0.0, 0.0, 0.0]},
            "materials": mats, "objects": objects}


def meshed(d: dict, patch_size: float, k: int = 1):
    """(packed, mesh, object index of each element)."""
    pk = pack(scene_from_dict(d))
    m = build_mesh(pk, patch_size, k)
    return pk, m, pk.arrays[L.S_PRIM_OBJ][m.pid]


def box_polygons(material: str = "m", size: float = 1.0) -> list[dict]:
    """The six inward-facing walls of a closed cube [0, size]^3 as polygons."""
    s = size
    c = np.array([[x, y, z] for z in (0, s) for y in (0, s) for x in (0, s)], float)
    # faces wound so that the normal points into the cube
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return [{"kind": "polygon", "material": material, "vertices": c[list(q)].tolist()}
            for q in quads]
