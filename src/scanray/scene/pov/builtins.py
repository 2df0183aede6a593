"""POV-Ray's built-in constants and float/vector/string functions (reference 3.3.1.5-3.3.1.8).

``rand``/``seed`` follow POV-Ray's own generator (core/math/randomsequence.cpp):
``state = state * 1812433253 + 12345 (mod 2^32)``, ``rand = state / (2^32 - 1)``, so a scene
scattering objects with ``rand(seed(42))`` gets the same layout as in POV-Ray.
"""

from __future__ import annotations

import math

import numpy as np

from scanray.errors import SceneError

EPSILON = 1e-10  # POV-Ray's equality tolerance for = and != on floats


def rotation(deg: tuple) -> np.ndarray:
    """3x3 matrix of POV-Ray's ``rotate <a, b, c>``: about x, then y, then z, in degrees."""
    ax, ay, az = (math.radians(float(a)) for a in deg[:3])
    cx, sx, cy, sy, cz, sz = (math.cos(ax), math.sin(ax), math.cos(ay), math.sin(ay),
                              math.cos(az), math.sin(az))
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def axis_rotation(axis: tuple, deg: float) -> np.ndarray:
    """3x3 rotation about ``axis`` by ``deg`` (Rodrigues), agreeing with ``rotation`` on x, y, z."""
    a = np.asarray(axis[:3], dtype=float)
    n = np.linalg.norm(a)
    if n == 0:
        raise ValueError("zero rotation axis")
    kx, ky, kz = a / n
    k = np.array([[0, -kz, ky], [kz, 0, -kx], [-ky, kx, 0]])
    th = math.radians(deg)
    return np.eye(3) + math.sin(th) * k + (1 - math.cos(th)) * (k @ k)


class Random:
    """POV-Ray's random streams: ``seed(n)`` opens one, ``rand(stream)`` draws from it."""

    def __init__(self):
        self.state: list[int] = []

    def seed(self, n: float) -> float:
        self.state.append(int(n) & 0xFFFFFFFF)
        return float(len(self.state) - 1)

    def rand(self, i: float) -> float:
        k = int(i)
        if not 0 <= k < len(self.state):
            raise ValueError("illegal random number generator (use seed() first)")
        s = (self.state[k] * 1812433253 + 12345) & 0xFFFFFFFF
        self.state[k] = s
        return s / 0xFFFFFFFF


def _vec3(v, name):
    if isinstance(v, (int, float)):
        return (float(v),) * 3
    if isinstance(v, tuple):
        return tuple(v[:3]) + (0.0,) * (3 - len(v[:3]))
    raise ValueError(f"{name}: expected a vector")


def _f(v, name):
    if isinstance(v, (int, float)):
        return float(v)
    raise ValueError(f"{name}: expected a float, got {describe(v)}")


def _s(v, name):
    if isinstance(v, str):
        return v
    raise ValueError(f"{name}: expected a string, got {describe(v)}")


def describe(v) -> str:
    if isinstance(v, float):
        return "a float"
    if isinstance(v, tuple):
        return f"a {len(v)}-component vector"
    if isinstance(v, str):
        return "a string"
    return type(v).__name__.lower()


def fmt_float(v: float, width: int, prec: int) -> str:
    """POV-Ray's ``str(F, L, P)``: at least |L| characters (zero-padded when L < 0), P
    decimals (P < 0: as many as needed, up to 6)."""
    if prec < 0:
        s = f"{v:.6f}".rstrip("0").rstrip(".") if v != int(v) else f"{v:.0f}"
    else:
        s = f"{v:.{prec}f}"
    if width < 0:
        neg = s.startswith("-")
        body = s[1:] if neg else s
        s = ("-" if neg else "") + body.rjust(-width - (1 if neg else 0), "0")
    elif width > 0:
        s = s.rjust(width)
    return s


def _select(*a):
    if len(a) == 3:
        return a[1] if _f(a[0], "select") < 0 else a[2]
    if len(a) == 4:
        c = _f(a[0], "select")
        return a[1] if c < 0 else (a[2] if c == 0 else a[3])
    raise ValueError("select: expected 3 or 4 arguments")


def _vrotate(v, r):
    return tuple(float(x) for x in rotation(_vec3(r, "vrotate")) @ _vec3(v, "vrotate"))


def _vaxis(v, a, d):
    return tuple(float(x) for x in axis_rotation(_vec3(a, "vaxis_rotate"), _f(d, "vaxis_rotate"))
                 @ _vec3(v, "vaxis_rotate"))


def _vnormalize(v):
    a = _vec3(v, "vnormalize")
    n = math.sqrt(sum(x * x for x in a))
    if n == 0:
        raise ValueError("vnormalize: zero-length vector")
    return tuple(x / n for x in a)


def _str(v, w=0.0, p=-1.0):
    return fmt_float(_f(v, "str"), int(w), int(p))


def _vstr(n, v, sep, w=0.0, p=-1.0):
    comps = list(v if isinstance(v, tuple) else (v,) * int(n))[: int(n)]
    comps += [0.0] * (int(n) - len(comps))
    return _s(sep, "vstr").join(fmt_float(float(c), int(w), int(p)) for c in comps)


