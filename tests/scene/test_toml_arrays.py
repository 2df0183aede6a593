"""Long arrays of numbers in TOML scenes, read by scene/toml_arrays.py: every value equals
what tomllib reads from the same text, bit for bit and dtype for dtype; whatever the kernel
does not take, or a placeholder that does not come back as a value, leaves the file to the
parser; the loader's messages still name the element."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: the loader's fallback parser, a dependency there
    import tomli as tomllib

from toml_numbers import float_token, int_token

from scanray.errors import SceneError
from scanray.scene import toml_arrays as ta
from scanray.scene.load import MIN_TOML_ARRAYS_BYTES, load_scene, parse_toml


def _same(got, want) -> None:
    """``got`` (an array, or what the parser gave) holds exactly ``want``'s numbers."""
    w = np.asarray(want)
    g = np.asarray(got)
    assert g.dtype == w.dtype and g.shape == w.shape
    if w.dtype.kind == "f":  # bits: -0.0 and 0.0 differ
        assert (g.view(np.int64) == w.view(np.int64)).all()
    else:
        assert (g == w).all()


def _parse(text: str) -> dict:
    return ta.parse(text, tomllib.loads, min_bytes=0)


_sep = st.sampled_from([", ", ",", " , ", ",\n  ", ",\r\n", "\t,\t"])


@st.composite
def _array_text(draw) -> tuple[str, bool]:
    """(the text of an array of numbers, whether it is nested)."""
    token = draw(st.sampled_from(["float", "int", "mixed"]))
    tok = {"float": float_token(), "int": int_token,
           "mixed": st.one_of(float_token(), int_token)}[token]
    sep, trail = draw(_sep), draw(st.sampled_from(["", ",", ", ", ",\n"]))
    nested = draw(st.booleans())
    if not nested:
        vals = draw(st.lists(tok, min_size=1, max_size=30))
        return "[" + sep.join(vals) + trail + "]", False
    cols = draw(st.integers(1, 4))
    rows = draw(st.lists(st.lists(tok, min_size=cols, max_size=cols), min_size=1, max_size=12))
    inner = ["[" + sep.join(r) + draw(st.sampled_from(["", ","])) + "]" for r in rows]
    return "[" + draw(st.sampled_from(["", "\n", " "])) + sep.join(inner) + trail + "]", True


@settings(max_examples=300, deadline=None)
@given(_array_text())
def test_arrays_read_as_tomllib_reads_them(case):
    body, _ = case
    text = f'title = "t"\n[objects]\nkind = "spheres"\nvalues = {body}\nafter = 1\n'
    want = tomllib.loads(text)
    a, end = ta.read_array(body.encode(), 0)  # the kernel, on its own
    assert end == len(body)
    _same(a, want["objects"]["values"])
    got = _parse(text)  # and in a file
    assert isinstance(got["objects"]["values"], np.ndarray)
    _same(got["objects"]["values"], want["objects"]["values"])
    assert got["objects"]["after"] == 1 and got["title"] == "t"


def test_the_fast_path_and_pythons_float_agree_on_hard_cases():
    rng = np.random.default_rng(3)
    xs = np.concatenate([rng.standard_normal(2000) * 10.0 ** rng.integers(-30, 30, 2000),
                         rng.uniform(0, 1, 2000), [2.0 ** 53 - 1, 2.0 ** 53 + 2, 1e-22, 1e22]])
    toks = [repr(float(x)) for x in xs] + [f"{x:.15g}" for x in xs] + \
        ["123456789012345678.5", "0.000000000000000000000000123", "1e-400", "1e400",
         "4.9406564584124654e-324", "179769313486231570000000000000000000000000000000.0",
         "-0.0", "0e99", "1E+2", "3.0000000000000000000000001"]
    toks = [t if any(c in t for c in ".eE") else t + ".0" for t in toks]
    text = "x = [" + ", ".join(toks) + "]\n"
    got = _parse(text)["x"]
    assert isinstance(got, np.ndarray)
    _same(got, [float(t) for t in toks])


@pytest.mark.parametrize("body", [
    "[1, 2, 3]", "[-0, +7, 0]", "[[1, 2], [3, 4]]", "[1, 2.5]", "[[1, 2.0], [3, 4]]",
    "[1.0,]", "[\n  [1, 2, 3],\n  [4, 5, 6],\n]", "[0.5 , 1e5 ,2E-3]"])
def test_small_cases(body):
    a, end = ta.read_array(body.encode(), 0)
    assert end == len(body)
    _same(a, tomllib.loads(f"x = {body}\n")["x"])


@pytest.mark.parametrize("body", [
    "[1_000, 2]", "[inf, 1.0]", "[nan]", "[1.0, # a comment\n 2.0]", "[[1, 2], [3]]",
    "[[1, 2], 3]", "[[[1]]]", "[1, 'a']", "[true]", "[]", "[[]]", "[1, 12345678901234567890]",
    "[0x10, 1]", "[-9223372036854775808]"])
def test_what_the_kernel_does_not_take_is_the_parsers(body):
    assert ta.read_array(body.encode(), 0)[0] is None
    text = f"x = {body}\n"
    try:
        want = tomllib.loads(text)
    except ValueError:
        with pytest.raises(ValueError):
            _parse(text)
        return
    got = _parse(text)
    assert not isinstance(got["x"], np.ndarray) and repr(got) == repr(want)  # nan != nan


