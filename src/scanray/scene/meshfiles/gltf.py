"""glTF 2.0 (.gltf JSON + buffers, or one .glb) to meshes, materials, cameras and lights.

Read here rather than through trimesh because we need what trimesh drops or merges: the node
graph's cameras and KHR_lights_punctual lights, each primitive with its own material, and
strict bounds on every accessor (a file can claim any count; nothing is allocated before the
claim is checked against the bytes that exist). The tests compare the triangles with
trimesh's reading of the same files.

Specification: Khronos glTF 2.0 (sections 3.6 binary data, 3.7 geometry, 3.9 materials,
3.10 cameras, 4.4 GLB) and the KHR_lights_punctual, KHR_materials_transmission and
KHR_materials_ior extensions. Mapping rules: docs/meshes.md.
"""

from __future__ import annotations

import base64
import hashlib
import json
import math
import struct
import tempfile
from pathlib import Path
from urllib.parse import unquote

import numpy as np

from scanray.errors import SceneError
from scanray.scene import model as m
from scanray.scene.meshfiles.base import MAX_TRIANGLES, MeshFile, checked_mesh, warn

GLB_MAGIC = b"glTF"
CHUNK_JSON = 0x4E4F534A
CHUNK_BIN = 0x004E4942
#: componentType -> numpy dtype (little-endian), spec 3.6.2.2
COMPONENT = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
#: the divisor of a normalized integer component (spec 3.11, "normalized")
NORM_DIV = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0, 5125: 4294967295.0}
N_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
#: extensions whose absence from this reader would make the file render wrongly
SUPPORTED_EXTENSIONS = {"KHR_lights_punctual", "KHR_materials_transmission", "KHR_materials_ior",
                        "KHR_texture_transform", "KHR_materials_emissive_strength"}
#: node depth beyond which the hierarchy is taken to be cyclic (the spec forbids cycles)
MAX_NODE_DEPTH = 256
#: Whitted parameters of the metallic-roughness rule (docs/meshes.md)
SHININESS_RANGE = (1.0, 1000.0)
KS_DIELECTRIC = 0.3
KD_SCALE = 0.9
DEFAULT_IOR = 1.5  # KHR_materials_ior's default
#: image height for a camera that states only an aspect ratio
CAMERA_HEIGHT = 480


