"""Fuzzing the mesh readers: valid OBJ, PLY (ASCII and binary), STL (ASCII and binary),
glTF and GLB files of a small mesh, truncated, bit-flipped and with bytes spliced in. Each
ends as a tiny rendered image or one SceneError line, and a header that claims more data
than the file holds is refused before anything is allocated for it."""

from __future__ import annotations

import json
import struct
import tempfile
from pathlib import Path

import pytest
from fuzz import fuzz_settings, one_line, renders_or_refuses, warm_up
from hypothesis import given
from hypothesis import strategies as st

from scanray.errors import SceneError
from scanray.scene.meshfiles import scene_for_mesh_file
from scanray.scene.meshfiles.read import load_mesh_file


@pytest.fixture(scope="module", autouse=True)
def _kernels_loaded():
    warm_up()


def _base_files() -> dict[str, bytes]:
    """name -> bytes of one small mesh (an icosphere) in every format the readers take."""
    import trimesh

    tm = trimesh.creation.icosphere(subdivisions=1)
    out = {
        "ico.obj": trimesh.exchange.obj.export_obj(tm).encode(),
        "ico.ply": trimesh.exchange.ply.export_ply(tm, encoding="binary"),
        "ascii.ply": trimesh.exchange.ply.export_ply(tm, encoding="ascii"),
        "ico.stl": trimesh.exchange.stl.export_stl(tm),
        "ascii.stl": trimesh.exchange.stl.export_stl_ascii(tm).encode(),
        "ico.glb": trimesh.exchange.gltf.export_glb(tm),
    }
    gltf = trimesh.exchange.gltf.export_gltf(tm, embed_buffers=True)
    out["ico.gltf"] = gltf["model.gltf"]
    return out


BASE = _base_files()

mutation = st.tuples(
    st.sampled_from(sorted(BASE)),
    st.one_of(st.just(1.0), st.floats(0, 1)),  # keep this share of the file
    st.lists(st.tuples(st.floats(0, 1), st.integers(0, 7)), max_size=4),  # bit flips
    st.one_of(st.none(), st.tuples(st.floats(0, 1), st.binary(min_size=1, max_size=12))),
)


def _mutated(name: str, keep: float, flips, splice) -> bytes:
    b = bytearray(BASE[name][:max(0, round(len(BASE[name]) * keep))])
    for at, bit in flips:
        if b:
            b[min(len(b) - 1, int(at * len(b)))] ^= 1 << bit
    if splice is not None:
        at = int(splice[0] * len(b))
        b[at:at] = splice[1]
    return bytes(b)


@fuzz_settings(150)
@given(mutation)
def test_damaged_mesh_files_render_or_refuse(mut):
    name = mut[0]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / name
        path.write_bytes(_mutated(*mut))
        renders_or_refuses(lambda: scene_for_mesh_file(path))


@pytest.mark.parametrize("name", sorted(BASE))
def test_every_base_file_renders(name, tmp_path):
    path = tmp_path / name
    path.write_bytes(BASE[name])
    assert renders_or_refuses(lambda: scene_for_mesh_file(path)) == "image"


def _refused(path: Path, pattern: str) -> str:
    with pytest.raises(SceneError, match=pattern) as e:
        load_mesh_file(path)
    return one_line(e.value)


def test_headers_claiming_huge_sizes_are_refused_before_allocation(tmp_path):
    """Counts near the 64-bit range: each is refused from the header and the file size."""
    ply = tmp_path / "big.ply"
    ply.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 99999999999999\n"
                    b"property float x\nproperty float y\nproperty float z\nend_header\n"
                    + b"\0" * 36)
    _refused(ply, r"claims 99999999999999 vertex.*needs at least")
    stl = tmp_path / "big.stl"
    stl.write_bytes(b"\0" * 80 + struct.pack("<I", 2**32 - 1) + b"\0" * 50)
    _refused(stl, r"claims 4294967295 triangles")
    doc = json.loads(BASE["ico.gltf"])
    doc["accessors"][0]["count"] = 10**15
    gl = tmp_path / "big.gltf"
    gl.write_text(json.dumps(doc))
    _refused(gl, r"elements need")
    del doc["accessors"][0]["bufferView"]  # an accessor of zeros: nothing to check it by
    gl.write_text(json.dumps(doc))
    msg = _refused(gl, r"would need")
    assert "GiB" in msg


def test_a_spliced_obj_index_is_an_error_not_a_crash(tmp_path):
    p = tmp_path / "bad.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n")
    with pytest.raises(SceneError) as e:
        load_mesh_file(p)
    one_line(e.value)
