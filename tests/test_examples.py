"""Every example loads with ``scanray.scene.load.load_scene`` and packs (rendering them is
the integration tests' job)."""

import copy
from pathlib import Path

import numpy as np
import pytest

from scanray.scene import builtin
from scanray.scene.load import cornell_box, load_scene, scene_from_dict
from scanray.scene.pack import pack

EXAMPLES = Path(__file__).parents[1] / "examples"
SCENES = sorted(EXAMPLES.glob("*.toml")) + sorted(EXAMPLES.glob("*.json"))
MESH_FILES = sorted(EXAMPLES.glob("**/*.gltf")) + sorted(EXAMPLES.glob("**/*.glb"))


def test_the_examples_are_there():
    names = {p.stem for p in SCENES}
    assert {"whitted", "cornell", "bunny", "showcase", "textured", "primitives"} <= names
    assert MESH_FILES


@pytest.mark.parametrize("path", SCENES + MESH_FILES, ids=lambda p: p.name)
def test_example_loads_and_packs(path):
    sc = load_scene(path)
    pk = pack(sc)
    # lit by a light source, or by a surface that emits (the radiosity examples)
    emitters = [n for n, mt in sc.materials.items() if any(c > 0 for c in mt.emission)]
    assert pk.n_prims > 0 and (sc.lights or emitters)
    assert np.isfinite(pk.bounds).all()
    for name in pk.material_names:  # every texture a material names was read
        mt = sc.materials[name]
        if mt.pattern == "texture":
            assert Path(mt.texture).is_file()


def test_whitted_example_is_the_builtin_default():
    a = load_scene(EXAMPLES / "whitted.toml")
    b = scene_from_dict(copy.deepcopy(builtin.DEFAULT_SCENE))
    assert (a.camera, a.render, a.lights, a.materials, a.objects) == \
        (b.camera, b.render, b.lights, b.materials, b.objects)


def test_cornell_example_is_the_builtin_cornell_box():
    a, b = load_scene(EXAMPLES / "cornell.toml"), cornell_box()
    assert (a.camera, a.render, a.lights, a.materials) == (b.camera, b.render, b.lights,
                                                           b.materials)
    pa, pb = pack(a), pack(b)
    for x, y in zip(pa.arrays, pb.arrays, strict=True):
        assert np.array_equal(x, y)


def test_shipped_models_keep_their_notes():
    note = (EXAMPLES / "models" / "README.md").read_text()
    for model in (EXAMPLES / "models").glob("*.obj"):
        assert model.name in note


def test_textured_gltf_generator_is_reproducible(tmp_path, monkeypatch):
    """The script writes exactly the committed files."""
    import importlib.util

    src = EXAMPLES / "textured" / "make_textured_gltf.py"
    spec = importlib.util.spec_from_file_location("make_textured_gltf", src)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    monkeypatch.setattr(mod, "HERE", tmp_path)
    mod.main()
    for name in ("checker_cube.gltf", "checker_cube.bin"):
        assert (tmp_path / name).read_bytes() == (EXAMPLES / "textured" / name).read_bytes()
    from PIL import Image

    a = np.asarray(Image.open(tmp_path / "checker.png"))
    b = np.asarray(Image.open(EXAMPLES / "textured" / "checker.png"))
    assert np.array_equal(a, b)
