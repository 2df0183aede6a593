"""OBJ + MTL: the Whitted material mapping table of docs/meshes.md, textures, bad input."""

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from scanray.errors import SceneError
from scanray.scene.meshfiles import MeshWarning, load_mesh_file
from scanray.scene.meshfiles.obj_mtl import GLASS_IOR, GLASS_KT, material_from_mtl, parse_mtl

DATA = Path(__file__).parent / "data"

QUAD = """v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 1
"""


def write(tmp: Path, name: str, text: str) -> Path:
    p = tmp / name
    p.write_text(text)
    return p


def mat(tmp_path, mtl: str, name: str = "m"):
    p = write(tmp_path, "x.mtl", mtl)
    rec = parse_mtl(p, "x.mtl")[name]
    return material_from_mtl(rec, tmp_path, "x.mtl", name)


# ------------------------------------------------------------------ material mapping


def test_illum_2_diffuse_and_highlight(tmp_path):
    mt = mat(tmp_path, "newmtl m\nKa 0.2 0.2 0.2\nKd 0.5 0.25 0.125\nKs 0.4 0.4 0.4\n"
                       "Ns 80\nillum 2\n")
    assert mt.color == (0.5, 0.25, 0.125)
    assert (mt.ka, mt.kd, mt.ks, mt.shininess) == pytest.approx((0.2, 1.0, 0.4, 80.0))
    assert mt.kr == 0.0 and mt.kt == 0.0 and mt.pattern == "solid"


def test_illum_0_is_constant_colour_and_1_has_no_highlight(tmp_path):
    mt = mat(tmp_path, "newmtl m\nKd 1 0 0\nKs 1 1 1\nillum 0\n")
    assert (mt.ka, mt.kd, mt.ks) == (1.0, 0.0, 0.0)
    mt = mat(tmp_path, "newmtl m\nKd 1 0 0\nKs 1 1 1\nillum 1\n")
    assert mt.ks == 0.0 and mt.kd == 1.0


def test_illum_3_reflects_with_ks(tmp_path):
    mt = mat(tmp_path, "newmtl m\nKd 0.1 0.1 0.1\nKs 0.9 0.6 0.3\nillum 3\n")
    assert mt.kr == pytest.approx(0.6) and mt.ks == pytest.approx(0.6) and mt.kt == 0.0


@pytest.mark.parametrize("illum", [4, 6, 7])
def test_refracting_illum_uses_ni_and_tf(tmp_path, illum):
    mt = mat(tmp_path, f"newmtl m\nKd 0 0 0\nKs 0.5 0.5 0.5\nTf 0.8 0.8 0.8\nNi 1.33\n"
                       f"illum {illum}\n")
    assert mt.kt == pytest.approx(0.8) and mt.ior == pytest.approx(1.33)
    assert mt.kr == pytest.approx(0.5)
    assert mt.kd == pytest.approx(0.2)  # diffuse gives way to transmission


def test_refracting_illum_defaults(tmp_path):
    """No Tf: transmission from d; no d either: mostly clear; Ni missing or 0: glass."""
    mt = mat(tmp_path, "newmtl m\nd 0.25\nNi 1.7\nillum 4\n")
    assert mt.kt == pytest.approx(0.75) and mt.ior == pytest.approx(1.7)
    with pytest.warns(MeshWarning, match="Ni"):
        mt = mat(tmp_path, "newmtl m\nNi 0\nillum 7\n")
    assert mt.kt == GLASS_KT and mt.ior == GLASS_IOR


def test_dissolve_without_refraction(tmp_path):
    """d < 1 (or Tr > 0) with a non-refracting illum: see-through without bending."""
    mt = mat(tmp_path, "newmtl m\nd 0.4\nNi 1.5\nillum 2\n")
    assert mt.kt == pytest.approx(0.6) and mt.ior == 1.0
    mt = mat(tmp_path, "newmtl m\nTr 0.3\nillum 2\n")
    assert mt.kt == pytest.approx(0.3)


def test_ka_of_ones_means_unset_and_ns_is_clamped(tmp_path):
    mt = mat(tmp_path, "newmtl m\nKa 1 1 1\nNs 0\n")
    assert mt.ka == 0.1 and mt.shininess == 1.0
    mt = mat(tmp_path, "newmtl m\nNs 5000\nKd 0.5\n")
    assert mt.shininess == 1000.0 and mt.color == (0.5, 0.5, 0.5)


def test_map_kd_with_options_and_backslashes(tmp_path):
    (tmp_path / "tex").mkdir()
    Image.new("RGB", (2, 2)).save(tmp_path / "tex" / "wood grain.png")
    mt = mat(tmp_path, "newmtl m\nKd 0.5 0.5 0.5\nmap_Kd -o 0.5 0.5 0 -bm 1 tex\\wood grain.png\n")
    assert mt.pattern == "texture" and Path(mt.texture).name == "wood grain.png"
    assert mt.color == (0.5, 0.5, 0.5)  # the colour multiplies the texture