class _Reader:
    """One glTF document: its JSON, its buffers, and checked accessor reads."""

    def __init__(self, path: Path, where: str):
        self.path = path
        self.where = where
        self.doc, glb_bin = self._container()
        if not isinstance(self.doc, dict):
            raise self.fail("", "expected a JSON object at the top level")
        asset = self.doc.get("asset")
        if not isinstance(asset, dict) or not str(asset.get("version", "")).startswith("2"):
            raise self.fail("asset.version", f"expected glTF 2.x, got {asset!r}")
        required = set(self.doc.get("extensionsRequired", []) or [])
        missing = sorted(required - SUPPORTED_EXTENSIONS)
        if missing:
            raise self.fail("extensionsRequired", f"needs {', '.join(missing)}, which this "
                            "reader does not support (export without compression?)")
        self.buffers = [self._buffer(i, b, glb_bin) for i, b in enumerate(self._list("buffers"))]

    def fail(self, field: str, msg: str) -> SceneError:
        return SceneError(msg, self.where, field or None)

    def _container(self) -> tuple[object, bytes | None]:
        """The JSON document and, for GLB, the BIN chunk (spec 4.4)."""
        data = self.path.read_bytes()
        if self.path.suffix.lower() == ".glb" or data[:4] == GLB_MAGIC:
            if len(data) < 20 or data[:4] != GLB_MAGIC:
                raise self.fail("", "not a GLB file (bad magic or too short)")
            version, length = struct.unpack_from("<II", data, 4)
            if version != 2:
                raise self.fail("", f"GLB version {version}, expected 2")
            if length > len(data):
                raise self.fail("", f"GLB header claims {length} bytes, the file has "
                                f"{len(data)} (truncated)")
            chunks, pos = {}, 12
            while pos + 8 <= length:
                clen, ctype = struct.unpack_from("<II", data, pos)
                if pos + 8 + clen > length:
                    raise self.fail("", f"GLB chunk at byte {pos} claims {clen} bytes, past "
                                    "the end of the file (truncated)")
                chunks.setdefault(ctype, data[pos + 8:pos + 8 + clen])
                pos += 8 + clen + (-clen % 4)
            if CHUNK_JSON not in chunks:
                raise self.fail("", "GLB file has no JSON chunk")
            text, glb_bin = chunks[CHUNK_JSON], chunks.get(CHUNK_BIN)
        else:
            text, glb_bin = data, None
        try:
            return json.loads(text.decode("utf-8")), glb_bin
        except (UnicodeDecodeError, json.JSONDecodeError) as e:
            raise self.fail("", f"invalid glTF JSON: {e}") from None

    def _list(self, key: str) -> list:
        v = self.doc.get(key, [])
        if not isinstance(v, list):
            raise self.fail(key, "expected a list")
        return v

    def item(self, key: str, i) -> dict:
        """``doc[key][i]``, checked."""
        lst = self._list(key)
        if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < len(lst):
            raise self.fail(key, f"index {i!r} out of range 0..{len(lst) - 1}")
        if not isinstance(lst[i], dict):
            raise self.fail(f"{key}[{i}]", "expected an object")
        return lst[i]

    def _uri_bytes(self, uri: str, field: str) -> bytes | None:
        """A data: URI decoded, or a file relative to the glTF; None if the file is missing."""
        if uri.startswith("data:"):
            head, _, payload = uri.partition(",")
            try:
                return base64.b64decode(payload, validate=False) if head.endswith(";base64") \
                    else unquote(payload).encode("latin-1")
            except ValueError as e:
                raise self.fail(field, f"bad data URI: {e}") from None
        p = self.path.parent / unquote(uri)
        try:
            return p.read_bytes()
        except OSError:
            return None

    def _buffer(self, i: int, b, glb_bin: bytes | None) -> bytes:
        w = f"buffers[{i}]"
        if not isinstance(b, dict):
            raise self.fail(w, "expected an object")
        n = _int(self, f"{w}.byteLength", b.get("byteLength"), 1)
        if "uri" in b:
            data = self._uri_bytes(str(b["uri"]), f"{w}.uri")
            if data is None:
                raise self.fail(f"{w}.uri", f"buffer file {b['uri']!r} not found")
        elif i == 0 and glb_bin is not None:
            data = glb_bin
        else:
            raise self.fail(w, "buffer has no uri and there is no GLB BIN chunk")
        if len(data) < n:
            raise self.fail(f"{w}.byteLength", f"claims {n} bytes, the data has {len(data)} "
                            "(truncated)")
        return data

    def accessor(self, i) -> np.ndarray:
        """Accessor ``i`` as an (count, components) array: float64, or int64 for integer
        types that are not normalized. Every offset is checked against its buffer view."""
        a = self.item("accessors", i)
        w = f"accessors[{i}]"
        ctype = a.get("componentType")
        if ctype not in COMPONENT:
            raise self.fail(f"{w}.componentType", f"expected one of {sorted(COMPONENT)}, "
                            f"got {ctype!r}")
        if a.get("type") not in N_COMPONENTS:
            raise self.fail(f"{w}.type", f"expected one of {', '.join(N_COMPONENTS)}")
        if "sparse" in a:
            raise self.fail(f"{w}.sparse", "sparse accessors are not supported")
        nc = N_COMPONENTS[a["type"]]
        count = _int(self, f"{w}.count", a.get("count"), 1)
        dt = np.dtype(COMPONENT[ctype])
        elem = dt.itemsize * nc
        if "bufferView" not in a:  # spec: an accessor without a view reads as zeros
            # no data to measure the claim against: a mesh's worth of elements at most
            if count > 3 * MAX_TRIANGLES:
                raise self.fail(f"{w}.count", f"{count} elements without a bufferView would "
                                f"need {count * nc * 8 / 2**30:.1f} GiB (the limit is "
                                f"{3 * MAX_TRIANGLES} elements)")
            out = np.zeros((count, nc), dtype=np.float64)
        else:
            vi = a["bufferView"]
            v = self.item("bufferViews", vi)
            vw = f"bufferViews[{vi}]"
            buf = self.buffers[self._index(self._list("buffers"), v.get("buffer"), f"{vw}.buffer")]
            voff = _int(self, f"{vw}.byteOffset", v.get("byteOffset", 0), 0)
            vlen = _int(self, f"{vw}.byteLength", v.get("byteLength"), 1)
            stride = _int(self, f"{vw}.byteStride", v.get("byteStride", elem), elem)
            aoff = _int(self, f"{w}.byteOffset", a.get("byteOffset", 0), 0)
            if voff + vlen > len(buf):
                raise self.fail(vw, f"runs past the end of its buffer ({voff + vlen} > "
                                f"{len(buf)} bytes)")
            need = aoff + stride * (count - 1) + elem
            if need > vlen:
                raise self.fail(w, f"{count} elements need {need} bytes, its buffer view has "
                                f"{vlen} (truncated or corrupt)")
            out = np.ndarray((count, nc), dtype=dt, buffer=buf, offset=voff + aoff,
                             strides=(stride, dt.itemsize)).copy()
        if dt.kind == "f":
            out = out.astype(np.float64)
        elif a.get("normalized", False):
            out = np.maximum(out.astype(np.float64) / NORM_DIV[ctype], -1.0)
        else:
            out = out.astype(np.int64)
        return out

    def _index(self, lst: list, i, field: str) -> int:
        if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < len(lst):
            raise self.fail(field, f"index {i!r} out of range 0..{len(lst) - 1}")
        return i

    def texture_wrap(self, ti, what: str) -> str:
        """Our wrap mode for texture ``ti``'s sampler: clamp when both axes clamp
        (CLAMP_TO_EDGE, 33071), else repeat; mirrored repeat (33648) is read as repeat,
        with a warning."""
        tex = self.item("textures", ti)
        if "sampler" not in tex:
            return "repeat"
        smp = self.item("samplers", tex["sampler"])
        modes = (smp.get("wrapS", 10497), smp.get("wrapT", 10497))
        if 33648 in modes:
            warn(f"{self.where}: {what}: mirrored-repeat texture wrap is read as repeat")
        return "clamp" if modes == (33071, 33071) else "repeat"

    def image_file(self, ti) -> Path | None:
        """The file of texture ``ti``'s image; embedded images are written once to a cache
        folder named by their hash (the material table refers to textures by path)."""
        tex = self.item("textures", ti)
        if "source" not in tex:
            return None
        img = self.item("images", tex["source"])
        if "uri" in img and not str(img["uri"]).startswith("data:"):
            p = self.path.parent / unquote(str(img["uri"]))
            return p if p.is_file() else None
        if "uri" in img:
            data = self._uri_bytes(str(img["uri"]), f"images[{tex['source']}].uri")
        elif "bufferView" in img:
            v = self.item("bufferViews", img["bufferView"])
            buf = self.buffers[self._index(self._list("buffers"), v.get("buffer"),
                                           f"bufferViews[{img['bufferView']}].buffer")]
            off, n = int(v.get("byteOffset", 0)), int(v.get("byteLength", 0))
            if off + n > len(buf):
                raise self.fail(f"bufferViews[{img['bufferView']}]", "runs past its buffer")
            data = buf[off:off + n]
        else:
            return None
        ext = ".jpg" if data[:3] == b"\xff\xd8\xff" else ".png"
        folder = Path(tempfile.gettempdir()) / "scanray-textures"
        folder.mkdir(exist_ok=True)
        p = folder / (hashlib.sha1(data).hexdigest() + ext)
        if not p.exists():
            tmp = p.with_suffix(f".{id(data)}.tmp")
            tmp.write_bytes(data)
            tmp.replace(p)
        return p


