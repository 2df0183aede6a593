"""Mesh files in general: PLY/STL/OFF through trimesh, header claims, validation, framing,
and mesh files referenced from scene files."""

import struct
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scanray.errors import SceneError
from scanray.scene import model as m
from scanray.scene.load import load_scene, scene_from_dict
from scanray.scene.meshfiles import MeshWarning, checked_mesh, load_mesh, load_mesh_file
from scanray.scene.meshfiles import scene_for_mesh_file as reexported
from scanray.scene.meshfiles.framing import frame_bounds, nice_step, scene_for_mesh_file
from scanray.scene.pack import pack

DATA = Path(__file__).parent / "data"
PLY_HEAD = ("ply\nformat {fmt} 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\n"
            "property float z\nelement face {nf}\nproperty list uchar int vertex_indices\n"
            "end_header\n")


def ply_ascii(nv=3, nf=1, body="0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n") -> str:
    return PLY_HEAD.format(fmt="ascii", nv=nv, nf=nf) + body


def tetra_stl_binary() -> bytes:
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], np.float32)
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    out = b"\0" * 80 + struct.pack("<I", len(faces))
    for f in faces:
        out += np.zeros(3, np.float32).tobytes() + v[list(f)].tobytes() + b"\0\0"
    return out


def write(tmp: Path, name: str, data) -> Path:
    p = tmp / name
    p.write_bytes(data if isinstance(data, bytes) else data.encode())
    return p


# ------------------------------------------------------------------ good files


def test_ply_ascii_and_binary(tmp_path):
    (mesh,) = load_mesh_file(write(tmp_path, "t.ply", ply_ascii())).meshes
    assert mesh.vertices.shape == (3, 3) and mesh.faces.tolist() == [[0, 1, 2]]
    head = PLY_HEAD.format(fmt="binary_little_endian", nv=3, nf=1).encode()
    body = np.array([0, 0, 0, 1, 0, 0, 0, 1, 0], np.float32).tobytes() + b"\x03" + \
        np.arange(3, dtype=np.int32).tobytes()
    (mesh,) = load_mesh_file(write(tmp_path, "b.ply", head + body)).meshes
    assert np.allclose(mesh.vertices[1], [1, 0, 0])


def test_ply_normals_are_kept(tmp_path):
    head = PLY_HEAD.replace("property float z\n", "property float z\nproperty float nx\n"
                            "property float ny\nproperty float nz\n")
    body = "0 0 0 0 0 1\n1 0 0 0 0 2\n0 1 0 0 1 0\n3 0 1 2\n"
    p = write(tmp_path, "n.ply", head.format(fmt="ascii", nv=3, nf=1) + body)
    (mesh,) = load_mesh_file(p).meshes
    assert np.allclose(mesh.normals, [[0, 0, 1], [0, 0, 1], [0, 1, 0]])


def test_stl_binary_is_closed(tmp_path):
    (mesh,) = load_mesh_file(write(tmp_path, "t.stl", tetra_stl_binary())).meshes
    assert len(mesh.faces) == 4 and mesh.closed


def test_off(tmp_path):
    p = write(tmp_path, "t.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n")
    (mesh,) = load_mesh_file(p).meshes
    assert len(mesh.faces) == 2


def test_load_mesh_concatenates_parts():
    mesh = load_mesh(DATA / "quad.obj")
    assert mesh.vertices.shape == (6, 3) and len(mesh.faces) == 2
    assert mesh.material == "default" and mesh.normals is not None


# ------------------------------------------------------------------ bad files


