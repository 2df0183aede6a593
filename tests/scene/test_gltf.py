"""glTF 2.0 / GLB: node transforms, primitives, cameras, lights, the metallic-roughness rule,
uv flip, and malformed files. Documents are built here, small and exact."""

import base64
import json
import math
import struct
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from scanray.errors import SceneError
from scanray.scene.meshfiles import MeshWarning, load_mesh_file
from scanray.scene.meshfiles.framing import scene_for_mesh_file
from scanray.scene.meshfiles.gltf import SHININESS_RANGE, material_from_pbr
from scanray.scene.pack import pack

EXAMPLE = Path(__file__).parents[2] / "examples" / "textured" / "checker_cube.gltf"
TRI_POS = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)


class Doc:
    """A minimal glTF document with one binary buffer, built accessor by accessor."""

    def __init__(self):
        self.blob = b""
        self.d = {"asset": {"version": "2.0"}, "buffers": [], "bufferViews": [],
                  "accessors": [], "meshes": [], "nodes": [], "scenes": [{"nodes": []}]}

    def acc(self, arr: np.ndarray, kind: str) -> int:
        ctype = {np.float32: 5126, np.uint16: 5123, np.uint32: 5125, np.uint8: 5121}[
            arr.dtype.type]
        self.d["bufferViews"].append({"buffer": 0, "byteOffset": len(self.blob),
                                      "byteLength": arr.nbytes})
        self.blob += arr.tobytes() + b"\0" * (-arr.nbytes % 4)
        self.d["accessors"].append({"bufferView": len(self.d["bufferViews"]) - 1,
                                    "componentType": ctype, "count": len(arr), "type": kind})
        return len(self.d["accessors"]) - 1

    def mesh(self, prims: list[dict]) -> int:
        self.d["meshes"].append({"primitives": prims})
        return len(self.d["meshes"]) - 1

    def tri(self, pos=TRI_POS, **attrs) -> dict:
        a = {"POSITION": self.acc(np.asarray(pos, np.float32), "VEC3")}
        for k, v in attrs.items():
            a[k] = self.acc(np.asarray(v, np.float32), "VEC3" if k == "NORMAL" else "VEC2")
        return {"attributes": a}

    def node(self, root=True, **fields) -> int:
        self.d["nodes"].append(fields)
        i = len(self.d["nodes"]) - 1
        if root:
            self.d["scenes"][0]["nodes"].append(i)
        return i

    def finish(self) -> dict:
        self.d["buffers"] = [{"byteLength": len(self.blob)}]
        return self.d

    def write_gltf(self, path: Path) -> Path:
        d = self.finish()
        d["buffers"][0]["uri"] = "data:application/octet-stream;base64," + \
            base64.b64encode(self.blob).decode()
        path.write_text(json.dumps(d))
        return path

    def write_glb(self, path: Path) -> Path:
        js = json.dumps(self.finish()).encode()
        js += b" " * (-len(js) % 4)
        binc = self.blob + b"\0" * (-len(self.blob) % 4)
        body = struct.pack("<II", len(js), 0x4E4F534A) + js + \
            struct.pack("<II", len(binc), 0x004E4942) + binc
        path.write_bytes(b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body)
        return path


def one_triangle(**node) -> Doc:
    doc = Doc()
    mi = doc.mesh([doc.tri()])
    doc.node(mesh=mi, **node)
    return doc


# ------------------------------------------------------------------ geometry


@pytest.mark.parametrize("container", ["gltf", "glb"])
def test_one_triangle_both_containers(tmp_path, container):
    doc = one_triangle()
    p = getattr(doc, f"write_{container}")(tmp_path / f"t.{container}")
    (mesh,) = load_mesh_file(p).meshes
    assert np.array_equal(mesh.vertices, TRI_POS) and mesh.faces.tolist() == [[0, 1, 2]]
    assert mesh.normals is None and mesh.uvs is None and mesh.material == "default"


def test_node_hierarchy_trs_and_matrix(tmp_path):
    """parent: translate (10, 0, 0); child: rotate 90 deg about z, scale 2 -> world."""
    doc = Doc()
    mi = doc.mesh([doc.tri()])
    s = math.sqrt(0.5)
    child = doc.node(root=False, mesh=mi, rotation=[0, 0, s, s], scale=[2, 2, 2])
    doc.node(translation=[10, 0, 0], children=[child])
    # the same transform as one column-major matrix
    mat = np.array([[0, -2, 0, 10], [2, 0, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]], float)
    doc.node(mesh=mi, matrix=mat.T.ravel().tolist())
    a, b = load_mesh_file(doc.write_gltf(tmp_path / "t.gltf")).meshes
    expect = np.array([[10, 0, 0], [10, 2, 0], [8, 0, 0]])
    assert np.allclose(a.vertices, expect) and np.allclose(b.vertices, expect)


