"""Expressions: POV-Ray's precedence, vectors, colours, dot access and the built-ins."""

import math

import pytest

from scanray.errors import SceneError


@pytest.mark.parametrize("expr, expected", [
    ("1 + 2 * 3", 7.0), ("(1 + 2) * 3", 9.0), ("2 - 3 - 4", -5.0), ("8 / 4 / 2", 1.0),
    ("-2 * -3", 6.0), ("- (1 + 1)", -2.0), ("+3", 3.0), ("10 - 2 * 3 + 1", 5.0),
    ("(1 < 2)", 1.0), ("(2 <= 1)", 0.0), ("(1 = 1)", 1.0), ("(1 != 1)", 0.0),
    ("(3 >= 3)", 1.0), ("(3 > 4)", 0.0),
    ("(1 | 0 & 0)", 1.0),  # & binds tighter than |
    ("((1 | 0) & 0)", 0.0),
    ("(!0)", 1.0), ("(!1 + 1)", 1.0),  # unary ! binds tighter than + (else 0)
    ("(1 + 1 = 2)", 1.0),  # comparison below arithmetic
    ("(0 ? 5 : 6)", 6.0), ("(1 < 2 ? 5 : 6)", 5.0), ("(1 ? 0 ? 1 : 2 : 3)", 2.0),
    ("(1 < 2 & 3 > 2)", 1.0),
])
def test_precedence(value, expr, expected):
    assert value(expr) == expected


def test_vectors_and_promotion(value):
    assert value("<1, 2, 3> * 2") == (2.0, 4.0, 6.0)
    assert value("<1, 2, 3> + 1") == (2.0, 3.0, 4.0)
    assert value("<1 2 3>") == (1.0, 2.0, 3.0)  # commas left out
    assert value("<1, 2> + <1, 1, 1>") == (2.0, 3.0, 1.0)  # the shorter one padded
    assert value("x + 2 * y - z") == (1.0, 2.0, -1.0)
    assert value("<1, 2, 3, 4, 5>") == (1.0, 2.0, 3.0, 4.0, 5.0)
    assert value("<-1, -2>") == (-1.0, -2.0)


def test_dot_access(value):
    assert value("V.y + V.z", "#declare V = <1, 2, 3>;") == 5.0
    assert value("C.red + C.transmit", "#declare C = rgbt <0.25, 0.5, 0.75, 0.125>;") == 0.375
    with pytest.raises(SceneError, match="needs a vector"):
        value("F.x", '#declare F = "text";')


def test_colours(value):
    assert value("rgb <1, 0.5, 0>") == (1.0, 0.5, 0.0, 0.0, 0.0)
    assert value("rgb 0.25") == (0.25, 0.25, 0.25, 0.0, 0.0)
    assert value("rgbf <1, 1, 1, 0.5>") == (1.0, 1.0, 1.0, 0.5, 0.0)
    assert value("rgbt <1, 1, 1, 0.5>") == (1.0, 1.0, 1.0, 0.0, 0.5)
    assert value("rgbft <1, 1, 1, 0.2, 0.3>") == (1.0, 1.0, 1.0, 0.2, 0.3)
    assert value("color red 1 green 0.5") == (1.0, 0.5, 0.0, 0.0, 0.0)
    assert value("color rgb <0.5, 0.5, 0.75> * 2") == (1.0, 1.0, 1.5, 0.0, 0.0)
    assert value("colour White transmit 0.5", "#declare White = rgb 1;") == \
        (1.0, 1.0, 1.0, 0.0, 0.5)


@pytest.mark.parametrize("expr, expected", [
    ("sin(pi / 2)", 1.0), ("cos(0)", 1.0), ("tan(0)", 0.0), ("asin(1)", math.pi / 2),
    ("acos(1)", 0.0), ("atan(1)", math.pi / 4), ("atan2(1, 1)", math.pi / 4),
    ("sqrt(16)", 4.0), ("pow(2, 10)", 1024.0), ("exp(0)", 1.0), ("log(1000)", 3.0),
    ("ln(exp(2))", 2.0), ("abs(-3)", 3.0), ("min(3, 1, 2)", 1.0), ("max(3, 1, 2)", 3.0),
    ("mod(7, 3)", 1.0), ("mod(-7, 3)", -1.0), ("int(-2.5)", -2.0), ("floor(-2.5)", -3.0),
    ("ceil(2.1)", 3.0), ("div(7, 2)", 3.0), ("div(-7, 2)", -3.0),
    ("select(-1, 10, 20)", 10.0), ("select(1, 10, 20)", 20.0), ("select(0, 1, 2, 3)", 2.0),
    ("radians(180)", math.pi), ("degrees(pi)", 180.0), ("vlength(<3, 4, 0>)", 5.0),
    ("vdot(<1, 2, 3>, <4, 5, 6>)", 32.0), ("strlen(\"abc\")", 3.0),
    ("true + yes + on", 3.0), ("false + no + off", 0.0), ("image_width", 320.0),
    ("image_height", 240.0), ("clock", 0.0), ("frame_number", 0.0),
])
def test_builtin_floats(value, expr, expected):
    assert value(expr) == pytest.approx(expected, abs=1e-12)


def test_builtin_vectors_and_strings(value):
    assert value("vcross(x, y)") == (0.0, 0.0, 1.0)
    assert value("vnormalize(<3, 0, 4>)") == pytest.approx((0.6, 0.0, 0.8))
    assert value("vrotate(x, <0, 0, 90>)") == pytest.approx((0.0, 1.0, 0.0), abs=1e-12)
    assert value("vrotate(z, <0, 90, 0>)") == pytest.approx((1.0, 0.0, 0.0), abs=1e-12)
    # vaxis_rotate agrees with rotate about the axes
    assert value("vaxis_rotate(<1, 2, 3>, y, 30)") == \
        pytest.approx(value("vrotate(<1, 2, 3>, <0, 30, 0>)"))
    assert value('concat("a", str(1.5, 0, 2), "b")') == "a1.50b"
    assert value('str(7, -4, 0)') == "0007"
    assert value('substr("hello", 2, 3)') == "ell"


def test_rand_follows_povray_sequence(value):
    # POV-Ray 3.7.0.10 prints 0.953932880646 for #debug str(rand(seed(7)), 0, 12)
    assert value("rand(S)", "#declare S = seed(7);") == pytest.approx(0.953932880646, abs=1e-12)
    r = value("<rand(S), rand(S), rand(T)>", "#declare S = seed(42); #declare T = seed(7);")
    assert r[0] != r[1] and r[2] == pytest.approx(0.953932880646, abs=1e-12)  # own streams
    assert all(0.0 <= v <= 1.0 for v in r)


def test_expression_errors(value):
    with pytest.raises(SceneError, match="undeclared identifier 'Nope'"):
        value("Nope + 1")
    with pytest.raises(SceneError, match="division by zero"):
        value("1 / 0")
    with pytest.raises(SceneError, match=r"scene.pov:2:\d+: .*sqrt\(\)"):
        value("sqrt(-1)")
    with pytest.raises(SceneError, match="expected an expression"):
        value("*")


def test_povray_leniencies(value):
    assert value("(0 < 5 < 360)") == 1.0  # ((0 < 5) < 360), left to right
    assert value("F.x + F.y", "#declare F = 2;") == 4.0  # a float promoted to a vector