@pytest.mark.parametrize("name,data,match", [
    ("oor.ply", ply_ascii(body="0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"), "face index 7 out of range"),
    ("nan.ply", ply_ascii(body="nan 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), "NaN"),
    ("trunc.ply", ply_ascii(body="0 0 0\n1 0 0\n"), "needs at least .* bytes"),
    ("empty.ply", ply_ascii(nv=0, nf=0, body=""), "no triangles"),
    ("nohead.ply", "ply\nformat ascii 1.0\nelement vertex 3\n", "end_header"),
    ("badcount.ply", "ply\nformat ascii 1.0\nelement vertex x\nend_header\n", "ELEMENT|element"),
    ("zero.ply", b"", "not a PLY file"),
    ("trunc.stl", tetra_stl_binary()[:-30], "claims 4 triangles"),
    ("zero.stl", b"", "too short"),
    ("junk.stl", b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0", "no triangles"),
    ("bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", "out of range|cannot read"),
    ("mesh.xyz", "1 2 3\n", "unknown mesh format"),
])
def test_bad_files_raise_scene_error_naming_file(tmp_path, name, data, match):
    p = write(tmp_path, name, data)
    with pytest.raises(SceneError, match=match) as e:
        load_mesh_file(p)
    assert name in str(e.value)


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian"])
def test_billion_vertex_claim_fails_fast_without_allocating(tmp_path, fmt):
    """A tiny PLY whose header claims 10^9 vertices: an error in milliseconds, no big
    allocation (trimesh alone silently returns a few vertices, or allocates)."""
    head = PLY_HEAD.format(fmt=fmt, nv=10**9, nf=1).encode()
    p = write(tmp_path, "huge.ply", head + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    tracemalloc.start()
    t0 = time.perf_counter()
    with pytest.raises(SceneError, match=r"huge.ply.*claims 1000000000 vertex"):
        load_mesh_file(p)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert time.perf_counter() - t0 < 1.0 and peak < 10 * 2**20


def test_stl_billion_triangle_claim(tmp_path):
    p = write(tmp_path, "huge.stl", b"\0" * 80 + struct.pack("<I", 10**9) + b"\0" * 50)
    with pytest.raises(SceneError, match="claims 1000000000 triangles"):
        load_mesh_file(p)


def test_missing_file():
    with pytest.raises(SceneError, match="no such mesh file"):
        load_mesh_file("/nonexistent/model.obj")


def test_checked_mesh_rules():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    f = np.array([[0, 1, 2]])
    with pytest.raises(SceneError, match="no triangles"):
        checked_mesh("x", v, np.zeros((0, 3), int), where="w")
    with pytest.raises(SceneError, match="out of range"):
        checked_mesh("x", v, [[0, 1, -1]], where="w")
    with pytest.raises(SceneError, match=r"\(n, 3\)"):
        checked_mesh("x", v[:, :2], f, where="w")
    with pytest.raises(SceneError, match="faces must be"):
        checked_mesh("x", v, [[0.0, 1.0, 2.0]], where="w")
    with pytest.warns(MeshWarning, match="normals are malformed"):
        mesh = checked_mesh("x", v, f, normals=[[0, 0, 1], [0, 0, 0], [0, 0, 1]], where="w")
    assert mesh.normals is None and mesh.smooth  # pack computes area-weighted normals
    with pytest.warns(MeshWarning, match="texture coordinates"):
        mesh = checked_mesh("x", v, f, uvs=[[0, 0], [np.nan, 0], [0, 1]], where="w")
    assert mesh.uvs is None
    mesh = checked_mesh("x", v, f, normals=[[0, 0, 2]] * 3, where="w")
    assert np.allclose(mesh.normals, [0, 0, 1])  # normalised


# ------------------------------------------------------------------ framing


def test_nice_step():
    assert [nice_step(x) for x in (0.37, 1.0, 4.9, 12.0, 3e-3)] == [0.2, 1.0, 2.0, 10.0, 2e-3]


def test_frame_bounds_fits_the_bounding_sphere():
    lo, hi = np.array([-1.0, 2.0, 3.0]), np.array([3.0, 4.0, 4.0])
    for w, h in ((640, 480), (200, 800)):
        cam = frame_bounds(lo, hi, fov=40.0, width=w, height=h)
        c, r = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
        assert np.allclose(cam.look_at, c)
        d = np.linalg.norm(np.subtract(cam.position, c))
        half = min(np.radians(20.0), np.arctan(np.tan(np.radians(20.0)) * w / h))
        assert np.degrees(np.arcsin(r / d)) < np.degrees(half)  # the sphere is inside the view
        assert np.degrees(np.arcsin(r / d)) > 0.9 * np.degrees(half)  # and fills it
        assert cam.position[2] > c[2]  # from the front (+z)


def test_scene_for_mesh_file_defaults_and_options():
    sc = scene_for_mesh_file(DATA / "quad.obj")
    assert len(sc.lights) == 1 and all(isinstance(o, m.Mesh) for o in sc.objects)
    assert {o.material for o in sc.objects} == {"quad/red", "quad/checker"}
    sc = scene_for_mesh_file(DATA / "quad.obj", floor=True, auto_light=False)
    assert sc.lights == [] and isinstance(sc.objects[-1], m.Plane)
    assert sc.objects[-1].point[1] < 0.0  # just below the lowest vertex (y = 0)
    assert reexported is not None and reexported(DATA / "quad.obj").objects
    pk = pack(scene_for_mesh_file(DATA / "quad.obj", floor=True))
    assert pk.n_prims == 3


def test_load_scene_on_a_mesh_file():
    sc = load_scene(str(DATA / "quad.obj"))
    assert sc.source.endswith("quad.obj") and len(sc.objects) == 2


# ------------------------------------------------------------------ scene files


def test_scene_file_mesh_object_brings_file_materials():
    d = {"materials": {"gold": {"color": [1.0, 0.8, 0.2]}},
         "objects": [{"kind": "mesh", "file": "quad.obj", "smooth": True,
                      "transform": {"translate": [0.0, 2.0, 0.0]}}]}
    sc = scene_from_dict(d, source="s.toml", base=DATA)
    assert [o.material for o in sc.objects] == ["quad/red", "quad/checker"]
    assert all(o.smooth and o.transform.translate == (0.0, 2.0, 0.0) for o in sc.objects)
    assert sc.materials["quad/red"].kr == pytest.approx(0.5) and "gold" in sc.materials
    assert pack(sc).bounds[0][1] == pytest.approx(2.0)


def test_scene_file_material_overrides_every_part():
    d = {"materials": {"gold": {"color": [1.0, 0.8, 0.2]}},
         "objects": [{"kind": "mesh", "file": "quad.obj", "material": "gold", "name": "q"}]}
    sc = scene_from_dict(d, source="s.toml", base=DATA)
    assert [o.material for o in sc.objects] == ["gold", "gold"]
    assert [o.name for o in sc.objects] == ["q[0]", "q[1]"]
    assert "quad/red" not in sc.materials


def test_scene_file_bad_mesh_reference_names_scene_and_field(tmp_path):
    write(tmp_path, "bad.obj", "v 0 0 0\nf 1 2 3\n")
    d = {"objects": [{"kind": "mesh", "file": "bad.obj"}]}
    with pytest.raises(SceneError, match=r"s.toml: objects\[0\].file .*bad.obj.*index 2"):
        scene_from_dict(d, source="s.toml", base=tmp_path)
    d = {"objects": [{"kind": "mesh", "file": "nothere.ply"}]}
    with pytest.raises(SceneError, match=r"s.toml: objects\[0\].file.*no such mesh file"):
        scene_from_dict(d, source="s.toml", base=tmp_path)


# ------------------------------------------------------------------ round trips


@settings(max_examples=15, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**31 - 1), log_scale=st.floats(-4, 4),
       fmt=st.sampled_from(["obj", "ply", "off", "stl", "glb"]))
def test_round_trip_through_trimesh_exporters(tmp_path_factory, seed, log_scale, fmt):
    """Random meshes (log-uniform magnitudes) written by trimesh's exporters read back as
    the same world triangles, whatever the format re-indexes."""
    import trimesh

    rng = np.random.default_rng(seed)
    nv = int(rng.integers(3, 30))
    v = rng.normal(size=(nv, 3)) * 10.0**log_scale
    f = np.array([rng.choice(nv, 3, replace=False) for _ in range(int(rng.integers(1, 40)))])
    p = tmp_path_factory.mktemp("rt") / f"r.{fmt}"
    trimesh.Trimesh(v, f, process=False).export(str(p))
    mf = load_mesh_file(p)
    ours = np.concatenate([x.vertices[x.faces].reshape(-1, 9) for x in mf.meshes])
    want = v[f].reshape(-1, 9)
    key = lambda a: a[np.lexsort(a.T[::-1])]  # noqa: E731
    tol = 10.0**log_scale * (1e-5 if fmt in ("stl", "glb") else 1e-6)  # float32 formats
    assert ours.shape == want.shape
    assert np.allclose(key(ours), key(want), rtol=1e-5, atol=tol)