def test_mirroring_transform_flips_winding(tmp_path):
    doc = one_triangle(scale=[-1, 1, 1])
    (mesh,) = load_mesh_file(doc.write_gltf(tmp_path / "t.gltf")).meshes
    t = mesh.vertices[mesh.faces[0]]
    n = np.cross(t[1] - t[0], t[2] - t[0])
    assert n[2] > 0  # still facing +z, as the unmirrored triangle does


def test_primitives_materials_normals_uv_flip(tmp_path):
    doc = Doc()
    p0 = doc.tri(NORMAL=[[0, 0, 3]] * 3, TEXCOORD_0=[[0, 0], [1, 0], [0, 0.25]])
    p0["material"] = 0
    p1 = doc.tri(pos=TRI_POS + [0, 0, 1])
    p1["material"] = 1
    p1["indices"] = doc.acc(np.array([0, 2, 1], np.uint16), "SCALAR")
    doc.node(mesh=doc.mesh([p0, p1]), scale=[1, 1, 2])
    doc.d["materials"] = [{"name": "a"}, {"name": "b", "pbrMetallicRoughness": {
        "metallicFactor": 0.0}}]
    mf = load_mesh_file(doc.write_gltf(tmp_path / "t.gltf"))
    a, b = mf.meshes
    assert (a.material, b.material) == ("a", "b") and set(mf.materials) == {"a", "b"}
    assert np.allclose(a.normals, [0, 0, 1])  # normalised after the node's scale
    assert np.allclose(a.uvs, [[0, 1], [1, 1], [0, 0.75]])  # v' = 1 - v
    assert b.faces.tolist() == [[0, 2, 1]] and np.allclose(b.vertices[:, 2], 2)


def test_strip_and_fan_and_lines(tmp_path):
    doc = Doc()
    quad = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], np.float32)
    strip = doc.tri(pos=quad)
    strip["mode"] = 5
    fan = doc.tri(pos=quad[[0, 1, 3, 2]])
    fan["mode"] = 6
    line = doc.tri()
    line["mode"] = 1
    doc.node(mesh=doc.mesh([strip, fan, line]))
    with pytest.warns(MeshWarning, match="mode 1"):
        mf = load_mesh_file(doc.write_gltf(tmp_path / "t.gltf"))
    for mesh in mf.meshes:
        t = mesh.vertices[mesh.faces]
        n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        assert len(mesh.faces) == 2 and (n[:, 2] > 0).all()  # consistent winding


def test_matches_trimesh_on_the_example():
    """The reference reading: trimesh's glTF loader gives the same world triangles."""
    import trimesh

    mf = load_mesh_file(EXAMPLE)
    ours = np.concatenate([x.vertices[x.faces].reshape(-1, 9) for x in mf.meshes])
    s = trimesh.load(str(EXAMPLE), force="scene", process=False)
    theirs = np.concatenate([g.vertices[g.faces].reshape(-1, 9)
                             for g in s.dump(concatenate=False)])
    key = lambda a: a[np.lexsort(np.round(a, 6).T[::-1])]  # noqa: E731
    assert np.allclose(key(ours), key(theirs), atol=1e-6)


# ------------------------------------------------------------------ camera, lights, materials


def test_camera_and_lights(tmp_path):
    doc = one_triangle()
    doc.d["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.5, "aspectRatio": 2.0,
                                                                 "znear": 0.1}}]
    doc.node(camera=0, translation=[0, 0, 5])
    doc.d["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"type": "point", "color": [1, 0.5, 0], "intensity": 4},
        {"type": "directional"}, {"type": "spot", "spot": {}}]}}
    s = math.sqrt(0.5)
    doc.node(translation=[1, 2, 3], extensions={"KHR_lights_punctual": {"light": 0}})
    doc.node(rotation=[-s, 0, 0, s], extensions={"KHR_lights_punctual": {"light": 1}})
    doc.node(extensions={"KHR_lights_punctual": {"light": 2}})
    with pytest.warns(MeshWarning, match="spot light read as a point"):
        mf = load_mesh_file(doc.write_gltf(tmp_path / "t.gltf"))
    (cam,) = mf.cameras
    assert cam.fov == pytest.approx(math.degrees(0.5)) and cam.width == 2 * cam.height
    assert cam.position == (0, 0, 5) and np.allclose(cam.look_at, [0, 0, 0])
    pt, sun, spot = mf.lights
    assert pt.kind == "point" and pt.position == (1, 2, 3) and pt.color == (4, 2, 0)
    assert pt.falloff == "inverse_square"
    assert sun.kind == "directional" and np.allclose(sun.direction, [0, -1, 0])
    assert spot.kind == "point"
    with pytest.warns(MeshWarning):
        sc = scene_for_mesh_file(tmp_path / "t.gltf")
        assert sc.camera.fov == cam.fov
        assert len(sc.lights) == 3  # the file's lights; no key light added
        assert len(scene_for_mesh_file(tmp_path / "t.gltf", auto_light=True).lights) == 4