def _int(r: _Reader, field: str, v, lo: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < lo:
        raise r.fail(field, f"expected an integer >= {lo}, got {v!r}")
    return v


def _floats(r: _Reader, field: str, v, n: int, default) -> np.ndarray:
    if v is None:
        return np.asarray(default, dtype=np.float64)
    try:
        a = np.asarray(v, dtype=np.float64)
    except (TypeError, ValueError):
        a = np.zeros(0)
    if a.shape != (n,) or not np.isfinite(a).all():
        raise r.fail(field, f"expected {n} finite numbers, got {v!r}")
    return a


def node_matrix(r: _Reader, i: int, node: dict) -> np.ndarray:
    """parent_from_node: ``matrix`` (column-major) or T * R * S (spec 3.5.3)."""
    w = f"nodes[{i}]"
    if "matrix" in node:
        return _floats(r, f"{w}.matrix", node["matrix"], 16, None).reshape(4, 4).T
    t = _floats(r, f"{w}.translation", node.get("translation"), 3, [0, 0, 0])
    x, y, z, qw = _floats(r, f"{w}.rotation", node.get("rotation"), 4, [0, 0, 0, 1])
    s = _floats(r, f"{w}.scale", node.get("scale"), 3, [1, 1, 1])
    qn = math.sqrt(x * x + y * y + z * z + qw * qw) or 1.0
    x, y, z, qw = x / qn, y / qn, z / qn, qw / qn
    rot = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * qw), 2 * (x * z + y * qw)],
        [2 * (x * y + z * qw), 1 - 2 * (x * x + z * z), 2 * (y * z - x * qw)],
        [2 * (x * z - y * qw), 2 * (y * z + x * qw), 1 - 2 * (x * x + y * y)],
    ])
    out = np.eye(4)
    out[:3, :3] = rot * s
    out[:3, 3] = t
    return out


