"""``scanray explain``: the recorded ray tree sums to the rendered pixel, shows shadow
blockers, refraction in and out of glass and total internal reflection where the geometry
forces it; its JSON, text and SVG faces."""

import copy
import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import scanray
from scanray.cli import main
from scanray.errors import SceneError
from scanray.inspect.explain_svg import layout
from scanray.job import prepare
from scanray.raytrace.explain import explain, record_sample
from scanray.raytrace.record import RAY_SHADOW, REC_KIND, REC_PID
from scanray.scene.builtin import DEFAULT_SCENE

W, H = 64, 48
FLOOR, MIRROR, GLASS = 0, 1, 2  # object indices of the default scene

#: Looking up at a water surface from below (Snell's window): rays steeper than the
#: critical angle asin(1/1.33) = 48.75 deg leave the water, the others reflect totally.
WATER = {
    "camera": {"position": [0.0, 0.0, 0.0], "look_at": [0.0, 1.0, 1.0],
               "up": [0.0, 1.0, 0.0], "fov": 60.0, "width": 8, "height": 24},
    "render": {"max_depth": 3, "background": [0.2, 0.4, 0.9]},
    "lights": [{"kind": "directional", "direction": [0.0, -1.0, 0.3]}],
    "materials": {"water": {"color": [1, 1, 1], "ka": 0.0, "kd": 0.0, "kr": 0.05, "kt": 0.95,
                            "ior": 1.33}},
    "objects": [{"kind": "plane", "point": [0, 1, 0], "normal": [0, 1, 0], "material": "water",
                 "name": "surface"}],
}


@pytest.fixture(scope="module")
def frame():
    return scanray.render(width=W, height=H, aov="id,depth,cost")


def _pixels(frame, obj, n, seed=0):
    ys, xs = np.nonzero(frame.aovs["id"] == obj)
    pick = np.random.default_rng(seed).choice(len(ys), size=min(n, len(ys)), replace=False)
    return [(int(xs[i]), int(ys[i])) for i in pick]


def _walk(node):
    yield node
    for c in node.children:
        yield from _walk(c)


@pytest.mark.parametrize("obj", [FLOOR, MIRROR, GLASS, -1])
def test_tree_sums_to_the_rendered_pixel(frame, obj):
    """Row-order sum == the kernel's sample bit for bit; the nested per-node totals group
    the same terms (equal to rounding)."""
    for x, y in _pixels(frame, obj, 6):
        t = frame.explain(x, y)
        assert np.array_equal(np.float32(t.total), frame.image[y, x])
        np.testing.assert_allclose(t.root.total, t.total, rtol=1e-12, atol=1e-15)
        # every node: local + reflected + transmitted == its total
        for n in _walk(t.root):
            if n.kind != "shadow":
                s = np.add(np.add(n.local, n.reflected), n.transmitted)
                np.testing.assert_allclose(n.total, s, rtol=1e-12, atol=1e-15)
        # the same pixel's cost AOV counts the same tests as the traced sample
        assert t.counters["intersection_tests"] == frame.aovs["tests"][y, x]
        assert t.counters["nodes_visited"] == frame.aovs["nodes"][y, x]
        assert max(n.depth for n in t.nodes if n.kind != "shadow") + 1 == \
            frame.aovs["tree_depth"][y, x]


def test_mirror_pixel_reflects(frame):
    x, y = _pixels(frame, MIRROR, 1)[0]
    t = frame.explain(x, y)
    assert t.root.object_name == "mirror sphere" and t.root.material == "mirror"
    refl = [c for c in t.root.children if c.kind == "reflected"]
    assert len(refl) == 1 and refl[0].weight == pytest.approx((0.8, 0.8, 0.8))
    # the reflected direction is the mirror image of the incoming one about the normal
    d, n = np.array(t.root.direction), np.array(t.root.normal)
    np.testing.assert_allclose(refl[0].direction, d - 2 * d.dot(n) * n, atol=1e-12)
    # from the hit point, stepped off the surface (tolerances.ORIGIN_OFFSET_REL)
    np.testing.assert_allclose(refl[0].origin, np.array(t.root.origin) + t.root.t * d,
                               atol=1e-5)


def _shadowed(frame, blocker):
    """A floor pixel whose shadow ray is stopped or filtered by object ``blocker``."""
    pid = frame.job.packed.object_names.index(blocker)
    for x, y in _pixels(frame, FLOOR, 10_000):
        _, rows, _, _ = record_sample(frame.job, x, y)
        sh = rows[rows[:, REC_KIND] == RAY_SHADOW]
        if len(sh) and sh[0, REC_PID] == pid:
            return x, y
    raise AssertionError(f"no floor pixel in the shadow of {blocker}")


