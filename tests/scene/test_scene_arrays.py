"""NumPy arrays (and any sequence) in dict scenes, the array form ``kind = "spheres"``, the
bulk check of plain sphere tables, and the empty-scene warning."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import scanray
from scanray.cli import main
from scanray.errors import SceneError, SceneWarning
from scanray.scene import layout as L
from scanray.scene.load import load_scene, scene_from_dict
from scanray.scene.pack import pack

TINY = {"width": 32, "height": 24, "quiet": True}
LIGHT = [{"position": [2.0, 5.0, 3.0]}]
MATS = {"red": {"color": [0.9, 0.1, 0.1]}, "blue": {"color": [0.1, 0.2, 0.9], "kr": 0.3}}
rng = np.random.default_rng(7)
CENTERS = np.column_stack([rng.uniform(-1.5, 1.5, 40), rng.uniform(0.2, 1.8, 40),
                           rng.uniform(-1, 1, 40)])
RADII = rng.uniform(0.05, 0.25, 40)
NAMES = [["red", "blue", "default"][k % 3] for k in range(40)]


def _tables() -> list[dict]:
    return [{"kind": "sphere", "center": c.tolist(), "radius": float(r), "material": n}
            for c, r, n in zip(CENTERS, RADII, NAMES, strict=True)]


def test_numpy_mesh_arrays_are_taken_as_they_are():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)
    F = np.array([[0, 1, 2], [1, 3, 2]], np.int32)
    sc = load_scene({"objects": [{"kind": "mesh", "vertices": V, "faces": F}], "lights": LIGHT})
    assert sc.objects[0].vertices is V  # no copy, no trip through Python lists
    assert sc.objects[0].faces.dtype == np.int64 and (sc.objects[0].faces == F).all()
    as_lists = load_scene({"objects": [{"kind": "mesh", "vertices": V.tolist(),
                                        "faces": tuple(map(tuple, F.tolist()))}]})
    assert (as_lists.objects[0].faces == sc.objects[0].faces).all()


@pytest.mark.parametrize("obj, where, what", [
    ({"kind": "mesh", "vertices": np.zeros((4, 3)), "faces": np.array([[0, 1, 2]] * 12
                                                                      + [[0, 1, 40]])},
     r"objects\[0\]\.faces\[12\]", "out of range 0..3"),
    ({"kind": "mesh", "vertices": np.array([[0, 0, 0], [1, 0, np.inf], [0, 1, 0]]),
      "faces": [[0, 1, 2]]}, r"objects\[0\]\.vertices\[1\]", "must be finite"),
    ({"kind": "mesh", "vertices": np.zeros((3, 2)), "faces": [[0, 1, 2]]},
     r"objects\[0\]\.vertices\[0\]", "expected a list of 3 numbers"),
    ({"kind": "mesh", "vertices": np.zeros((3, 3)), "faces": np.array([[0, 1, 2.5]])},
     r"objects\[0\]\.faces\[0\]", "expected integer indices"),
    ({"kind": "spheres", "centers": CENTERS, "radii": np.where(np.arange(40) == 31, -1, RADII)},
     r"objects\[0\]\.radii\[31\]", "must be > 0"),
    ({"kind": "spheres", "centers": CENTERS, "radii": RADII[:3]},
     r"objects\[0\]\.radii", "one for each of the 40"),
    ({"kind": "spheres", "centers": CENTERS, "materials": NAMES[:-1] + ["green"]},
     r"objects\[0\]\.materials\[39\]", "unknown material 'green'"),
    ({"kind": "spheres", "centers": "not numbers"}, r"objects\[0\]\.centers", "expected"),
    ({"kind": "spheres", "radii": 1.0}, r"objects\[0\]\.centers", "missing"),
])
def test_array_errors_name_the_element(obj, where, what):
    with pytest.raises(SceneError, match=f"{where}: .*{what}") as e:
        scene_from_dict({"materials": MATS, "objects": [obj]})
    assert "\n" not in str(e.value)


def test_spheres_array_form_renders_as_the_tables_do():
    """Same spheres, same materials, same order: the same packed spheres and image."""
    one = {"kind": "spheres", "centers": CENTERS, "radii": RADII, "materials": NAMES}
    a = scene_from_dict({"lights": LIGHT, "materials": MATS, "objects": [one]})
    b = scene_from_dict({"lights": LIGHT, "materials": MATS, "objects": _tables()})
    pa, pb = pack(a), pack(b)
    for k in (L.S_SPH, L.S_PRIM_KIND, L.S_PRIM_REF, L.S_PRIM_MAT):
        assert np.array_equal(pa.arrays[k], pb.arrays[k])
    ia, ib = scanray.render(a, **TINY).image, scanray.render(b, **TINY).image
    assert np.array_equal(ia, ib) and ia.std() > 0.01


def test_bulk_sphere_tables_equal_the_per_object_validator():
    """A table the bulk check cannot take (here one with a name) goes through the
    per-object validator; both give the same spheres."""
    tables = _tables()
    tables[5]["name"] = "named"
    sc = scene_from_dict({"materials": MATS, "objects": tables})
    assert [o.name for o in sc.objects].count("named") == 1
    for o, t in zip(sc.objects, tables, strict=True):
        assert o.center == tuple(t["center"]) and o.radius == t["radius"]
        assert o.material == t["material"] and type(o.center[0]) is float
    bad = _tables()
    bad[17]["radius"] = 0
    with pytest.raises(SceneError, match=r"objects\[17\]\.radius: must be > 0"):
        scene_from_dict({"materials": MATS, "objects": bad})
    bad = _tables()
    bad[3]["center"] = [1.0, True, 0.0]
    with pytest.raises(SceneError, match=r"objects\[3\]\.center\[1\]: expected a number"):
        scene_from_dict({"materials": MATS, "objects": bad})


def test_stretches_of_spheres_pack_as_one_sphere_at_a_time(monkeypatch):
    """pack() takes a stretch of STRETCH_MIN or more untransformed spheres in one step:
    the same arrays and names as its loop a sphere, around a plane, a named sphere and a
    moved one that break the stretches."""
    import scanray.scene.pack as P
    from scanray.scene.model import Transform

    tables = _tables() * 6  # 240 spheres
    tables[70]["name"] = "named"
    objs = [{"kind": "plane", "point": [0, 0, 0], "normal": [0, 1, 0]}, *tables[:150],
            {"kind": "sphere", "radius": 0.5, "transform": {"translate": [1.0, 2.0, 3.0]}},
            *tables[150:]]
    sc = scene_from_dict({"lights": LIGHT, "materials": MATS, "objects": objs})
    assert isinstance(sc.objects[151].transform, Transform)
    assert sorted(P._sphere_stretches(sc.objects).items()) == [(1, 151), (152, 242)]
    bulk = pack(sc)
    monkeypatch.setattr(P, "STRETCH_MIN", len(objs) + 1)
    assert P._sphere_stretches(sc.objects) == {}
    one_by_one = pack(sc)
    assert bulk.object_names == one_by_one.object_names and "named" in bulk.object_names
    for a, b in zip(bulk.arrays, one_by_one.arrays, strict=True):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    assert bulk.arrays[L.S_SPH].shape == (241, 4)


def test_spheres_from_point_files(tmp_path):
    pts = np.column_stack([CENTERS, RADII])
    np.save(tmp_path / "p.npy", pts)
    ply = "ply\nformat ascii 1.0\nelement vertex 40\nproperty float x\nproperty float y\n" \
          "property float z\nproperty float radius\nend_header\n" + \
          "".join(" ".join(f"{x:.6f}" for x in row) + "\n" for row in pts)
    (tmp_path / "p.ply").write_text(ply)
    for name in ("p.npy", "p.ply"):
        (tmp_path / "s.toml").write_text(f'[[objects]]\nkind = "spheres"\nfile = "{name}"\n')
        o = load_scene(tmp_path / "s.toml").objects[0]
        assert np.allclose(o.centers, CENTERS, atol=1e-6)
        assert np.allclose(o.radii, RADII, atol=1e-6)
    (tmp_path / "s.toml").write_text('[[objects]]\nkind = "spheres"\nfile = "p.npy"\n'
                                     "radii = 0.5\ntransform = { translate = [0, 1, 0] }\n")
    S = pack(load_scene(tmp_path / "s.toml")).arrays[L.S_SPH]
    assert np.allclose(S[:, 3], 0.5) and np.allclose(S[:, 1], CENTERS[:, 1] + 1)
    np.save(tmp_path / "p.npy", np.zeros((4, 2)))
    with pytest.raises(SceneError, match=r"s\.toml: objects\[0\]\.file .*\(n, 3\) or \(n, 4\)"):
        load_scene(tmp_path / "s.toml")


def test_a_truncated_npy_is_refused_before_it_is_read(tmp_path):
    np.save(tmp_path / "p.npy", np.zeros((1000, 3)))
    data = (tmp_path / "p.npy").read_bytes()
    (tmp_path / "p.npy").write_bytes(data[:300])
    (tmp_path / "s.toml").write_text('[[objects]]\nkind = "spheres"\nfile = "p.npy"\n')
    with pytest.raises(SceneError, match="cannot read .npy"):
        load_scene(tmp_path / "s.toml")


def test_empty_scene_warns_naming_the_file(tmp_path, capsys):
    p = tmp_path / "empty.toml"
    p.write_text("[camera]\nfov = 40\n")
    with pytest.warns(SceneWarning, match=r"empty\.toml: the scene has no objects"):
        load_scene(p)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a scene with objects says nothing
        load_scene({"objects": [{"kind": "sphere"}]})
    assert main(["render", str(p), "-o", str(tmp_path / "e.png"), "--width", "8",
                 "--height", "6", "--quiet"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"scanray: warning: {p}: the scene has no objects (0 lights): the image "
                   "will show only the background"]