def _triangles(r: _Reader, mode: int, idx: np.ndarray, w: str) -> np.ndarray | None:
    """Index list of a primitive to (n, 3) triangles; None for points and lines."""
    if mode == 4:
        if len(idx) % 3:
            raise r.fail(f"{w}.indices", f"{len(idx)} indices is not a multiple of 3")
        return idx.reshape(-1, 3)
    if mode == 5:  # strip: every other triangle reversed to keep the winding
        k = np.arange(max(len(idx) - 2, 0))
        t = np.stack([idx[k], idx[k + 1], idx[k + 2]], axis=1)
        t[1::2] = t[1::2][:, [1, 0, 2]]
        return t
    if mode == 6:  # fan
        k = np.arange(1, max(len(idx) - 1, 1))
        return np.stack([np.full(len(k), idx[0]), idx[k], idx[k + 1]], axis=1)
    return None


def material_from_pbr(r: _Reader, i: int, mat: dict) -> m.Material:
    """The metallic-roughness rule of docs/meshes.md: smooth metals mirror, rough ones are
    diffuse; the highlight sharpens as roughness falls (n = 2 / alpha^2 - 2, alpha =
    roughness^2, the Blinn-Phong exponent that matches a Beckmann lobe, Walter et al. 2007)."""
    w = f"materials[{i}]"
    pbr = mat.get("pbrMetallicRoughness", {}) or {}
    base = _floats(r, f"{w}.pbrMetallicRoughness.baseColorFactor",
                   pbr.get("baseColorFactor"), 4, [1, 1, 1, 1])
    metal = float(np.clip(pbr.get("metallicFactor", 1.0), 0.0, 1.0))
    rough = float(np.clip(pbr.get("roughnessFactor", 1.0), 0.0, 1.0))
    ext = mat.get("extensions", {}) or {}
    trans = float(np.clip((ext.get("KHR_materials_transmission") or {}).get(
        "transmissionFactor", 0.0), 0.0, 1.0))
    ior = float((ext.get("KHR_materials_ior") or {}).get("ior", DEFAULT_IOR))
    mt = m.Material(color=tuple(float(c) for c in np.clip(base[:3], 0.0, None)))
    mt.kr = metal * (1.0 - rough)
    mt.kt = trans * (1.0 - metal)
    if mat.get("alphaMode") == "BLEND" and base[3] < 1.0 and mt.kt == 0.0:
        mt.kt, ior = float(1.0 - base[3]), 1.0  # see-through, not refracting
    mt.ior = ior if 0.0 < ior <= 10.0 else DEFAULT_IOR
    mt.kd = KD_SCALE * (1.0 - mt.kr) * (1.0 - mt.kt)
    mt.ks = (1.0 - rough) * (KS_DIELECTRIC + (1.0 - KS_DIELECTRIC) * metal)
    alpha2 = max(rough, 1e-3) ** 4
    mt.shininess = float(np.clip(2.0 / alpha2 - 2.0, *SHININESS_RANGE))
    mt.two_sided = bool(mat.get("doubleSided", False))
    bct = pbr.get("baseColorTexture")
    if isinstance(bct, dict) and "index" in bct:
        name = mat.get("name", f"material {i}")
        if bct.get("texCoord", 0) != 0:
            warn(f"{r.where}: {w} ({name}): baseColorTexture uses TEXCOORD_"
                 f"{bct['texCoord']}; only TEXCOORD_0 is read, the texture is ignored")
        else:
            p = r.image_file(bct["index"])
            if p is None:
                warn(f"{r.where}: {w} ({name}): base colour texture image not found; "
                     "using baseColorFactor alone")
            else:
                mt.pattern, mt.texture = "texture", str(p.resolve())
                mt.wrap = r.texture_wrap(bct["index"], f"{w} ({name})")
    return mt


def load_gltf(path: Path, where: str) -> MeshFile:
    """Meshes (one per primitive per node instance, in world space), materials, the cameras
    and the punctual lights of the default scene."""
    try:
        return _load(path, where)
    except SceneError:
        raise
    except (TypeError, KeyError, ValueError, AttributeError, IndexError, RecursionError) as e:
        # a field of the wrong JSON type somewhere we did not check one by one
        raise SceneError(f"malformed glTF: {type(e).__name__}: {e}", where) from None