def test_missing_texture_warns_and_keeps_colour(tmp_path):
    with pytest.warns(MeshWarning, match="nothere.png.*not found"):
        mt = mat(tmp_path, "newmtl m\nKd 0.2 0.4 0.6\nmap_Kd nothere.png\n")
    assert mt.pattern == "solid" and mt.color == (0.2, 0.4, 0.6)


def test_bad_mtl_value_names_file_and_line(tmp_path):
    p = write(tmp_path, "x.mtl", "newmtl m\nKd 1 zero 0\n")
    with pytest.raises(SceneError, match=r"x.mtl: line 2: Kd expects 3 numbers"):
        parse_mtl(p, "x.mtl")


# ------------------------------------------------------------------ files


def test_shipped_quad_two_materials(tmp_path):
    """tests/scene/data/quad.obj: two triangles, two materials, uvs and normals from the file."""
    mf = load_mesh_file(DATA / "quad.obj")
    by_mat = {x.material: x for x in mf.meshes}
    assert set(by_mat) == {"red", "checker"} and set(mf.materials) == {"red", "checker"}
    assert mf.materials["red"].kt == 0.0 and mf.materials["red"].kr == pytest.approx(0.5)
    tex = by_mat["checker"]
    assert mf.materials["checker"].pattern == "texture"
    assert tex.uvs is not None and tex.normals is not None
    # OBJ uv convention kept: vertex (1, 1, 0) has uv (1, 1)
    k = int(np.flatnonzero((tex.vertices == [1, 1, 0]).all(axis=1))[0])
    assert tex.uvs[k].tolist() == [1.0, 1.0]
    assert np.allclose(tex.normals, [0, 0, 1])
    assert by_mat["red"].uvs is None  # untextured parts carry no uvs
    assert mf.n_triangles == 2


def test_missing_mtl_warns_and_uses_default(tmp_path):
    p = write(tmp_path, "a.obj", "mtllib gone.mtl\n" + QUAD + "usemtl x\nf 1 2 3\n")
    with pytest.warns(MeshWarning, match=r"a.obj.*'gone.mtl' not found"):
        mf = load_mesh_file(p)
    assert [x.material for x in mf.meshes] == ["default"] and mf.materials == {}


def test_undefined_usemtl_warns(tmp_path):
    write(tmp_path, "a.mtl", "newmtl y\nKd 1 0 0\n")
    p = write(tmp_path, "a.obj", "mtllib a.mtl\n" + QUAD + "usemtl x\nf 1 2 3\nusemtl y\n"
                                 "f 1 3 4\n")
    with pytest.warns(MeshWarning, match="'x' is not defined in a.mtl"):
        mf = load_mesh_file(p)
    assert sorted(x.material for x in mf.meshes) == ["default", "y"]


def test_negative_indices_and_polygons(tmp_path):
    p = write(tmp_path, "a.obj", QUAD + "f -4 -3 -2 -1\n")
    (mesh,) = load_mesh_file(p).meshes
    assert len(mesh.faces) == 2 and mesh.normals is None


@pytest.mark.parametrize("body,match", [
    (QUAD + "f 1 2 9\n", r"line 10: vertex index 9 out of range \(4 defined"),
    (QUAD + "f 0 1 2\n", "vertex index 0 out of range"),
    (QUAD + "f 1/7 2/1 3/1\n", "texture coordinate index 7"),
    (QUAD + "f 1//3 2//1 3//1\n", "normal index 3"),
    (QUAD + "f 1 2 x\n", "bad face index 'x'"),
    (QUAD + "f 1 2\n", "a face needs at least 3 vertices"),
    ("v 0 0 0\nv 1 0\nf 1 2 1\n", "line 2: a vertex needs 3 coordinates"),
    ("v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "vertex 0 has a NaN"),
    ("v 0 0 0\nv 1 0 0\n", "no faces"),
    ("", "no faces"),
])
def test_malformed_obj(tmp_path, body, match):
    p = write(tmp_path, "bad.obj", body)
    with pytest.raises(SceneError, match=match) as e:
        load_mesh_file(p)
    assert "bad.obj" in str(e.value)


def test_binary_junk_named_obj(tmp_path):
    p = tmp_path / "junk.obj"
    p.write_bytes(bytes(range(256)) * 8)
    with pytest.raises(SceneError, match="junk.obj"):
        load_mesh_file(p)


def test_truncated_real_obj(tmp_path):
    """The bunny cut mid-file: either a clear error or a valid smaller mesh, never garbage."""
    src = Path(__file__).parents[2] / "examples" / "models" / "stanford-bunny.obj"
    if not src.exists():
        pytest.skip("examples/models not present")
    data = src.read_bytes()
    p = tmp_path / "cut.obj"
    p.write_bytes(data[: len(data) * 3 // 4 - 7])
    try:
        mf = load_mesh_file(p)
    except SceneError as e:
        assert "cut.obj" in str(e)
    else:
        (mesh,) = mf.meshes
        assert mesh.faces.max() < len(mesh.vertices) and np.isfinite(mesh.vertices).all()
