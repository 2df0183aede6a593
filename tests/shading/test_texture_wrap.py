"""Texture wrap modes: repeat and clamp, from scene files, MTL (-clamp on) and glTF samplers."""

import numpy as np
import pytest
from PIL import Image

from scanray.scene import layout as L
from scanray.scene.load import scene_from_dict
from scanray.scene.pack import pack
from scanray.shading.pattern import sample_texture


@pytest.fixture
def texture(tmp_path):
    # 4x1: black, red, green, white (sRGB 0 and 255 decode exactly to 0 and 1)
    a = np.array([[[0, 0, 0], [255, 0, 0], [0, 255, 0], [255, 255, 255]]], np.uint8)
    p = tmp_path / "t.png"
    Image.fromarray(a).save(p)
    return p


def _packed(texture, wrap):
    mat = {"pattern": "texture", "texture": str(texture)}
    if wrap:
        mat["wrap"] = wrap
    return pack(scene_from_dict({"materials": {"t": mat}, "objects": [
        {"kind": "sphere", "material": "t"}]}))


def test_repeat_is_the_default_and_wraps(texture):
    S = _packed(texture, None).arrays
    assert S[L.S_TEX_INFO][0, 3] == 0
    # texel centres at u = (i + 0.5) / 4; u + 1 lands on the same texel
    for i in range(4):
        u = (i + 0.5) / 4
        assert sample_texture(S, 0, u, 0.5) == pytest.approx(sample_texture(S, 0, u + 1, 0.5))
    # between the last and the first texel, repeat blends white with black
    assert sample_texture(S, 0, 1.0, 0.5) == pytest.approx((0.5, 0.5, 0.5))


def test_clamp_holds_the_edge(texture):
    S = _packed(texture, "clamp").arrays
    assert S[L.S_TEX_INFO][0, 3] == 1
    assert sample_texture(S, 0, 1.0, 0.5) == pytest.approx((1.0, 1.0, 1.0))
    assert sample_texture(S, 0, 7.3, 0.5) == pytest.approx((1.0, 1.0, 1.0))
    assert sample_texture(S, 0, -2.0, 0.5) == pytest.approx((0.0, 0.0, 0.0))


def test_same_file_two_wraps_two_textures(texture):
    sc = scene_from_dict({"materials": {
        "a": {"pattern": "texture", "texture": str(texture)},
        "b": {"pattern": "texture", "texture": str(texture), "wrap": "clamp"}},
        "objects": [{"kind": "sphere", "material": "a"}]})
    assert list(pack(sc).arrays[L.S_TEX_INFO][:, 3]) == [0, 1]


def test_bad_wrap_is_an_error(texture):
    from scanray import SceneError

    with pytest.raises(SceneError, match=r"materials\.t\.wrap: expected one of repeat, clamp"):
        _packed(texture, "mirror")


def test_mtl_clamp_on(tmp_path, texture):
    from scanray.scene.meshfiles.obj_mtl import load_obj

    (tmp_path / "m.mtl").write_text(f"newmtl t\nKd 1 1 1\nmap_Kd -clamp on {texture.name}\n")
    (tmp_path / "m.obj").write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\n"
                                    "vt 0 1\nusemtl t\nf 1/1 2/2 3/3\n")
    mf = load_obj(tmp_path / "m.obj", "m.obj")
    assert [mt.wrap for mt in mf.materials.values()] == ["clamp"]
