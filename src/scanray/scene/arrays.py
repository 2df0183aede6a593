"""The scene schema's lists of numbers, validated in bulk with NumPy.

Vertices, faces, sphere centres and radii arrive as NumPy arrays (a Python user's trimesh or
Mitsuba-style dict), as nested lists (TOML, JSON) or as any other sequence. Each is turned
into one array in one C-level pass (an array of the right dtype is taken as it is, not
copied) and checked vectorised; only when a check fails is the first bad element looked
up, so that the message names it: ``objects[3].faces[12]: index 40 out of range 0..35``.

Every function takes ``fail(where, message) -> SceneError`` (the loader's context).
"""

from __future__ import annotations

import reprlib
from collections.abc import Callable, Sequence

import numpy as np

from scanray.errors import SceneError

Fail = Callable[[str, str], SceneError]


#: repr of a value in a message: a few levels and items (a 5000-deep list is no recursion)
_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxdict, _REPR.maxstring = 3, 4, 4, 40


def short(v, limit: int = 60) -> str:
    """``repr(v)`` cut to ``limit`` characters (a message stays one readable line)."""
    r = _REPR.repr(v) if not isinstance(v, np.ndarray) else f"an array of {v.dtype} {v.shape}"
    r = " ".join(r.split())
    return r if len(r) <= limit else r[:limit - 3] + "..."


def is_sequence(v) -> bool:
    """A list, tuple, NumPy array or other sequence, but not a string or a mapping."""
    if isinstance(v, np.ndarray):
        return v.ndim > 0
    return isinstance(v, Sequence) and not isinstance(v, (str, bytes, bytearray))


def _first_bad_row(v, cols: int | None) -> int:
    """Index of the first element of ``v`` that is not a number (cols None) or a sequence
    of ``cols`` numbers; -1 if there is none (the error path only: a Python loop)."""
    for i, row in enumerate(v):
        items = [row] if cols is None else row
        if cols is not None and (not is_sequence(row) or len(row) != cols):
            return i
        for x in items:
            if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, float, np.number)):
                return i
    return -1


def _what(cols: int | None, kind: str) -> str:
    return f"a list of {kind}s" if cols is None else f"a list of [{cols} {kind}s]"


def _asarray(fail: Fail, where: str, v, cols: int | None, kind: str) -> np.ndarray:
    """``v`` as one NumPy array of numbers (int or float dtype), shape (n,) or (n, cols)."""
    if not is_sequence(v):
        raise fail(where, f"expected {_what(cols, kind)}, got {short(v)}")
    try:
        a = np.asarray(v)
        if a.dtype == object and kind == "number":  # integers beyond int64
            a = np.asarray(v, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):  # ragged rows, or beyond float64
        a = None
    if a is not None and a.dtype.kind in "iuf" and a.shape[1:] == (() if cols is None
                                                                   else (cols,)):
        return a
    # the error path: name the first element that is not what the schema takes
    i = _first_bad_row(v, cols)
    if i >= 0:
        item = "a number" if cols is None else f"a list of {cols} {kind}s"
        raise fail(f"{where}[{i}]", f"expected {item}, got {short(v[i])}")
    got = f"shape {a.shape}" if a is not None and a.dtype != object else "values out of range"
    raise fail(where, f"expected {_what(cols, kind)}, got {got}")


def floats(fail: Fail, where: str, v, cols: int | None = 3, *, positive: bool = False,
           nonneg: bool = False, min_rows: int = 1) -> np.ndarray:
    """(n, cols) float64 (``cols`` None: (n,)), every value finite; ``positive``: > 0,
    ``nonneg``: >= 0; at least ``min_rows`` rows."""
    a = _asarray(fail, where, v, cols, "number")
    if len(a) < min_rows:
        raise fail(where, f"expected at least {min_rows} element{'s' * (min_rows > 1)}, "
                          f"got {len(a)}")
    a = np.ascontiguousarray(a, dtype=np.float64)
    flat = a.reshape(len(a), -1)
    ok = np.isfinite(flat).all(axis=1)
    if not ok.all():
        i = int(np.flatnonzero(~ok)[0])
        raise fail(f"{where}[{i}]", f"must be finite, got {short(a[i].tolist())}")
    for test, word in ((positive, "> 0"), (nonneg, ">= 0")):
        if test:
            bad = (flat <= 0).any(axis=1) if word == "> 0" else (flat < 0).any(axis=1)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise fail(f"{where}[{i}]", f"must be {word}, got {short(a[i].tolist())}")
    return a


def index_rows(fail: Fail, where: str, v, cols: int, n: int) -> np.ndarray:
    """(m, cols) int64 indices into ``n`` items, m >= 1; integral floats are accepted (a
    JSON writer may emit ``3.0``)."""
    a = _asarray(fail, where, v, cols, "integer")
    if len(a) == 0:
        raise fail(where, f"expected at least one [{cols} indices], got none")
    if a.dtype.kind == "f":
        frac = ~np.isfinite(a) | (a != np.round(a)) | (np.abs(a) > 2.0**62)
        if frac.any():
            i = int(np.flatnonzero(frac.any(axis=1))[0])
            raise fail(f"{where}[{i}]", f"expected integer indices, got {short(a[i].tolist())}")
    if a.dtype.kind == "u" and a.dtype.itemsize == 8 and len(a) and a.max() > 2**62:
        i = int(np.flatnonzero((a > 2**62).any(axis=1))[0])
        raise fail(f"{where}[{i}]", f"index {int(a[i].max())} out of range 0..{n - 1}")
    a = np.ascontiguousarray(a, dtype=np.int64)
    bad = ((a < 0) | (a >= n)).any(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        x = next(int(x) for x in a[i] if not 0 <= x < n)
        raise fail(f"{where}[{i}]", f"index {x} out of range 0..{n - 1}")
    return a