def pbr(**fields):
    return material_from_pbr(None, 0, {"pbrMetallicRoughness": fields})


def test_metallic_roughness_rule():
    metal = pbr(baseColorFactor=[1, 0.8, 0.2, 1], metallicFactor=1.0, roughnessFactor=0.0)
    assert metal.kr == 1.0 and metal.kd == 0.0 and metal.ks == 1.0
    assert metal.shininess == SHININESS_RANGE[1] and metal.color == (1, 0.8, 0.2)
    rough_metal = pbr(metallicFactor=1.0, roughnessFactor=1.0)
    assert rough_metal.kr == 0.0 and rough_metal.kd == pytest.approx(0.9)
    assert rough_metal.ks == 0.0 and rough_metal.shininess == SHININESS_RANGE[0]
    plastic = pbr(metallicFactor=0.0, roughnessFactor=0.5)
    assert plastic.kr == 0.0 and plastic.ks == pytest.approx(0.15)
    assert plastic.shininess == pytest.approx(2 / 0.5**4 - 2)
    default = material_from_pbr(None, 0, {})  # spec defaults: metallic 1, roughness 1
    assert default.kr == 0.0 and not default.two_sided
    glass = material_from_pbr(None, 0, {"pbrMetallicRoughness": {"metallicFactor": 0.0},
                                        "extensions": {
                                            "KHR_materials_transmission": {
                                                "transmissionFactor": 1.0},
                                            "KHR_materials_ior": {"ior": 1.33}},
                                        "doubleSided": True})
    assert glass.kt == 1.0 and glass.ior == 1.33 and glass.kd == 0.0 and glass.two_sided
    blend = material_from_pbr(None, 0, {"alphaMode": "BLEND", "pbrMetallicRoughness": {
        "baseColorFactor": [1, 1, 1, 0.25], "metallicFactor": 0.0}})
    assert blend.kt == 0.75 and blend.ior == 1.0


def test_example_textured_cube_loads_and_packs():
    mf = load_mesh_file(EXAMPLE)
    cube, plate = mf.meshes
    assert mf.materials[cube.material].pattern == "texture"
    assert cube.uvs is not None and cube.normals is not None
    assert len(mf.cameras) == 1 and [x.kind for x in mf.lights] == ["point", "directional"]
    pk = pack(scene_for_mesh_file(EXAMPLE))
    assert pk.n_prims == 14 and len(pk.arrays[18]) == 1  # one texture