def test_shadow_ray_names_its_blocker(frame):
    x, y = _shadowed(frame, "mirror sphere")
    t = frame.explain(x, y)
    (s,) = [c for c in t.root.children if c.kind == "shadow"]
    assert s.blocked and s.object_name == "mirror sphere" and s.light == 0
    assert s.light_through == (0.0, 0.0, 0.0)
    # no light arrives: the floor shows its ambient term only
    assert t.root.diffuse == (0.0, 0.0, 0.0) and t.root.specular == (0.0, 0.0, 0.0)
    assert np.array_equal(np.float32(t.root.ambient), frame.image[y, x])
    assert "blocked by mirror sphere" in t.to_text()


def test_glass_shadow_is_filtered(frame):
    """Through the glass sphere the light crosses two surfaces: (kt C)^2 = 0.81 gets by."""
    x, y = _shadowed(frame, "glass sphere")
    s = [c for c in frame.explain(x, y).root.children if c.kind == "shadow"][0]
    assert not s.blocked and s.object_name == "glass sphere"
    assert s.light_through == pytest.approx((0.81, 0.81, 0.81))


def _snell(d, n, eta):
    """Refracted direction (d, n unit, n facing d's origin side), or None for TIR."""
    c = -d.dot(n)
    k = 1 - eta * eta * (1 - c * c)
    return None if k < 0 else eta * d + (eta * c - np.sqrt(k)) * n


def test_glass_pixel_refracts_in_and_out(frame):
    for x, y in _pixels(frame, GLASS, 4, seed=1):
        t = frame.explain(x, y)
        root = t.root
        assert root.object_name == "glass sphere" and root.entering
        (inside,) = [c for c in root.children if c.kind == "transmitted"]
        np.testing.assert_allclose(
            inside.direction, _snell(np.array(root.direction), np.array(root.normal), 1 / 1.5),
            atol=1e-12)
        assert inside.weight == pytest.approx((0.9, 0.9, 0.9))
        # the inside ray meets the same sphere from within, and leaves it bent back
        assert inside.object_name == "glass sphere" and not inside.entering
        (out,) = [c for c in inside.children if c.kind == "transmitted"]
        np.testing.assert_allclose(
            out.direction, _snell(np.array(inside.direction), np.array(inside.normal), 1.5),
            atol=1e-12)
        # a sphere gives back the angle it took (up to the origin offsets)
        assert -np.dot(root.direction, root.normal) == pytest.approx(
            np.dot(out.direction, -np.array(inside.normal)), abs=1e-5)


def test_total_internal_reflection_where_geometry_forces_it():
    """Below a water surface: TIR exactly where sin(angle to the normal) * 1.33 > 1."""
    r = scanray.render(WATER)
    seen = {True: 0, False: 0}
    for y in range(WATER["camera"]["height"]):
        t = r.explain(4, y)
        root = t.root
        sin_i = np.sqrt(1 - np.dot(root.direction, root.normal) ** 2)
        if abs(sin_i * 1.33 - 1) < 1e-3:
            continue
        tir = sin_i * 1.33 > 1
        assert root.tir == tir and not root.entering
        kinds = sorted(c.kind for c in root.children if c.kind != "shadow")
        if tir:
            assert kinds == ["reflected"]
            # the transmitted share goes to the reflection: kr + kt
            assert root.kr == pytest.approx(1.0)
            assert root.children[-1].weight == pytest.approx((1.0, 1.0, 1.0))
            assert any("total internal reflection" in s for s in root.stop)
        else:
            assert kinds == ["reflected", "transmitted"]
        assert np.array_equal(np.float32(t.total), r.image[y, 4])
        seen[bool(tir)] += 1
    assert seen[True] >= 3 and seen[False] >= 3
    assert r.stats["total_internal_reflections"] > 0


def test_stop_reasons():
    sc = copy.deepcopy(DEFAULT_SCENE)
    sc["render"]["weight_cutoff"] = 0.5  # glass's kr 0.1 is cut, the mirror's 0.8 is not
    r = scanray.render(sc, width=W, height=H, aov="id")
    x, y = _pixels(r, GLASS, 1)[0]
    t = r.explain(x, y)
    assert "reflected ray: weight cut-off" in t.root.stop
    r0 = scanray.render(width=W, height=H, aov="id", max_depth=0)
    x, y = _pixels(r0, MIRROR, 1)[0]
    t = r0.explain(x, y)
    assert t.root.stop == ["max depth"]
    assert all(n.kind in ("primary", "shadow") for n in t.nodes)
    miss = r0.explain(*_pixels(r0, -1, 1)[0])
    assert miss.root.prim == -1 and miss.root.background is not None


