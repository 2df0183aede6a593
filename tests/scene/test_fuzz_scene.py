"""Fuzzing the scene loader's front doors (dict, JSON, TOML, the CLI): random structures,
wrong types, huge and non-finite numbers, deep nesting, truncated and bit-flipped files.
Every input ends as a tiny rendered image or one SceneError line (exit code 2 from the
CLI): never a traceback, a hang or an allocation the machine cannot make."""

from __future__ import annotations

import contextlib
import io
import json
import tempfile
from pathlib import Path

import numpy as np
import pytest
from fuzz import fuzz_settings, one_line, renders_or_refuses, warm_up
from hypothesis import given
from hypothesis import strategies as st

from scanray.cli import main
from scanray.errors import SceneError
from scanray.scene.load import read_scene_file, scene_from_dict


@pytest.fixture(scope="module", autouse=True)
def _kernels_loaded():
    warm_up()

# ---------------------------------------------------------------- values, plausible and not

finite = st.floats(-20, 20, allow_nan=False, allow_infinity=False)
weird_number = st.one_of(st.floats(), st.integers(-2**70, 2**70), st.just(10**400),
                         st.just(1e308), st.just(-0.0), st.booleans())
number = st.one_of(finite, finite, weird_number)
leaf = st.one_of(st.none(), st.booleans(), number, st.text(max_size=6))
anything = st.recursive(leaf, lambda c: st.lists(c, max_size=4)
                        | st.dictionaries(st.text(max_size=6), c, max_size=4), max_leaves=10)
vec3 = st.lists(number, min_size=3, max_size=3)
unit = st.floats(0, 1)
names = st.sampled_from(["default", "a", "b", "missing"])


def maybe(valid):
    """Mostly the schema's kind of value, sometimes anything at all."""
    return st.one_of(valid, valid, valid, anything)