def test_embedded_image_is_extracted(tmp_path):
    from PIL import Image

    img = tmp_path / "src.png"
    Image.new("RGB", (2, 2), (10, 20, 30)).save(img)
    doc = Doc()
    prim = doc.tri(TEXCOORD_0=[[0, 0], [1, 0], [0, 1]])
    prim["material"] = 0
    doc.node(mesh=doc.mesh([prim]))
    start = len(doc.blob)
    data = img.read_bytes()
    doc.blob += data + b"\0" * (-len(data) % 4)
    doc.d["bufferViews"].append({"buffer": 0, "byteOffset": start, "byteLength": len(data)})
    doc.d["images"] = [{"bufferView": len(doc.d["bufferViews"]) - 1, "mimeType": "image/png"}]
    doc.d["textures"] = [{"source": 0}]
    doc.d["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    mf = load_mesh_file(doc.write_glb(tmp_path / "t.glb"))
    tex = Path(next(iter(mf.materials.values())).texture)
    assert tex.read_bytes() == data


def test_missing_texture_image_warns(tmp_path):
    doc = one_triangle()
    doc.d["meshes"][0]["primitives"][0]["material"] = 0
    doc.d["images"] = [{"uri": "gone.png"}]
    doc.d["textures"] = [{"source": 0}]
    doc.d["materials"] = [{"name": "m", "pbrMetallicRoughness": {
        "baseColorTexture": {"index": 0}}}]
    with pytest.warns(MeshWarning, match=r"t.gltf.*texture image not found"):
        mf = load_mesh_file(doc.write_gltf(tmp_path / "t.gltf"))
    assert mf.materials["m"].pattern == "solid"


# ------------------------------------------------------------------ bad files


def broken(tmp_path, edit) -> Path:
    doc = one_triangle()
    d = doc.finish()
    d["buffers"][0]["uri"] = "data:application/octet-stream;base64," + \
        base64.b64encode(doc.blob).decode()
    edit(d)
    p = tmp_path / "bad.gltf"
    p.write_text(json.dumps(d))
    return p


@pytest.mark.parametrize("edit,match", [
    (lambda d: d["accessors"][0].update(count=10**9), "need .* bytes"),
    (lambda d: d["buffers"][0].update(byteLength=10**10), "claims 10000000000 bytes"),
    (lambda d: d["bufferViews"][0].update(byteOffset=10**6), "runs past the end"),
    (lambda d: d["meshes"][0]["primitives"][0]["attributes"].update(POSITION=7), "accessors"),
    (lambda d: d["meshes"][0]["primitives"][0]["attributes"].pop("POSITION"), "POSITION"),
    (lambda d: d["accessors"][0].update(componentType=9999), "componentType"),
    (lambda d: d["accessors"][0].update(type="VEC7"), "type"),
    (lambda d: d["asset"].update(version="1.0"), "glTF 2"),
    (lambda d: d.update(extensionsRequired=["KHR_draco_mesh_compression"]), "draco"),
    (lambda d: d["nodes"][0].update(children=[0]), "cycle"),
    (lambda d: d["nodes"][0].update(children=5), "malformed glTF"),
    (lambda d: d["nodes"][0].update(translation=[0, "x", 0]), "translation"),
    (lambda d: d["scenes"][0].update(nodes=[3]), "nodes"),
    (lambda d: d.update(meshes=[]), "meshes"),
    (lambda d: d["buffers"][0].update(uri="gone.bin"), "gone.bin.*not found"),
])
def test_malformed_gltf(tmp_path, edit, match):
    p = broken(tmp_path, edit)
    with pytest.raises(SceneError, match=match) as e:
        load_mesh_file(p)
    assert "bad.gltf" in str(e.value)


def test_out_of_range_and_nan(tmp_path):
    doc = Doc()
    prim = doc.tri(pos=[[0, 0, 0], [1, 0, 0], [0, np.nan, 0]])
    doc.node(mesh=doc.mesh([prim]))
    with pytest.raises(SceneError, match="NaN"):
        load_mesh_file(doc.write_gltf(tmp_path / "nan.gltf"))
    doc = Doc()
    prim = doc.tri()
    prim["indices"] = doc.acc(np.array([0, 1, 5], np.uint16), "SCALAR")
    doc.node(mesh=doc.mesh([prim]))
    with pytest.raises(SceneError, match="index 5 out of range"):
        load_mesh_file(doc.write_gltf(tmp_path / "oor.gltf"))


@pytest.mark.parametrize("cut", [0, 10, 30, -9, -1])
def test_truncated_glb(tmp_path, cut):
    p = one_triangle().write_glb(tmp_path / "t.glb")
    data = p.read_bytes()
    p.write_bytes(data[:cut] if cut >= 0 else data[:len(data) + cut])
    with pytest.raises(SceneError, match="t.glb"):
        load_mesh_file(p)


def test_glb_huge_length_claims_allocate_nothing(tmp_path):
    p = one_triangle().write_glb(tmp_path / "t.glb")
    data = bytearray(p.read_bytes())
    data[12:16] = struct.pack("<I", 2**31)  # JSON chunk length: 2 GB
    p.write_bytes(bytes(data))
    tracemalloc.start()
    with pytest.raises(SceneError, match="past the end"):
        load_mesh_file(p)
    assert tracemalloc.get_traced_memory()[1] < 10 * 2**20
    tracemalloc.stop()


def test_not_json(tmp_path):
    p = tmp_path / "bad.gltf"
    p.write_text('{"asset": {"version": "2.0"}, "meshes": [')
    with pytest.raises(SceneError, match="invalid glTF JSON"):
        load_mesh_file(p)