def test_supersampled_pixel_is_the_mean_of_its_samples():
    r = scanray.render(width=16, height=12, spp=4)
    x, y = 8, 7
    totals = [explain(r.job, x, y, s).total for s in range(4)]
    assert len({tuple(v) for v in totals}) > 1  # the samples differ
    np.testing.assert_allclose(np.mean(totals, axis=0), r.image[y, x], rtol=1e-6)
    t = explain(r.job, x, y, 2)  # without the image: the mean is traced again
    assert np.array_equal(np.float32(t.pixel), r.image[y, x])
    assert t.sample == 2 and t.spp == 4 and "sample 2 of 4" in t.to_text()
    assert t.position != (x + 0.5, y + 0.5)
    with pytest.raises(SceneError, match="sample"):
        explain(r.job, x, y, 4)


def test_bad_pixel_and_renderer(frame):
    with pytest.raises(SceneError, match="outside the 64x48 image"):
        frame.explain(W, 0)
    with pytest.raises(SceneError, match="outside"):
        frame.explain(0, -1)
    raster = prepare(None, width=8, height=6, renderer="raster")
    with pytest.raises(SceneError, match="ray tracer"):
        explain(raster, 1, 1)


def test_cli_json_total_equals_the_render(frame, capsys):
    x, y = _pixels(frame, GLASS, 1, seed=3)[0]
    rc = main(["explain", "--width", str(W), "--height", str(H), "--pixel", str(x), str(y),
               "--json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert d["pixel"] == [x, y] and len(d["total"]) == 3
    assert np.array_equal(np.float32(d["total"]), frame.image[y, x])
    tree = d["tree"]
    assert tree["kind"] == "primary" and tree["hit"]["object_name"] == "glass sphere"
    c = tree["contribution"]
    parts = np.sum([c[k] for k in ("ambient", "diffuse", "specular", "reflected",
                                   "transmitted")], axis=0)
    np.testing.assert_allclose(parts, d["total"], rtol=1e-12)
    assert {ch["kind"] for ch in tree["children"]} >= {"shadow", "reflected", "transmitted"}


def test_cli_text_svg_and_errors(tmp_path, capsys):
    svg = tmp_path / "tree.svg"
    assert main(["explain", "--width", "32", "--height", "24", "--pixel", "17", "13",
                 "--svg", str(svg)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("pixel (17, 13)") and "primary ray" in out
    root = ET.fromstring(svg.read_text())
    assert root.tag.endswith("svg")
    assert main(["explain", "--width", "32", "--height", "24", "--pixel", "32", "0"]) == 2
    assert "outside" in capsys.readouterr().err


def test_svg_layout_reflection_left_transmission_right(frame):
    x, y = _pixels(frame, GLASS, 1, seed=5)[0]
    t = frame.explain(x, y)
    pos = layout(t.root)
    assert len({c for c, _ in pos.values()}) == len(pos)  # one column per ray
    for n in _walk(t.root):
        for c in n.children:
            if c.kind == "reflected":
                assert pos[c.index][0] < pos[n.index][0]
            elif c.kind == "transmitted":
                assert pos[c.index][0] > pos[n.index][0]
    root = ET.fromstring(t.to_svg())
    ns = "{http://www.w3.org/2000/svg}"
    shapes = root.findall(f"{ns}circle") + root.findall(f"{ns}rect")
    assert len(shapes) > len(pos)  # nodes, light symbols, background and text cards
    html = t._repr_html_()
    assert "<svg" in html and "primary ray" in html
    assert repr(t).startswith("pixel (")


def test_every_accelerator_gives_the_same_tree(frame):
    """Accelerators return the same (t, pid) for every ray, so the tree and its sum do not
    depend on which one traced it; only the cost does."""
    x, y = _pixels(frame, GLASS, 1, seed=7)[0]
    ref = frame.explain(x, y)
    for accel in ("none", "bsphere", "grid", "octree"):
        t = explain(prepare(None, width=W, height=H, accel=accel), x, y)
        assert t.total == ref.total
        assert [(n.kind, n.prim, n.t) for n in t.nodes] == \
            [(n.kind, n.prim, n.t) for n in ref.nodes]
        assert t.accel == accel


def test_record_buffer_grows_and_flags_truncation(frame, monkeypatch):
    import scanray.raytrace.explain as E

    x, y = _pixels(frame, GLASS, 1, seed=9)[0]
    full = record_sample(frame.job, x, y)
    grown = record_sample(frame.job, x, y, rows=1)  # 1 -> 8 -> 64 rows
    assert np.array_equal(full[1], grown[1]) and not grown[3] and len(full[1]) > 8
    monkeypatch.setattr(E, "REC_ROWS_MAX", 4)
    monkeypatch.setattr(E, "REC_ROWS_START", 2)
    rgb, rows, _, truncated = record_sample(frame.job, x, y, rows=2)
    assert truncated and len(rows) == 4 and rgb == full[0]  # the colour is still whole
    assert frame.explain(x, y).truncated and "cut short" in frame.explain(x, y).to_text()