def _load(path: Path, where: str) -> MeshFile:
    r = _Reader(path, where)
    doc = r.doc
    # the root nodes: the default scene's, or every node that is nobody's child
    scenes = r._list("scenes")
    if scenes:
        si = doc.get("scene", 0)
        roots = r.item("scenes", si).get("nodes", [])
    else:  # no scene: every node that is nobody's child is a root
        kids = {c for n in r._list("nodes") if isinstance(n, dict) for c in n.get("children", [])}
        roots = [i for i in range(len(r._list("nodes"))) if i not in kids]
    materials: dict[str, m.Material] = {}
    mat_names: dict[int, str] = {}
    meshes: list[m.Mesh] = []
    cameras: list[m.Camera] = []
    lights: list[m.Light] = []
    light_defs = ((doc.get("extensions", {}) or {}).get("KHR_lights_punctual", {}) or {}).get(
        "lights", [])

    def material_name(mi) -> str:
        if mi not in mat_names:
            mat = r.item("materials", mi)
            name = str(mat.get("name") or f"material{mi}")
            if name in materials:
                name = f"{name}#{mi}"
            materials[name] = material_from_pbr(r, mi, mat)
            mat_names[mi] = name
        return mat_names[mi]

    def visit(ni, parent: np.ndarray, depth: int) -> None:
        if depth > MAX_NODE_DEPTH:
            raise r.fail("nodes", f"hierarchy deeper than {MAX_NODE_DEPTH} (a cycle?)")
        node = r.item("nodes", ni)
        world = parent @ node_matrix(r, ni, node)
        if "mesh" in node:
            add_mesh(node["mesh"], world, str(node.get("name") or f"node{ni}"))
        if "camera" in node:
            cam = _camera(r, where, node["camera"], world)
            if cam is not None:
                cameras.append(cam)
        lref = ((node.get("extensions", {}) or {}).get("KHR_lights_punctual") or {})
        if "light" in lref:
            li = lref["light"]
            if isinstance(li, int) and 0 <= li < len(light_defs):
                lt = _light(r, where, li, light_defs[li], world)
                if lt is not None:
                    lights.append(lt)
            else:
                raise r.fail(f"nodes[{ni}].extensions.KHR_lights_punctual.light",
                             f"index {li!r} out of range")
        for c in node.get("children", []):
            visit(c, world, depth + 1)

    def add_mesh(mi, world: np.ndarray, node_name: str) -> None:
        mesh = r.item("meshes", mi)
        prims = mesh.get("primitives")
        if not isinstance(prims, list) or not prims:
            raise r.fail(f"meshes[{mi}].primitives", "expected a non-empty list")
        normal_m = np.linalg.inv(world[:3, :3]).T
        flip = np.linalg.det(world[:3, :3]) < 0  # mirrored: winding reverses (spec 3.7.4)
        for pi, prim in enumerate(prims):
            w = f"meshes[{mi}].primitives[{pi}]"
            attrs = prim.get("attributes", {}) if isinstance(prim, dict) else {}
            if "POSITION" not in attrs:
                raise r.fail(f"{w}.attributes.POSITION", "missing")
            pos = r.accessor(attrs["POSITION"])
            if pos.shape[1] != 3:
                raise r.fail(f"{w}.attributes.POSITION", "expected VEC3")
            idx = r.accessor(prim["indices"]).ravel() if "indices" in prim else \
                np.arange(len(pos), dtype=np.int64)
            tris = _triangles(r, prim.get("mode", 4), idx, w)
            if tris is None:
                warn(f"{where}: {w}: mode {prim.get('mode')} (points or lines) skipped")
                continue
            if flip:
                tris = tris[:, [0, 2, 1]]
            nrm = r.accessor(attrs["NORMAL"]) if "NORMAL" in attrs else None
            uv = r.accessor(attrs["TEXCOORD_0"]) if "TEXCOORD_0" in attrs else None
            if uv is not None:
                uv = np.column_stack([uv[:, 0], 1.0 - uv[:, 1]])  # glTF v runs downwards
            v = pos @ world[:3, :3].T + world[:3, 3]
            if nrm is not None and nrm.shape == pos.shape:
                nrm = nrm @ normal_m.T
                ln = np.linalg.norm(nrm, axis=1, keepdims=True)
                nrm = np.divide(nrm, ln, out=np.zeros_like(nrm), where=ln > 0)
            mat = material_name(prim["material"]) if "material" in prim else "default"
            name = f"{node_name}:{mesh.get('name') or f'mesh{mi}'}"
            name += f"[{pi}]" if len(prims) > 1 else ""
            meshes.append(checked_mesh(name, v, tris, nrm, uv, where=f"{where}: {w}",
                                       material=mat))

    # walk the node hierarchy, accumulating each node's world matrix
    for root in roots:
        visit(root, np.eye(4), 0)
    if not meshes:
        raise SceneError("no triangles (no mesh in the default scene)", where)
    mf = MeshFile(path=path, meshes=meshes, materials=materials, cameras=cameras,
                  lights=lights)
    _aim_cameras(cameras, mf.bounds().mean(axis=0))
    used = {x.material for x in meshes}
    mf.materials = {k: v for k, v in materials.items() if k in used}
    return mf


