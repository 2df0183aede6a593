"""Bad input: one line naming file:line:column and what was expected, exit code 2;
unsupported features: one warning each (file:line), or exit code 2 under --strict."""

import pytest

from scanray.cli import main

CAM = "camera { location <0, 0, -5> look_at 0 }\n"


def _cli(tmp_path, capsys, text, *extra):
    p = tmp_path / "s.pov"
    p.write_text(text)
    code = main(["info", str(p), *extra])
    return code, capsys.readouterr().err


@pytest.mark.parametrize("text, where, what", [
    ("sphere { <0, 0, 0> 1 ", "s.pov:1:22", "end of file"),
    ("#declare A = ;", "s.pov:1:14", "expected an expression"),
    ("sphere { 0, 1 }\nbox { 0, 1 wobble 3 }", "s.pov:2:12", "expected an object modifier"),
    ("#declare V = <1, 2;", "s.pov:1:19", "expected"),
    ("#if (1)\n sphere { 0, 1 }\n", "s.pov", "never closed"),
    ("#declare X = Undeclared + 1;", "s.pov:1:14", "undeclared identifier"),
])
def test_syntax_errors_are_one_line_with_exit_code_2(tmp_path, capsys, text, where, what):
    code, err = _cli(tmp_path, capsys, text)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err
    assert where in lines[0] and what in lines[0]


def test_unsupported_features_warn_once_each_and_render(tmp_path, capsys):
    text = CAM + ("#declare Unused = torus { 1, 0.2 }\n"  # declared, never placed: silent
                  "torus { 1, 0.2 }\n"
                  "sphere { 0, 1 pigment { marble } normal { bumps 0.5 } }\n"
                  "difference { box { -1, 1 } sphere { 0, 1.2 } }\n")
    code, err = _cli(tmp_path, capsys, text)
    assert code == 0
    warn = [ln for ln in err.splitlines() if "warning" in ln]
    assert any("s.pov:3:" in ln and "'torus'" in ln for ln in warn)
    assert any("s.pov:4:" in ln and "pigment marble" in ln for ln in warn)
    assert any("s.pov:4:" in ln and "'normal'" in ln for ln in warn)
    assert any("s.pov:5:" in ln and "difference" in ln for ln in warn)
    assert not any("s.pov:2:" in ln for ln in warn)
    assert len(warn) == len(set(warn))


def test_strict_stops_at_the_first_unsupported_feature(tmp_path, capsys):
    code, err = _cli(tmp_path, capsys, CAM + "sphere { 0, 1 }\ntorus { 1, 0.2 }\n",
                     "--strict")
    assert code == 2 and "s.pov:3:1" in err and "torus" in err and "--strict" in err
    assert len(err.strip().splitlines()) == 1


def test_include_path_flag(tmp_path, capsys):
    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "mine.inc").write_text("#declare R = 0.5;")
    code, err = _cli(tmp_path, capsys, CAM + '#include "mine.inc" sphere { 0, R }',
                     "--include-path", str(lib))
    assert code == 0, err
    code, err = _cli(tmp_path, capsys, CAM + '#include "mine.inc" sphere { 0, R }')
    assert code == 2 and "mine.inc" in err and "not found" in err


def test_the_rasteriser_refuses_an_orthographic_camera(tmp_path, capsys):
    p = tmp_path / "o.pov"
    p.write_text("camera { orthographic location <0, 0, -5> look_at 0 } sphere { 0, 1 }")
    code = main(["render", str(p), "--renderer", "raster", "-o", str(tmp_path / "o.png"),
                 "--width", "16", "--height", "12"])
    assert code == 2 and "perspective cameras only" in capsys.readouterr().err
