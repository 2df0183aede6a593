"""Runs of plain sphere tables in big TOML scenes, read as columns by scene/toml_tables.py:
each run, spelled back out as tables, equals what tomllib reads from the same text, number
for number and bit for bit; the rest of the file is the parser's; whatever the kernel does
not take, or a placeholder that does not come back as told, leaves the file to the parser;
the loader makes the same scene, and its messages name the same table."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: the loader's fallback parser
    import tomli as tomllib


from toml_numbers import float_token, int_token

from scanray.errors import SceneError
from scanray.scene import toml_tables as tt
from scanray.scene.load import MIN_TOML_ARRAYS_BYTES, load_scene, parse_toml
from scanray.scene.sphere_run import SphereRun


@pytest.fixture(autouse=True)
def _short_runs(monkeypatch):
    monkeypatch.setattr(tt, "MIN_RUN", 2)


def _spelled(objs: list) -> list:
    """``objects`` with each run spelled out as the tables it stands for; numbers as
    float64 bits (a run holds every number as a float)."""
    out = []
    for x in objs:
        if type(x) is not SphereRun:
            out.append(x)
            continue
        for k in range(len(x)):
            d = {"kind": "sphere"}
            if x.has_center[k]:
                d["center"] = list(x.centers[k])
            if x.has_radius[k]:
                d["radius"] = x.radii[k]
            if x.index[k] >= 0:
                d["material"] = x.palette[x.index[k]]
            out.append(d)
    return out


def _bits(o):
    """Numbers as their float64 bits, recursively (ints too: a run reads them as floats)."""
    if isinstance(o, dict):
        return {k: _bits(v) for k, v in o.items()}
    if isinstance(o, list):
        return [_bits(v) for v in o]
    if isinstance(o, (int, float, np.floating)) and not isinstance(o, bool):
        return int(np.float64(o).view(np.int64))
    return o


def _parse(text: str) -> dict:
    return tt.parse(text, tomllib.loads)


def _same_as_tomllib(text: str) -> dict:
    """_parse(text), checked against tomllib's reading (or its error, when it refuses)."""
    try:
        want = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        with pytest.raises(tomllib.TOMLDecodeError) as got_error:
            _parse(text)
        assert str(got_error.value) == str(e)
        return {"objects": None}
    got = _parse(text)
    objs = got.pop("objects", None)
    want_objs = want.pop("objects", None)
    assert got == want
    assert (objs is None) == (want_objs is None)
    if objs is not None:
        assert _bits(_spelled(objs)) == _bits(want_objs)
    return {"objects": objs}


_number = st.one_of(float_token(), int_token)
_blank = st.sampled_from(["", " ", "\t", "  "])
_comment = st.sampled_from(["", " # a comment", "# x [[objects]] = 1", " #\t\u00e9"])
_name = st.text(st.characters(min_codepoint=32, max_codepoint=126,
                              blacklist_characters="\"'\\"), max_size=8)


@st.composite
def _sphere_table(draw, nl: str) -> str:
    """A ``[[objects]]`` table of kind sphere, its other keys in any order, any present."""
    lines = ["kind = " + draw(st.sampled_from(['"sphere"', "'sphere'"]))]
    if draw(st.booleans()):
        x, y, z = (draw(_number) for _ in range(3))
        sep = draw(st.sampled_from([", ", ",", " ,\t"]))
        trail = draw(st.sampled_from(["", ",", ", "]))
        lines.append(f"center = [{x}{sep}{y}{sep}{z}{trail}]")
    if draw(st.booleans()):
        lines.append(f"radius = {draw(_number)}")
    if draw(st.booleans()):
        q = draw(st.sampled_from(['"', "'"]))
        lines.append(f"material = {q}{draw(_name)}{q}")
    lines = draw(st.permutations(lines))
    body = [f"{draw(_blank)}{ln.replace(' = ', draw(st.sampled_from([' = ', '=', ' =  '])))}"
            f"{draw(_comment)}" for ln in lines]
    if draw(st.booleans()):
        body.insert(draw(st.integers(0, len(body))), draw(st.sampled_from(["", "# note", "  "])))
    return nl.join([f"{draw(_blank)}[[objects]]{draw(_comment)}", *body]) + nl