def _camera(r: _Reader, where: str, ci, world: np.ndarray) -> m.Camera | None:
    """The perspective camera ``cameras[ci]`` placed by ``world`` (None, with a warning,
    for another type)."""
    c = r.item("cameras", ci)
    if c.get("type") != "perspective" or not isinstance(c.get("perspective"), dict):
        warn(f"{where}: cameras[{ci}]: only perspective cameras are read; "
             f"{c.get('type')!r} skipped")
        return None
    p = c["perspective"]
    yfov = p.get("yfov")
    if isinstance(yfov, bool) or not isinstance(yfov, (int, float)) or \
            not 0.0 < yfov < math.pi:
        raise r.fail(f"cameras[{ci}].perspective.yfov", f"expected radians in (0, pi), "
                     f"got {yfov!r}")
    aspect = p.get("aspectRatio", 4.0 / 3.0)
    if isinstance(aspect, bool) or not isinstance(aspect, (int, float)) or \
            not 0.01 < aspect < 100.0:
        raise r.fail(f"cameras[{ci}].perspective.aspectRatio", f"got {aspect!r}")
    eye = world[:3, 3]
    fwd = -world[:3, 2] / (np.linalg.norm(world[:3, 2]) or 1.0)  # a camera looks down -z
    up = world[:3, 1] / (np.linalg.norm(world[:3, 1]) or 1.0)
    return m.Camera(position=_t(eye), look_at=_t(eye + fwd), up=_t(up),
                    fov=min(math.degrees(yfov), 179.0),
                    width=max(1, round(CAMERA_HEIGHT * aspect)), height=CAMERA_HEIGHT)

def _light(r: _Reader, where: str, li: int, d, world: np.ndarray) -> m.Light | None:
    """The KHR_lights_punctual light ``d`` (number li) placed by ``world``."""
    w = f"extensions.KHR_lights_punctual.lights[{li}]"
    if not isinstance(d, dict):
        raise r.fail(w, "expected an object")
    color = _floats(r, f"{w}.color", d.get("color"), 3, [1, 1, 1])
    inten = d.get("intensity", 1.0)
    if isinstance(inten, bool) or not isinstance(inten, (int, float)) or \
            not math.isfinite(inten) or inten < 0:
        raise r.fail(f"{w}.intensity", f"expected a number >= 0, got {inten!r}")
    col = _t(np.clip(color, 0.0, None) * inten)
    kind = d.get("type")
    if kind == "directional":
        dirn = -world[:3, 2]
        return m.Light(kind="directional", direction=_t(dirn / np.linalg.norm(dirn)),
                       color=col)
    if kind in ("point", "spot"):
        if kind == "spot":
            warn(f"{where}: {w}: spot light read as a point light (no cone)")
        return m.Light(kind="point", position=_t(world[:3, 3]), color=col,
                       falloff="inverse_square")
    raise r.fail(f"{w}.type", f"expected point, spot or directional, got {kind!r}")


def _aim_cameras(cameras: list[m.Camera], centre: np.ndarray) -> None:
    """Point each camera at the model: its look_at (one unit ahead) moves to the depth of
    the bounds' centre, so that tools orbiting the look-at point start from the model."""
    for cam in cameras:
        eye, fwd = np.array(cam.position), np.subtract(cam.look_at, cam.position)
        depth = float((centre - eye) @ fwd)
        if depth > 0:
            cam.look_at = _t(eye + fwd * depth)


def _t(a) -> tuple[float, float, float]:
    return (float(a[0]), float(a[1]), float(a[2]))
