"""``scanray explain --renderer radiosity``: the element a pixel shows, its emitted and
reflected radiance, the Gouraud interpolation that drew the pixel, the solution's state."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import scanray
from scanray.cli import main
from scanray.errors import SceneError
from scanray.scene import layout as L

ROOT = Path(__file__).resolve().parents[2]
CORNELL = ROOT / "examples" / "cornell_radiosity.toml"
COARSE = {"renderer": "radiosity", "width": 40, "height": 40, "patch_size": 150.0,
          "elements_per_patch": 2, "threshold": 0.01}


@pytest.fixture(scope="module")
def cornell():
    return scanray.render(CORNELL, **COARSE)


def _pixels_of(result, name: str) -> list[tuple[int, int]]:
    """Pixels whose element comes from the object called ``name``."""
    job = result.job
    mesh = job.info["radiosity"].solution.mesh
    objs = job.packed.arrays[L.S_PRIM_OBJ][mesh.pid]
    want = job.packed.object_names.index(name)
    elem = result.aovs["element"]
    ys, xs = np.nonzero((elem >= 0) & (objs[np.maximum(elem, 0)] == want))
    return [(int(x), int(y)) for x, y in zip(xs, ys, strict=True)]


def test_light_pixel_reports_emission(cornell):
    x, y = _pixels_of(cornell, "light")[0]
    px = cornell.explain(x, y)
    e = px.element
    assert e.object_name == "light" and e.material == "light"
    np.testing.assert_allclose(e.emitted, [18.387, 13.9873, 6.75357])
    np.testing.assert_allclose(np.add(e.emitted, e.reflected), e.radiance, rtol=1e-12)
    assert px.pixel == tuple(float(c) for c in cornell.image[y, x])


@pytest.mark.parametrize("wall", ["back wall", "left wall", "floor"])
def test_wall_pixel_reports_reflected_light_only(cornell, wall):
    pix = _pixels_of(cornell, wall)
    for x, y in (pix[0], pix[len(pix) // 2]):
        px = cornell.explain(x, y)
        e = px.element
        assert e.object_name == wall and not px.sees_nothing
        assert e.emitted == (0.0, 0.0, 0.0)
        assert min(e.reflected) > 0.0
        np.testing.assert_allclose(e.radiance, e.reflected, rtol=1e-12)
        np.testing.assert_allclose(np.add(e.radiance, e.ambient), e.shown, rtol=1e-12)
        mesh = cornell.job.info["radiosity"].solution.mesh
        assert e.patch == mesh.patch[e.index] and e.area == pytest.approx(mesh.area[e.index])
        assert np.linalg.norm(e.normal) == pytest.approx(1.0)


def test_explained_value_is_the_rendered_pixel(cornell):
    """The sample drawn again equals the image bit for bit, and its corners interpolated
    with the barycentrics printed give it to rounding."""
    elem = cornell.aovs["element"]
    ys, xs = np.nonzero(elem >= 0)
    rng = np.random.default_rng(3)
    for i in rng.choice(len(ys), 12, replace=False):
        x, y = int(xs[i]), int(ys[i])
        px = cornell.explain(x, y)
        (s,) = px.samples
        assert s.element == elem[y, x] == px.element.index
        assert np.array_equal(np.float32(s.value), cornell.image[y, x])
        assert np.array_equal(np.float32(px.pixel), cornell.image[y, x])
        interp = np.asarray(s.barycentrics) @ np.asarray(px.element.corners)
        np.testing.assert_allclose(interp, s.value, rtol=1e-4, atol=1e-7)
        assert sum(s.barycentrics) == pytest.approx(1.0)


def test_background_pixel_sees_nothing(cornell):
    ys, xs = np.nonzero(cornell.aovs["element"] < 0)
    assert len(ys), "the box's open front leaves the corners of the view empty"
    px = cornell.explain(int(xs[0]), int(ys[0]))
    assert px.sees_nothing and px.element is None and px.pixel == px.background
    assert "sees nothing" in px.to_text()


def test_solution_state(cornell):
    st = cornell.explain(20, 20).solution
    s = cornell.stats
    assert st["shots"] == s["shots"] > 0 and st["elements"] == s["elements"]
    assert st["unshot_energy"] == pytest.approx(s["unshot_energy"])
    assert st["converged"] and st["unshot_energy"] < 0.01


def test_supersampled_pixel_is_the_mean_of_its_samples():
    r = scanray.render(CORNELL, **COARSE, spp=4)
    for x, y in ((20, 20), (3, 20), (20, 39)):
        px = r.explain(x, y)
        assert len(px.samples) == 4
        mean = np.mean([s.value for s in px.samples], axis=0, dtype=np.float32)
        np.testing.assert_allclose(mean, r.image[y, x], rtol=1e-6)
        shown = {s.element for s in px.samples if s.element >= 0}
        assert shown == {e.index for e in px.elements}


def test_cli_text_json_and_errors(capsys):
    args = ["explain", str(CORNELL), "--renderer", "radiosity", "--width", "24", "--height",
            "24", "--patch-size", "150", "--elements-per-patch", "2", "--threshold", "0.05"]
    assert main(args + ["--pixel", "12", "2", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["renderer"] == "radiosity" and d["pixel"] == [12, 2]
    (e,) = [e for e in d["elements"] if e["index"] == d["element"]]
    assert e["object_name"] == "ceiling" and e["emitted"] == [0.0, 0.0, 0.0]
    assert {"shots", "unshot_energy", "hemicubes", "converged"} <= set(d["solution"])
    assert main(args + ["--pixel", "12", "12"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("pixel (12, 12): radiosity") and "reflected" in out
    assert main(args + ["--pixel", "24", "0"]) == 2  # outside: before solving
    assert main(args + ["--pixel", "1", "1", "--svg", "x.svg"]) == 2
    with pytest.raises(SceneError, match="renderer"):
        from scanray.job import prepare
        from scanray.raytrace.explain import explain

        explain(prepare(CORNELL, renderer="radiosity", width=8, height=8), 1, 1)


def test_point_light_shows_as_direct_light_within_reflected():
    d = {"camera": {"position": [0.0, 2.0, -3.0], "look_at": [0.0, 0.0, 0.0],
                    "width": 16, "height": 16},
         "render": {"background": [0.0, 0.0, 0.0], "ambient": [0.0, 0.0, 0.0]},
         "lights": [{"kind": "point", "position": [0.0, 2.0, 0.0]}],
         "materials": {"m": {"color": [0.8, 0.8, 0.8], "kd": 0.7, "ka": 0.0}},
         "objects": [{"kind": "polygon", "material": "m",
                      "vertices": [[-2, 0, -2], [-2, 0, 2], [2, 0, 2], [2, 0, -2]]}]}
    r = scanray.render(d, renderer="radiosity", patch_size=0.5, threshold=0.01)
    px = r.explain(8, 10)
    e = px.element
    assert e.emitted == (0.0, 0.0, 0.0) and min(e.direct) > 0.0
    np.testing.assert_allclose(e.direct, e.reflected, rtol=1e-12)  # a floor alone: no bounce
    assert "direct from lights" in px.to_text()
