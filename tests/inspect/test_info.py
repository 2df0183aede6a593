"""``scanray info``: counts, bounds, materials, lights and every accelerator's figures."""

import json

import pytest

from scanray.cli import main
from scanray.inspect import info as I
from scanray.scene.load import cornell_box, default_scene


@pytest.fixture(scope="module")
def default_info():
    return I.scene_info(default_scene())


def test_counts_bounds_materials_lights(default_info):
    d = default_info
    assert d["objects"] == {"plane": 1, "sphere": 2} and d["object_count"] == 3
    assert d["primitives"] == {"sphere": 2, "plane": 1} and d["primitive_count"] == 3
    assert d["unbounded_primitives"] == 1
    # the two spheres: (0.8, 1, 1.5) r 1 and (-0.7, 0.8, -0.5) r 0.8
    assert d["bounds"]["min"] == pytest.approx([-1.5, 0.0, -1.3])
    assert d["bounds"]["max"] == pytest.approx([1.8, 2.0, 2.5])
    mats = {m["name"]: m for m in d["materials"]}
    assert mats["glass"]["kt"] == 0.9 and mats["glass"]["ior"] == 1.5
    assert mats["mirror"]["kr"] == 0.8 and mats["floor"]["pattern"] == "checker"
    assert sum(m["primitives"] for m in d["materials"]) == 3
    assert d["lights"] == [{"kind": "point", "color": [1.0, 1.0, 1.0],
                            "position": [-4.0, 8.0, -6.0], "falloff": "none"}]
    assert d["packed_bytes"] == sum(d["packed_arrays"].values()) > 0


def test_every_accelerator_is_described(default_info):
    acc = {a["kind"]: a for a in default_info["accelerators"]}
    assert set(acc) == {"none", "bsphere", "bvh", "grid", "octree"}
    for a in acc.values():
        assert a["memory_bytes"] > 0
        assert 0 <= a["build_seconds"] and 0 <= a["first_build_seconds"]
    assert acc["bvh"]["nodes"] >= 1 and acc["grid"]["cells"] >= 1
    assert acc["octree"]["nodes"] >= 1
    json.dumps(default_info)  # JSON-ready


def test_missing_or_broken_describe_is_reported(monkeypatch):
    import scanray.accel.bvh as bvh
    import scanray.accel.grid as grid

    sc = default_scene()
    monkeypatch.delattr(bvh, "describe")

    def broken(A):
        raise KeyError("cells")

    monkeypatch.setattr(grid, "describe", broken)
    d = {a["kind"]: a for a in I.scene_info(sc, ("bvh", "grid"))["accelerators"]}
    assert d["bvh"]["note"] == "no describe() for this accelerator"
    assert "describe() failed: KeyError" in d["grid"]["note"]
    assert d["bvh"]["memory_bytes"] > 0 and d["grid"]["memory_bytes"] > 0
    assert "no describe()" in I.format_info(I.scene_info(sc, ("bvh",)))


def test_polygons_and_boxes():
    d = I.scene_info(cornell_box(), ("bvh",))
    assert d["objects"] == {"polygon": 6, "box": 2}
    assert d["bounds"]["max"][1] == pytest.approx(555.0)
    text = I.format_info(d)
    assert "polygon" in text and "'white'" in text and "bvh" in text


def test_cli(tmp_path, capsys):
    assert main(["info", "--accel", "grid", "--grid-resolution", "3", "2", "4", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    (g,) = d["accelerators"]
    assert g["kind"] == "grid" and g["cells"] == 24
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("scene <default scene>") and "octree" in out
    assert main(["info", str(tmp_path / "missing.toml")]) == 2


def test_bytes_a_primitive():
    """A mesh of 2 k^2 triangles on (k + 1)^2 vertices (a real mesh's ratio) costs under
    100 bytes a triangle with its BVH; both figures are printed."""
    import numpy as np

    from scanray.scene import model as m

    k = 30
    x, z = np.meshgrid(np.arange(k + 1.0), np.arange(k + 1.0))
    v = np.stack([x.ravel(), np.sin(x.ravel() * z.ravel()), z.ravel()], axis=1)
    i = (np.arange(k)[:, None] * (k + 1) + np.arange(k)[None, :]).ravel()
    f = np.concatenate([np.stack([i, i + 1, i + k + 1], 1),
                        np.stack([i + 1, i + k + 2, i + k + 1], 1)])
    sc = default_scene()
    sc.objects = [m.Mesh("mesh", vertices=v, faces=f)]
    d = I.scene_info(sc, ("bvh",))
    n = d["primitive_count"]
    assert n == 2 * k * k
    assert d["bytes_per_primitive"] == d["packed_bytes"] / n
    (bvh,) = d["accelerators"]
    assert bvh["bytes_per_primitive"] == (d["packed_bytes"] + bvh["memory_bytes"]) / n < 100
    text = I.format_info(d)
    assert f"({d['bytes_per_primitive']:.1f} B a primitive)" in text
    assert f"({bvh['bytes_per_primitive']:.1f} B a primitive with the scene)" in text
