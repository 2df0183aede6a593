"""The two-pass hybrid (radiosity/hybrid.py): the ray tracer reading a radiosity solution.

No light counted twice: on matte scenes it renders what ``--renderer radiosity`` renders;
what it adds (mirrors, highlights) is the ray tracer's own."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import scanray
from scanray.errors import SceneError
from scanray.radiosity.hybrid import lookup_tables, radiosity_at
from scanray.scene import layout as L

ROOT = Path(__file__).resolve().parents[2]
CORNELL = ROOT / "examples" / "cornell_radiosity.toml"
HYBRID = ROOT / "examples" / "cornell_hybrid.toml"
FAST = {"width": 40, "height": 40, "patch_size": 150.0, "elements_per_patch": 2,
        "threshold": 0.01}


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    """PSNR of b against a, the peak being a's brightest value (linear radiance)."""
    mse = float(((a.astype(np.float64) - b) ** 2).mean())
    return float("inf") if mse == 0 else 10 * np.log10(float(a.max()) ** 2 / mse)


def test_a_matte_scene_lit_by_an_emitter_renders_as_radiosity_does():
    rad = scanray.render(CORNELL, renderer="radiosity", **FAST).image
    hyb = scanray.render(CORNELL, indirect="radiosity", **FAST)
    assert hyb.stats["indirect"] == "radiosity" and hyb.stats["radiosity"]["shots"] > 0
    assert psnr(rad, hyb.image) >= 40.0
    # matte surfaces have no highlight to trace: the hybrid casts no shadow ray
    assert hyb.stats["rays_shadow"] == 0


def _matte_point_lit() -> dict:
    """A floor and two walls of a box, matte, lit by a point light and a small emitter."""
    def quad(*v):
        return {"kind": "polygon", "material": "m", "vertices": [list(p) for p in v]}
    return {
        "camera": {"position": [0.5, 0.6, -1.6], "look_at": [0.5, 0.35, 0.5], "fov": 50.0,
                   "width": 32, "height": 32},
        "render": {"background": [0.0, 0.0, 0.0], "ambient": [0.0, 0.0, 0.0]},
        "lights": [{"kind": "point", "position": [0.3, 0.8, 0.3], "color": [0.8, 0.8, 0.7]}],
        "materials": {"m": {"color": [0.8, 0.6, 0.5], "ka": 0.0, "kd": 0.9,
                            "two_sided": False},
                      "lamp": {"color": [0.0, 0.0, 0.0], "ka": 0.0, "kd": 0.0,
                               "two_sided": False, "emission": [2.0, 2.0, 2.0]}},
        "radiosity": {"patch_size": 0.1, "threshold": 0.01},
        "objects": [quad((0, 0, 0), (0, 0, 1), (1, 0, 1), (1, 0, 0)),
                    quad((0, 0, 1), (0, 1, 1), (1, 1, 1), (1, 0, 1)),
                    quad((0, 0, 0), (0, 1, 0), (0, 1, 1), (0, 0, 1)),
                    {"kind": "polygon", "material": "lamp",
                     "vertices": [[0.6, 0.9, 0.6], [0.8, 0.9, 0.6], [0.8, 0.9, 0.8],
                                  [0.6, 0.9, 0.8]]}]}


def test_point_lights_and_emitters_are_counted_once():
    d = _matte_point_lit()
    rad = scanray.render(d, renderer="radiosity").image
    hyb = scanray.render(d, indirect="radiosity").image
    assert psnr(rad, hyb) >= 40.0
    # the plain ray tracer (direct light only) is darker: the solution adds interreflection
    direct = scanray.render(d).image
    assert hyb.mean() > 1.02 * direct.mean()


def test_a_mirror_shows_the_solution_and_adds_a_highlight():
    d = _matte_point_lit()
    d["materials"]["mirror"] = {"color": [0.0, 0.0, 0.0], "ka": 0.0, "kd": 0.0, "ks": 0.5,
                                "shininess": 50.0, "kr": 0.8}
    d["objects"].append({"kind": "sphere", "material": "mirror", "center": [0.5, 0.2, 0.5],
                         "radius": 0.2})
    res = scanray.render(d, indirect="radiosity")
    x, y = 16, 20  # on the ball, low: it mirrors the floor
    tree = res.explain(x, y)
    assert tree.root.material == "mirror"
    refl = [n for n in tree.root.children if n.kind == "reflected"]
    assert refl and refl[0].prim >= 0
    np.testing.assert_allclose(tree.total, tree.pixel, rtol=1e-5)
    # shadow rays for the mirror's highlight; none for the matte walls
    assert res.stats["rays_shadow"] > 0
    assert any(n.kind == "shadow" for n in tree.root.children)


def test_the_lookup_interpolates_the_element_seen_from_its_side():
    P = np.array([[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]])
    n = np.array([[0.0, 0.0, 1.0]])
    tri, grid, cells, items = lookup_tables(P, n, 1.0)
    VL = np.array([[1.0, 0, 0, 0, 2.0, 0, 0, 0, 4.0]])  # corner 0 red, 1 green, 2 blue
    S = [np.zeros(0)] * L.S_N
    S[L.S_RAD_TRI], S[L.S_RAD_VL], S[L.S_RAD_GRID] = tri, VL, grid
    S[L.S_RAD_CELLS], S[L.S_RAD_ITEMS] = cells, items
    S = tuple(S)
    ok, v = radiosity_at(S, (0.25, 0.5, 0.0), (0.0, 0.0, -1.0))
    assert ok
    np.testing.assert_allclose(v, (0.25, 2 * 0.25, 4 * 0.5), atol=1e-12)
    assert not radiosity_at(S, (0.25, 0.5, 0.0), (0.0, 0.0, 1.0))[0]  # its unlit back
    assert not radiosity_at(S, (0.25, 0.5, 0.9), (0.0, 0.0, -1.0))[0]  # off its plane
    ok, v = radiosity_at(S, (0.6, 0.6, 0.0), (0.0, 0.0, -1.0))  # just past the long edge
    assert ok and np.isclose(sum(np.divide(v, (1.0, 2.0, 4.0))), 1.0)


def test_bad_indirect_is_refused():
    with pytest.raises(SceneError, match="indirect"):
        scanray.render(CORNELL, indirect="photons", **FAST)
    d = _matte_point_lit()
    d["render"]["indirect"] = "photons"
    with pytest.raises(SceneError, match="render.indirect"):
        scanray.render(d)
    r = subprocess.run([sys.executable, "-m", "scanray", "render", str(CORNELL), "--indirect",
                        "photons", "-o", "x.png"], capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr


def test_the_hybrid_example_renders():
    res = scanray.render(HYBRID, **FAST)
    assert res.stats["indirect"] == "radiosity"
    assert res.stats["rays_reflected"] > 0 and res.stats["rays_refracted"] > 0
    assert np.isfinite(res.image).all() and res.image.max() > 0
