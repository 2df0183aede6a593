"""``accel = "auto"`` (the default): brute force for a few bounded primitives, the BVH above;
the summary names what ran, and the image is the one either gives."""

import copy

import numpy as np
import pytest

import scanray
from scanray.accel import AUTO, BRUTE_FORCE_MAX, CHOICES, NAMES, resolve
from scanray.errors import SceneError
from scanray.options import resolve_accel, validate
from scanray.scene.builtin import DEFAULT_SCENE
from scanray.scene.load import scene_from_dict
from scanray.scene.pack import pack

SMALL = {"width": 96, "height": 72}


def spheres_scene(n: int) -> dict:
    """The default scene's floor and light with n small spheres in a row."""
    d = copy.deepcopy(DEFAULT_SCENE)
    d["objects"] = [o for o in d["objects"] if o["kind"] == "plane"] + [
        {"kind": "sphere", "center": [-2.0 + 0.5 * i, 0.5, 1.0], "radius": 0.2,
         "material": "mirror" if i % 2 else "glass"} for i in range(n)]
    return d


def test_resolve_by_the_count_of_bounded_primitives():
    assert [resolve(AUTO, n) for n in (0, 1, BRUTE_FORCE_MAX)] == ["none"] * 3
    assert resolve(AUTO, BRUTE_FORCE_MAX + 1) == "bvh" and resolve(AUTO, 10**6) == "bvh"
    for name in NAMES:  # a named accelerator is itself, whatever the scene
        assert resolve(name, 0) == name and resolve(name, 10**6) == name
    assert CHOICES == (AUTO, *NAMES) and validate({})["accel"] == AUTO


def test_planes_do_not_count():
    d = spheres_scene(BRUTE_FORCE_MAX)
    d["objects"] += [{"kind": "plane", "point": [0, 0, 5], "normal": [0, 0, -1]}] * 3
    assert resolve_accel(AUTO, pack(scene_from_dict(d))) == "none"
    assert resolve_accel(AUTO, pack(scene_from_dict(spheres_scene(BRUTE_FORCE_MAX + 1)))) \
        == "bvh"


@pytest.mark.parametrize("n, expected", [(2, "none"), (BRUTE_FORCE_MAX + 1, "bvh")])
def test_the_render_says_what_ran_and_matches_it(n, expected):
    d = spheres_scene(n)
    auto = scanray.render(d, **SMALL)
    named = scanray.render(d, accel=expected, **SMALL)
    other = scanray.render(d, accel="bvh" if expected == "none" else "none", **SMALL)
    assert auto.stats["accel"] == expected
    assert np.array_equal(auto.image, named.image) and np.array_equal(auto.image, other.image)


def test_the_default_scene_renders_by_brute_force(default_render):
    r = scanray.render(aov="depth,id,normal,albedo", **SMALL)
    assert r.stats["accel"] == "none"
    assert np.array_equal(r.image, default_render.image)


def test_a_kept_renderer_resolves_per_render():
    r = scanray.Renderer(spheres_scene(BRUTE_FORCE_MAX + 1))
    assert r.options["accel"] == AUTO  # what was asked; each render resolves it
    assert r.render(**SMALL).stats["accel"] == "bvh"
    assert r.render(accel="grid", **SMALL).stats["accel"] == "grid"


def test_a_bad_name_lists_auto():
    with pytest.raises(SceneError, match="auto, none, bsphere, bvh, grid, octree"):
        validate({"accel": "kd-tree"})