# tables the kernel leaves to the parser, which cut a run
_OTHER = ['[[objects]]\nkind = "sphere"\nname = "x"\n',
          '[[objects]]\nkind = "plane"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n',
          '[[objects]]\nkind = "sphere"\nradius = 1_000\n',
          '[[objects]]\nkind = "sphere"\nmaterial = "a\\tb"\n',
          '[[objects]]\nkind = "sphere"\ncenter = [\n  1, 2, 3]\n',
          '[[objects]]\nkind = "sphere"\n[objects.transform]\nscale = 2.0\n',
          '[materials.m]\ncolor = [1, 0, 0]\n']


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_runs_read_as_tomllib_reads_them(data):
    nl = data.draw(st.sampled_from(["\n", "\r\n"]))
    parts = ['title = "spheres"\n'.replace("\n", nl)]
    for _ in range(data.draw(st.integers(1, 4))):
        parts += [data.draw(_sphere_table(nl)) for _ in range(data.draw(st.integers(0, 5)))]
        if data.draw(st.booleans()):
            parts.append(data.draw(st.sampled_from(_OTHER)).replace("\n", nl))
    _same_as_tomllib("".join(parts))


def _run_file(n: int, edits: dict[int, str] | None = None) -> str:
    """n plain sphere tables after a camera table, table i replaced by edits[i]."""
    tables = [f'[[objects]]\nkind = "sphere"\ncenter = [{i}.5, 0.25, -1e-3]\nradius = 0.{i + 1}\n'
              f'material = "m{i % 3}"\n' for i in range(n)]
    for i, text in (edits or {}).items():
        tables[i] = text
    return "[camera]\nfov = 40.0\n\n" + "".join(tables)


def test_a_run_is_one_entry_of_columns():
    d = _same_as_tomllib(_run_file(6))
    (run,) = d["objects"]
    assert type(run) is SphereRun and len(run) == 6
    assert run.palette == ["m0", "m1", "m2"]
    assert run.index.tolist() == [0, 1, 2, 0, 1, 2]
    assert run.radii.tolist() == [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]


def test_a_table_the_kernel_does_not_take_cuts_the_run():
    text = _run_file(7, {3: '[[objects]]\nkind = "sphere"\nname = "odd"\nradius = 2\n'})
    objs = _same_as_tomllib(text)["objects"]
    assert [type(x).__name__ for x in objs] == ["SphereRun", "dict", "SphereRun"]
    assert [len(objs[0]), len(objs[2])] == [3, 3]


def test_many_distinct_material_names_are_numbered_in_python(monkeypatch):
    monkeypatch.setattr(tt, "MAX_NAMES", 2)
    (run,) = _same_as_tomllib(_run_file(5))["objects"]
    assert [run.palette[i] for i in run.index] == ["m0", "m1", "m2", "m0", "m1"]


@pytest.mark.parametrize("text", [
    # a run inside a multi-line string: the placeholder lands in the string
    'notes = """\n' + _run_file(3) + '"""\n',
    "notes = '''\n" + _run_file(3) + "'''\n",
    # a sub-table after a run would attach to its placeholder
    _run_file(3) + "[objects.transform]\nscale = 2.0\n",
    _run_file(3) + "[[objects.children]]\nkind = \"sphere\"\n",
    # objects is not an array of tables
    "objects = 1\n" + _run_file(3),
])
def test_a_placeholder_that_does_not_come_back_leaves_the_file_to_the_parser(text):
    objs = _same_as_tomllib(text)["objects"]
    assert not any(type(x) is SphereRun for x in objs or [])


def test_a_key_written_twice_gets_the_parsers_error():
    text = _run_file(4, {2: '[[objects]]\nkind = "sphere"\nradius = 1\nradius = 2\n'})
    with pytest.raises(tomllib.TOMLDecodeError) as got:
        _parse(text)
    with pytest.raises(tomllib.TOMLDecodeError) as want:
        tomllib.loads(text)
    assert str(got.value) == str(want.value)


