"""POV-Ray's lexical rules: nesting comments, strings, directives, case-sensitive words."""

import pytest

from scanray.errors import SceneError
from scanray.scene.pov.lexer import T_DIR, T_EOF, T_NAME, T_NUM, T_OP, T_STR, tokenize


def kinds(text):
    return [(t[0], t[1]) for t in tokenize(text, "t.pov")[:-1]]


def test_comments_nest_and_keep_positions():
    text = "a /* one /* two */ still */ b // line\n  c"
    toks = tokenize(text, "t.pov")
    assert [t[1] for t in toks[:-1]] == ["a", "b", "c"]
    assert toks[2][2:] == (2, 3)  # line 2, column 3 survives the comment blanking
    assert toks[-1][0] == T_EOF


def test_comment_markers_inside_strings_are_text():
    assert kinds('"/* not a comment */" x') == [(T_STR, "/* not a comment */"), (T_NAME, "x")]


def test_unclosed_comment_names_its_line():
    with pytest.raises(SceneError, match=r"t.pov:2:1: .*never closed"):
        tokenize("x\n/* open /* */", "t.pov")


def test_numbers_strings_ops_directives():
    toks = kinds('#declare A=1.5e2; # if <.5,2.> "a\\"b\\n" <= != >=')
    assert toks == [(T_DIR, "declare"), (T_NAME, "A"), (T_OP, "="), (T_NUM, 150.0),
                    (T_OP, ";"), (T_DIR, "if"), (T_OP, "<"), (T_NUM, 0.5), (T_OP, ","),
                    (T_NUM, 2.0), (T_OP, ">"), (T_STR, 'a"b\n'), (T_OP, "<="), (T_OP, "!="),
                    (T_OP, ">=")]


def test_bad_character_is_located():
    with pytest.raises(SceneError, match=r"t.pov:1:3: unexpected character '@'"):
        tokenize("a @", "t.pov")


def test_keywords_are_case_sensitive(run_pov):
    sp = run_pov("#declare Sphere = 2; #declare SPHERE = Sphere * 3;")
    assert sp.lookup("SPHERE") == 6.0
    with pytest.raises(SceneError, match="reserved word"):
        run_pov("#declare sphere = 2;")
