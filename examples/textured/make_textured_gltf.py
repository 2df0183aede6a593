"""Write the textured glTF example: a checker-textured cube on a polished metal plate.

    python examples/textured/make_textured_gltf.py

writes, beside this script, ``checker_cube.gltf`` (JSON), ``checker_cube.bin`` (vertex data)
and ``checker.png`` (a 64x64 sRGB texture with a numbered-corner marker, so a flipped or
mirrored uv shows). The file exercises what scanray reads from glTF: a node hierarchy with
TRS transforms, two meshes with their own metallic-roughness materials, a baseColor texture
with TEXCOORD_0, per-vertex normals, a perspective camera and KHR_lights_punctual lights.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from PIL import Image

HERE = Path(__file__).resolve().parent


def checker_png(path: Path, n: int = 64, cells: int = 4) -> None:
    """Orange/cream checker; the top-left cell is dark blue (image row 0 = glTF v = 0)."""
    y, x = np.mgrid[0:n, 0:n] // (n // cells)
    img = np.where(((x + y) % 2 == 0)[..., None], [235, 140, 40], [245, 235, 210])
    img[: n // cells, : n // cells] = [30, 40, 120]
    Image.fromarray(img.astype(np.uint8)).save(path)


def cube() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Unit cube centred at the origin: 24 vertices (4 a face), normals, uvs, 36 indices.

    uv (0, 0) is each face's top-left corner seen from outside, as glTF expects."""
    pos, nrm, uv, idx = [], [], [], []
    for axis in range(3):
        for sign in (1.0, -1.0):
            n = np.zeros(3)
            n[axis] = sign
            # u and v directions on the face, seen from outside: right and down
            up = np.array([0.0, 1.0, 0.0]) if axis != 1 else np.array([0.0, 0.0, -sign])
            right = np.cross(up, n)
            base = len(pos)
            for du, dv in ((0, 0), (1, 0), (1, 1), (0, 1)):
                p = 0.5 * n + (du - 0.5) * right + (0.5 - dv) * up
                pos.append(p)
                nrm.append(n)
                uv.append((du, dv))
            # counter-clockwise seen from outside
            idx += [base, base + 3, base + 2, base, base + 2, base + 1]
    return (np.array(pos, np.float32), np.array(nrm, np.float32), np.array(uv, np.float32),
            np.array(idx, np.uint16))