OBJECTS = {
    "sphere": {"center": vec3, "radius": st.floats(0.05, 3) | number},
    "plane": {"point": vec3, "normal": vec3},
    "polygon": {"vertices": st.just([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
                | st.lists(vec3, min_size=0, max_size=5)},
    "box": {"min": st.just([-1, -1, -1]) | vec3, "max": vec3},
    "mesh": {"vertices": st.lists(vec3, min_size=0, max_size=6),
             "faces": st.lists(st.lists(st.integers(-1, 6), min_size=2, max_size=4),
                               min_size=0, max_size=4),
             "normals": st.lists(vec3, max_size=6), "smooth": st.booleans()},
    "cylinder": {"base": vec3, "cap": vec3, "radius": st.floats(0.05, 2) | number,
                 "open": st.booleans()},
    "cone": {"base": vec3, "cap": vec3, "base_radius": st.floats(0, 2) | number,
             "cap_radius": st.floats(0, 2) | number, "open": st.booleans()},
    "disc": {"center": vec3, "normal": vec3, "radius": st.floats(0.05, 2) | number,
             "hole_radius": st.floats(0, 1) | number},
    "spheres": {"centers": st.lists(vec3, min_size=0, max_size=5),
                "radii": st.floats(0.05, 2) | st.lists(number, max_size=5),
                "materials": st.lists(names, max_size=5)},
}
TABLES = {
    "camera": {"position": vec3, "look_at": vec3, "up": vec3, "fov": number,
               "width": st.integers(-1, 10**12), "height": st.integers(-1, 10**12)},
    "render": {"max_depth": st.integers(-1, 100), "background": vec3, "ambient": vec3,
               "spp": st.integers(-1, 10**6), "aa": st.sampled_from(["none", "adaptive", "x"]),
               "aa_threshold": number, "weight_cutoff": unit | number, "cull": st.booleans()},
    "light": {"kind": st.sampled_from(["point", "directional", "spot"]), "position": vec3,
              "direction": vec3, "color": vec3,
              "falloff": st.sampled_from(["none", "inverse_square"])},
    "material": {"color": vec3, "pattern": st.sampled_from(["solid", "checker", "texture"]),
                 "scale": number, "ka": unit, "kd": unit, "ks": unit, "kr": unit, "kt": unit,
                 "ior": st.floats(0.5, 3) | number, "shininess": number,
                 "two_sided": st.booleans()},
    "transform": {"scale": number | vec3, "rotate": vec3, "translate": vec3},
}


@st.composite
def table(draw, fields: dict, extra=True) -> dict:
    d = {k: draw(maybe(s)) for k, s in fields.items() if draw(st.booleans())}
    if extra and draw(st.integers(0, 12)) == 0:
        d[draw(st.text(max_size=5))] = draw(anything)
    return d


@st.composite
def scene_object(draw) -> dict:
    kind = draw(st.sampled_from(list(OBJECTS)) | st.just("teapot"))
    d = {"kind": kind, **draw(table(OBJECTS.get(kind, {})))}
    if draw(st.integers(0, 3)) == 0:
        d["material"] = draw(maybe(names))
    if draw(st.integers(0, 5)) == 0:
        d["transform"] = draw(maybe(table(TABLES["transform"])))
    if draw(st.integers(0, 20)) == 0:
        d.pop("kind")
    return d


def as_arrays(v):
    """Lists of numbers -> NumPy arrays where NumPy takes them (the dict API's users)."""
    if isinstance(v, dict):
        return {k: as_arrays(x) for k, x in v.items()}
    if isinstance(v, list) and v and all(isinstance(x, (list, int, float)) for x in v):
        try:
            a = np.asarray(v)
            if a.dtype.kind in "if":
                return a
        except (ValueError, OverflowError):
            pass
    return [as_arrays(x) for x in v] if isinstance(v, list) else v


@st.composite
def scene_dict(draw) -> dict:
    d: dict = {}
    if draw(st.booleans()):
        d["camera"] = draw(maybe(table(TABLES["camera"])))
    if draw(st.booleans()):
        d["render"] = draw(maybe(table(TABLES["render"])))
    d["lights"] = draw(maybe(st.lists(table(TABLES["light"]), max_size=2)))
    d["materials"] = draw(maybe(st.dictionaries(st.sampled_from(["a", "b", "c"]),
                                                table(TABLES["material"]), max_size=2)))
    d["objects"] = draw(maybe(st.lists(scene_object(), max_size=4)))
    if draw(st.integers(0, 15)) == 0:
        d[draw(st.text(max_size=6))] = draw(anything)
    return d


# ---------------------------------------------------------------- dicts


@fuzz_settings(120)
@given(scene_dict(), st.booleans())
def test_dict_scenes_render_or_refuse(d, arrays):
    d = as_arrays(d) if arrays else d
    renders_or_refuses(lambda: scene_from_dict(d))


@fuzz_settings(60)
@given(anything)
def test_any_structure_renders_or_refuses(d):
    renders_or_refuses(lambda: scene_from_dict(d if isinstance(d, dict) else {"objects": d}))


@pytest.mark.parametrize("depth", [50, 5000])
def test_deep_nesting_is_an_error(depth):
    deep: list = []
    for _ in range(depth):
        deep = [deep]
    with pytest.raises(SceneError) as e:
        scene_from_dict({"objects": [{"kind": "mesh", "vertices": deep, "faces": deep}]})
    one_line(e.value)


# ---------------------------------------------------------------- files, through the CLI


def _to_toml(d) -> str | None:
    import rtoml

    try:
        return rtoml.dumps(d)
    except Exception:  # None, or values TOML has no spelling for
        return None


def _mutate(data: bytes, cut: float, flips: list[tuple[float, int]]) -> bytes:
    b = bytearray(data[:max(0, round(len(data) * cut))])
    for at, bit in flips:
        if b:
            b[min(len(b) - 1, int(at * len(b)))] ^= 1 << bit
    return bytes(b)


mutation = st.tuples(st.one_of(st.just(1.0), st.floats(0, 1)),
                     st.lists(st.tuples(st.floats(0, 1), st.integers(0, 7)), max_size=3))


def cli(path: Path, out: Path) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main(["render", str(path), "-o", str(out), "--width", "8", "--height", "6",
                   "--spp", "1", "--max-depth", "3", "--aa", "none", "--quiet"])
    return rc, err.getvalue()


@fuzz_settings(80)
@given(scene_dict(), st.sampled_from([".toml", ".json"]), mutation)
def test_scene_files_render_or_exit_2(d, suffix, mut):
    text = json.dumps(d) if suffix == ".json" else _to_toml(d)
    if text is None:
        text = "[camera]\nfov = 30\n"
    data = _mutate(text.encode(), *mut)
    with tempfile.TemporaryDirectory() as tmp:
        path, out = Path(tmp) / f"scene{suffix}", Path(tmp) / "out.png"
        path.write_bytes(data)
        rc, err = cli(path, out)
        assert rc in (0, 2), err
        lines = [x for x in err.splitlines() if not x.startswith("scanray: warning:")]
        if rc == 2:
            assert len(lines) == 1 and lines[0].startswith("scanray: error:"), err
            assert "Traceback" not in err and not out.exists()
        else:
            assert not lines and out.is_file(), err


def test_read_scene_file_names_the_parser_error(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[camera]\nfov = \n")
    with pytest.raises(SceneError, match=r"bad\.toml: invalid TOML: .*line 2") as e:
        read_scene_file(p)
    one_line(e.value)