def _big_file(tmp_path, n: int, bad: dict[int, str] | None = None) -> str:
    """A scene file of n plain sphere tables (>= MIN_TOML_ARRAYS_BYTES), the radius and
    material lines of table i replaced by bad[i]; then one table after them."""
    lines = ["[camera]\nposition = [0, 2, -8]\nlook_at = [0, 0, 0]\nwidth = 8\nheight = 6\n",
             "[[lights]]\nkind = \"point\"\nposition = [0, 5, -5]\n",
             "[materials.red]\ncolor = [0.9, 0.1, 0.1]\n"]
    for i in range(n):
        rest = (bad or {}).get(i, f"radius = {0.01 + i * 1e-6!r}\n"
                                  f'material = "{"red" if i % 2 else "default"}"')
        lines.append(f'[[objects]]\nkind = "sphere"\ncenter = [{i * 0.001!r}, 0.5, '
                     f"{-i * 0.002!r}]\n{rest}\n")
    lines.append('[[objects]]\nkind = "plane"\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n')
    p = tmp_path / "big.toml"
    p.write_text("".join(lines))
    assert p.stat().st_size >= MIN_TOML_ARRAYS_BYTES
    return str(p)


def test_a_big_scene_loads_as_the_parser_would_read_it(tmp_path):
    path = _big_file(tmp_path, 3000)
    d = parse_toml(open(path).read(), path, sphere_runs=True)
    assert [type(x).__name__ for x in d["objects"]] == ["SphereRun", "dict"]
    sc = load_scene(path)
    from scanray.scene.load import scene_from_dict

    want = scene_from_dict(tomllib.loads(open(path).read()), source=path)
    assert sc.objects == want.objects and len(sc.objects) == 3001


#: after the run: a mesh with normals (a row of S_OBJ_ATTR), a named sphere, then a run
#: whose tables name no material
_AFTER = """
[[objects]]
kind = "mesh"
vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
faces = [[0, 1, 2]]
normals = [[0, 0, 1], [0, 0, 1], [0, 0, 1]]

[[objects]]
kind = "sphere"
name = "ball"
center = [0, 1, 0]
radius = 0.5
""" + "".join(f'[[objects]]\nkind = "sphere"\ncenter = [{k}, 2, 0]\n' for k in range(5))


def test_a_compact_load_packs_the_same_scene(tmp_path):
    path = _big_file(tmp_path, 3000)
    with open(path, "a") as f:
        f.write(_AFTER)
    from scanray.scene.model import Spheres
    from scanray.scene.pack import pack

    plain = load_scene(path)
    sc = load_scene(path, compact=True)
    kinds = [type(o).__name__ for o in sc.objects]
    assert kinds == ["Spheres", "Plane", "Mesh", "Sphere", "Spheres"], kinds
    assert all(o.separate for o in sc.objects if isinstance(o, Spheres))
    assert len(plain.objects) == 3000 + 3 + 5
    a, b = pack(plain), pack(sc)
    assert a.object_names == b.object_names and a.material_names == b.material_names
    assert b.object_names[2999:3003] == ["sphere[2999]", "plane[3000]", "mesh[3001]", "ball"]
    for x, y in zip(a.arrays, b.arrays, strict=True):
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y)
        else:
            assert x == y


@pytest.mark.parametrize("compact", [False, True])
@pytest.mark.parametrize("lines, message", [
    ("radius = -1.0", r"objects\[2041\]\.radius: must be > 0"),
    ("radius = 1e400", r"line 10219|objects\[2041\]\.radius"),  # rtoml refuses it
    ('radius = 1.0\nmaterial = "nowhere"', r"objects\[2041\]\.material"),
])
def test_a_bad_sphere_in_a_run_is_named_as_before(tmp_path, monkeypatch, lines, message,
                                                   compact):
    path = _big_file(tmp_path, 3000, {2041: lines})
    with pytest.raises(SceneError, match=message) as got:
        load_scene(path, compact=compact)
    monkeypatch.setattr(tt, "MIN_RUN", 10 ** 9)  # no runs: the tables as the parser reads them
    with pytest.raises(SceneError) as want:
        load_scene(path)
    assert str(got.value) == str(want.value)


def test_an_object_after_a_run_is_named_by_its_place_in_the_file(tmp_path):
    path = _big_file(tmp_path, 3000)
    text = open(path).read().replace('kind = "plane"', 'kind = "plane"\ncolour = 1')
    open(path, "w").write(text)
    with pytest.raises(SceneError, match=r"objects\[3000\]"):
        load_scene(path)