def plate(size: float = 3.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A square in y = 0 facing +y: positions, normals, indices."""
    h = size / 2
    pos = np.array([[-h, 0, -h], [h, 0, -h], [h, 0, h], [-h, 0, h]], np.float32)
    nrm = np.tile(np.array([0, 1, 0], np.float32), (4, 1))
    return pos, nrm, np.array([0, 2, 1, 0, 3, 2], np.uint16)


def main() -> None:
    checker_png(HERE / "checker.png")
    cpos, cnrm, cuv, cidx = cube()
    ppos, pnrm, pidx = plate()
    blobs, views, accessors = [], [], []

    def add(arr: np.ndarray, kind: str, target: int | None, minmax: bool = False) -> int:
        off = sum(len(b) for b in blobs)
        data = arr.tobytes()
        data += b"\0" * (-len(data) % 4)
        blobs.append(data)
        view = {"buffer": 0, "byteOffset": off, "byteLength": arr.nbytes}
        if target:
            view["target"] = target
        views.append(view)
        acc = {"bufferView": len(views) - 1,
               "componentType": 5123 if arr.dtype == np.uint16 else 5126,
               "count": len(arr), "type": kind}
        if minmax:
            acc["min"] = arr.min(axis=0).tolist()
            acc["max"] = arr.max(axis=0).tolist()
        accessors.append(acc)
        return len(accessors) - 1

    c_attr = {"POSITION": add(cpos, "VEC3", 34962, True), "NORMAL": add(cnrm, "VEC3", 34962),
              "TEXCOORD_0": add(cuv, "VEC2", 34962)}
    c_ind = add(cidx, "SCALAR", 34963)
    p_attr = {"POSITION": add(ppos, "VEC3", 34962, True), "NORMAL": add(pnrm, "VEC3", 34962)}
    p_ind = add(pidx, "SCALAR", 34963)
    binary = b"".join(blobs)
    (HERE / "checker_cube.bin").write_bytes(binary)

    def quat_y(deg: float) -> list[float]:
        a = math.radians(deg) / 2
        return [0.0, math.sin(a), 0.0, math.cos(a)]

    def look_quat(eye, target) -> list[float]:
        """Rotation taking the camera's -z to (target - eye), keeping +y up."""
        f = np.subtract(target, eye) / np.linalg.norm(np.subtract(target, eye))
        r = np.cross(f, [0, 1, 0])
        r /= np.linalg.norm(r)
        u = np.cross(r, f)
        rot = np.column_stack([r, u, -f])
        w = math.sqrt(max(0.0, 1 + np.trace(rot))) / 2
        x = (rot[2, 1] - rot[1, 2]) / (4 * w)
        y = (rot[0, 2] - rot[2, 0]) / (4 * w)
        z = (rot[1, 0] - rot[0, 1]) / (4 * w)
        return [float(x), float(y), float(z), float(w)]

    eye = [2.6, 2.2, 3.6]
    doc = {
        "asset": {"version": "2.0", "generator": "scanray examples/textured/make_textured_gltf.py"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "scene": 0,
        "scenes": [{"name": "checker cube", "nodes": [0, 3, 4, 5]}],
        "nodes": [
            {"name": "model", "translation": [0.0, 0.0, 0.0], "children": [1, 2]},
            {"name": "cube", "mesh": 0, "translation": [0.0, 0.6, 0.0], "rotation": quat_y(30.0),
             "scale": [1.2, 1.2, 1.2]},
            {"name": "plate", "mesh": 1},
            {"name": "camera", "camera": 0, "translation": eye,
             "rotation": look_quat(eye, [0.0, 0.5, 0.0])},
            {"name": "key", "translation": [-2.0, 4.0, 3.0],
             "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {"name": "sun", "rotation": [-0.3826834, 0.0, 0.0, 0.9238795],
             "extensions": {"KHR_lights_punctual": {"light": 1}}},
        ],
        "meshes": [
            {"name": "cube", "primitives": [{"attributes": c_attr, "indices": c_ind,
                                             "material": 0}]},
            {"name": "plate", "primitives": [{"attributes": p_attr, "indices": p_ind,
                                              "material": 1}]},
        ],
        "materials": [
            {"name": "checker", "pbrMetallicRoughness": {
                "baseColorTexture": {"index": 0}, "metallicFactor": 0.0,
                "roughnessFactor": 0.6}},
            {"name": "polished steel", "pbrMetallicRoughness": {
                "baseColorFactor": [0.8, 0.8, 0.85, 1.0], "metallicFactor": 1.0,
                "roughnessFactor": 0.3}, "doubleSided": True},
        ],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9729, "wrapS": 10497, "wrapT": 10497}],
        "images": [{"uri": "checker.png"}],
        "cameras": [{"type": "perspective", "perspective": {
            "yfov": math.radians(40.0), "aspectRatio": 4.0 / 3.0, "znear": 0.05}}],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"name": "key", "type": "point", "color": [1.0, 0.95, 0.9], "intensity": 25.0},
            {"name": "sun", "type": "directional", "color": [0.6, 0.7, 1.0], "intensity": 0.4},
        ]}},
        "buffers": [{"uri": "checker_cube.bin", "byteLength": len(binary)}],
        "bufferViews": views,
        "accessors": accessors,
    }
    (HERE / "checker_cube.gltf").write_text(json.dumps(doc, indent=1) + "\n")


if __name__ == "__main__":
    main()