@pytest.mark.parametrize("body", ["[012, 1]", "[.5, 1]", "[1., 2]", "[1e, 2]", "[1.5.2]",
                                  "[1-2]", "[1 2]", "[1,, 2]", "[--1]", "[1e+]"])
def test_invalid_numbers_get_the_parsers_error(body):
    assert ta.read_array(body.encode(), 0)[0] is None
    text = f"x = {body}\n"
    with pytest.raises(ValueError) as want:
        tomllib.loads(text)
    with pytest.raises(ValueError) as got:
        _parse(text)
    assert str(got.value) == str(want.value)


def test_a_placeholder_that_does_not_come_back_leaves_the_file_to_the_parser(monkeypatch):
    xs = "[" + ", ".join(["1.5"] * 40) + "]"
    inside = f's = """\nx = {xs}\n"""\n'  # looks like a value, is a string's text
    literal = f"s = '''\nx = {xs}\n'''\n"
    parsed = []
    monkeypatch.setattr(ta, "read_array", lambda b, i, f=ta.read_array: parsed.append(i)
                        or f(b, i))
    for text in (inside, literal, inside + f"y = {xs}\n"):
        assert _parse(text) == tomllib.loads(text)
    assert len(parsed) == 4  # each was read, and put back as text
    got = _parse(inside + f"y = {xs}\n")
    assert got["s"] == f"x = {xs}\n" and got["y"] == [1.5] * 40


def test_a_file_the_parser_refuses_is_refused_as_written():
    xs = "[" + ", ".join(["1.5"] * 40) + "]"
    text = f"x = {xs}\nx = {xs}\n"  # a key defined twice
    with pytest.raises(ValueError) as want:
        tomllib.loads(text)
    with pytest.raises(ValueError) as got:
        _parse(text)
    assert str(got.value) == str(want.value)


def test_short_arrays_and_short_files_stay_with_the_parser():
    text = "x = [1.0, 2.0]\n" + "y = [" + ", ".join(["0.5"] * 5000) + "]\n"
    got = ta.parse(text, tomllib.loads)  # the default minimum length
    assert isinstance(got["x"], list) and isinstance(got["y"], np.ndarray)
    assert isinstance(parse_toml(text, "t.toml")["y"], list)  # under MIN_TOML_ARRAYS_BYTES


def _big_scene(tmp_path, radii: list[str]) -> str:
    n = len(radii)
    rng = np.random.default_rng(5)
    c = rng.uniform(-3, 3, (n, 3)).round(6)
    text = ("[camera]\nposition = [0.0, 2.0, -8.0]\nlook_at = [0.0, 0.0, 0.0]\n"
            "width = 16\nheight = 12\n\n[[lights]]\nposition = [0.0, 9.0, 0.0]\n\n"
            "[[objects]]\nkind = \"spheres\"\ncenters = ["
            + ", ".join(f"[{x!r}, {y!r}, {z!r}]" for x, y, z in c.tolist())
            + "]\nradii = [" + ", ".join(radii) + "]\n")
    assert len(text) >= MIN_TOML_ARRAYS_BYTES
    p = tmp_path / "big.toml"
    p.write_text(text)
    return str(p)


def test_a_big_scene_loads_as_the_parser_would_read_it(tmp_path, monkeypatch):
    n = 12_000
    path = _big_scene(tmp_path, ["0.01"] * n)
    read = []
    monkeypatch.setattr(ta, "read_array", lambda b, i, f=ta.read_array: read.append(f(b, i))
                        or read[-1])
    sc = load_scene(path)
    assert [a.shape for a, _ in read] == [(n, 3), (n,)]
    want = tomllib.loads(open(path).read())["objects"][0]
    _same(sc.objects[0].centers, want["centers"])
    _same(sc.objects[0].radii, want["radii"])
    radii = ["0.01"] * n
    radii[10041] = "-0.5"
    with pytest.raises(SceneError, match=r"objects\[0\]\.radii\[10041\]: must be > 0"):
        load_scene(_big_scene(tmp_path, radii))


@pytest.mark.parametrize("newline", ["\n", "\r\n"])
def test_every_array_of_a_file_is_found(newline):
    lines = ["a = [1.0, 2.0]", "  b-2 = [[1, 2], [3, 4]]", "c_3=[", "  [0.5, 1.5],",
             "  [2.5, 3.5]", "]", "d = [7]", "[t]", "\te = [1e3, 2e3]  ", "s = 'x = [1]'",
             "# f = [1.0]", "g = {h = [1.0]}", "i.j = [1.0]"]
    text = newline.join(lines) + newline
    got, want = _parse(text), tomllib.loads(text)
    for k in ("a", "b-2", "c_3", "d"):
        assert isinstance(got[k], np.ndarray)
        _same(got[k], want[k])
    assert isinstance(got["t"]["e"], np.ndarray)
    _same(got["t"]["e"], want["t"]["e"])
    for_parser = {k: v for k, v in got["t"].items() if k != "e"}  # not a bare key's line
    assert for_parser == {k: v for k, v in want["t"].items() if k != "e"}