def _substr(s, p, n):
    s = _s(s, "substr")
    p, n = int(p), int(n)
    if p < 1 or n < 0 or p - 1 + n > len(s):
        raise ValueError("substr: position or length out of range")
    return s[p - 1:p - 1 + n]


def _val(s):
    try:
        return float(_s(s, "val"))
    except ValueError:
        return 0.0


def _div(a, b):
    a, b = _f(a, "div"), _f(b, "div")
    if b == 0:
        raise ValueError("div: division by zero")
    return float(math.trunc(a / b))


def _mod(a, b):
    a, b = _f(a, "mod"), _f(b, "mod")
    if b == 0:
        raise ValueError("mod: division by zero")
    return math.fmod(a, b)


def _bits(op):
    def f(*a):
        out = int(_f(a[0], "bitwise"))
        for x in a[1:]:
            out = op(out, int(_f(x, "bitwise")))
        return float(out)
    return f


def _m1(fn, name):
    return lambda a: float(fn(_f(a, name)))


#: name -> callable taking the evaluated arguments (ValueError: a bad argument)
FUNCTIONS = {
    "abs": _m1(abs, "abs"), "acos": _m1(math.acos, "acos"), "acosh": _m1(math.acosh, "acosh"),
    "asin": _m1(math.asin, "asin"), "asinh": _m1(math.asinh, "asinh"),
    "atan": _m1(math.atan, "atan"), "atanh": _m1(math.atanh, "atanh"),
    "atan2": lambda a, b: math.atan2(_f(a, "atan2"), _f(b, "atan2")),
    "ceil": _m1(math.ceil, "ceil"), "cos": _m1(math.cos, "cos"), "cosh": _m1(math.cosh, "cosh"),
    "degrees": _m1(math.degrees, "degrees"), "radians": _m1(math.radians, "radians"),
    "exp": _m1(math.exp, "exp"), "floor": _m1(math.floor, "floor"),
    "int": _m1(math.trunc, "int"), "ln": _m1(math.log, "ln"), "log": _m1(math.log10, "log"),
    "sin": _m1(math.sin, "sin"), "sinh": _m1(math.sinh, "sinh"), "sqrt": _m1(math.sqrt, "sqrt"),
    "tan": _m1(math.tan, "tan"), "tanh": _m1(math.tanh, "tanh"),
    "pow": lambda a, b: float(_f(a, "pow") ** _f(b, "pow")),
    "div": _div, "mod": _mod,
    "min": lambda *a: min(_f(x, "min") for x in a),
    "max": lambda *a: max(_f(x, "max") for x in a),
    "select": _select,
    "vlength": lambda v: math.sqrt(sum(x * x for x in _vec3(v, "vlength"))),
    "vnormalize": _vnormalize,
    "vdot": lambda a, b: float(sum(p * q for p, q in zip(_vec3(a, "vdot"), _vec3(b, "vdot"),
                                                           strict=True))),
    "vcross": lambda a, b: tuple(float(x) for x in np.cross(_vec3(a, "vcross"),
                                                              _vec3(b, "vcross"))),
    "vrotate": _vrotate, "vaxis_rotate": _vaxis,
    "concat": lambda *a: "".join(_s(x, "concat") for x in a),
    "str": _str, "vstr": _vstr, "strlen": lambda s: float(len(_s(s, "strlen"))),
    "substr": _substr, "strupr": lambda s: _s(s, "strupr").upper(),
    "strlwr": lambda s: _s(s, "strlwr").lower(),
    "strcmp": lambda a, b: float((_s(a, "strcmp") > _s(b, "strcmp")) -
                                 (_s(a, "strcmp") < _s(b, "strcmp"))),
    "chr": lambda n: chr(int(_f(n, "chr"))), "asc": lambda s: float(ord(_s(s, "asc")[:1] or "\0")),
    "val": _val,
    "bitwise_and": _bits(lambda p, q: p & q), "bitwise_or": _bits(lambda p, q: p | q),
    "bitwise_xor": _bits(lambda p, q: p ^ q),
    "prod": lambda *a: float(np.prod([_f(x, "prod") for x in a])),
}


def constants(image_width: int, image_height: int, clock: float) -> dict:
    return {
        "pi": math.pi, "tau": 2 * math.pi, "true": 1.0, "yes": 1.0, "on": 1.0,
        "false": 0.0, "no": 0.0, "off": 0.0,
        "x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0),
        "t": (0.0, 0.0, 0.0, 1.0), "u": (1.0, 0.0), "v": (0.0, 1.0),
        "image_width": float(image_width), "image_height": float(image_height),
        "clock": float(clock), "clock_delta": 1.0, "clock_on": 0.0, "frame_number": 0.0,
        "initial_clock": 0.0, "final_clock": 0.0, "initial_frame": 0.0, "final_frame": 0.0,
    }


def call(name: str, args: list, where: str):
    try:
        return FUNCTIONS[name](*args)
    except TypeError:
        raise SceneError(f"{name}(): wrong number of arguments ({len(args)})", where) from None
    except (ValueError, OverflowError, ZeroDivisionError) as e:
        raise SceneError(f"{name}(): {e}", where) from None
