"""Big arrays of numbers in a TOML scene, read by a kernel instead of the TOML parser.

A 100,000-sphere scene in the array form (``centers = [[x, y, z], ...]``, ``radii = [...]``)
is 4.5 MB of numbers; rtoml spends ~0.25 s turning them into 400,000 Python floats and
100,000 lists, which the loader then turns into two NumPy arrays. Here each such array is
read straight into its NumPy array (~25 ms for the two), and the TOML parser reads the rest
of the file, in which the array's text is replaced by a placeholder string (:func:`parse`):
the whole file in 0.06 s instead of 0.26 s.

What is taken: a value at the start of a line, ``key = [...]`` (a bare key), at least
:data:`MIN_ARRAY_BYTES` long, that is a list of numbers or a list of equally long lists of
numbers, written as TOML writes them (decimal integers and floats; no comments, underscores,
``inf`` / ``nan`` or other types inside). Anything else, anywhere, is left to the parser.
Nothing here decides what the file means: the parser still reads the file's structure, and
each placeholder must come back as a whole string value exactly once, or the file is parsed
again as it was (a ``key = [`` inside a multi-line string, say), errors included.

The numbers are the parser's, bit for bit: integers as int64 (an array of integers stays
int64, as NumPy makes it of the parser's list); a float whose significand has at most 18
digits and is below 2**53, scaled by a power of ten within 10**-22..10**22 (what ``repr``
writes for most doubles), by one correctly rounded multiplication or division (Clinger's
fast path: W. D. Clinger, "How to read floating point numbers accurately", PLDI 1990); any
other float by Python's ``float`` of its text. tests/scene/test_toml_arrays.py compares
every case with tomllib's reading of the same text.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from scanray._jit import jit

#: arrays shorter than this stay with the parser (scene/load.py passes only files of
#: ``MIN_TOML_ARRAYS_BYTES`` or more here)
MIN_ARRAY_BYTES = 16 * 1024

#: the placeholder: a string no TOML file holds unless it writes this escape itself
_TAG = "\x00scanray-array-"
#: how the file writes it (a TOML basic string's escape of NUL)
_TAG_TOML = rb"\u0000scanray-array-"

#: exact powers of ten in float64 (10**22 is the largest, Clinger's fast path)
_POW10 = np.array([10.0 ** k for k in range(23)])

# _scan's status codes
OK, NOT_NUMERIC, RAGGED, INT_RANGE = 0, 1, 2, 3


@jit
def _array_char(c) -> bool:
    """A character an array of numbers can hold: digits, ``+-.eE``, ``,[]``, white space."""
    return (48 <= c <= 57 or c == 43 or c == 45 or c == 46 or c == 101 or c == 69
            or c == 44 or c == 91 or c == 93 or c == 32 or c == 9 or c == 10 or c == 13)


@jit
def _candidates(b, min_bytes, out):
    """Writes to ``out`` the index of each ``[`` that opens a value at the start of a line,
    ``key = [`` (a bare key: letters, digits, ``_``, ``-``), followed by ``min_bytes`` or
    more characters an array of numbers can hold; returns how many (at most ``len(out)``).
    One pass over the file's bytes (a regular expression took ~50 ms on a file of 100,000
    sphere tables)."""
    n, k, i = len(b), 0, 0
    while i < n:
        j = i
        while j < n and (b[j] == 32 or b[j] == 9):
            j += 1
        key = j
        while j < n and (48 <= b[j] <= 57 or 65 <= b[j] <= 90 or 97 <= b[j] <= 122
                         or b[j] == 95 or b[j] == 45):
            j += 1
        if j > key:
            while j < n and (b[j] == 32 or b[j] == 9):
                j += 1
            if j < n and b[j] == 61:  # =
                j += 1
                while j < n and (b[j] == 32 or b[j] == 9):
                    j += 1
                if j < n and b[j] == 91:  # [
                    r = j + 1
                    while r < n and _array_char(b[r]):
                        r += 1
                    if r - j >= min_bytes and k < len(out):
                        out[k] = j
                        k += 1
                    # no '=' in the run, so no key starts a line inside it: on from the
                    # start of its last line (the next key's, when the array ends a line)
                    while r > j and b[r - 1] != 10:
                        r -= 1
                    if r > j:
                        i = r
                        continue
        while j < n and b[j] != 10:  # on to the next line
            j += 1
        i = j + 1
    return k


@jit
def _skip_ws(b, i):
    while i < len(b):
        c = b[i]
        if c == 32 or c == 9 or c == 10:  # space, tab, newline
            i += 1
        elif c == 13 and i + 1 < len(b) and b[i + 1] == 10:  # CRLF
            i += 2
        else:
            break
    return i


@jit
def _number(b, i, pow10):
    """The number token at ``b[i]``, as TOML reads it: (status, end, is_float, integer
    value, float value, exact). ``exact`` False: the float needs Python's ``float`` of the
    token (more than 18 significant digits, a significand of 2**53 or more, or a power of
    ten past 10**22)."""
    n = len(b)
    neg = False
    if i < n and (b[i] == 43 or b[i] == 45):  # + -
        neg = b[i] == 45
        i += 1
    if i >= n or not 48 <= b[i] <= 57:
        return NOT_NUMERIC, i, False, 0, 0.0, False
    if b[i] == 48 and i + 1 < n and 48 <= b[i + 1] <= 57:  # TOML: no leading zeros
        return NOT_NUMERIC, i, False, 0, 0.0, False
    # m: the first 18 significant digits; e10: the power of ten they are scaled by;
    # dropped: a non-zero digit past them (the value is then not m * 10**e10)
    m, sig, e10, dropped = 0, 0, 0, False
    while i < n and 48 <= b[i] <= 57:
        if sig < 18:
            m = m * 10 + (b[i] - 48)
            sig += m > 0
        else:
            e10 += 1
            dropped |= b[i] != 48
        i += 1
    is_float = False
    if i < n and b[i] == 46:  # '.', then at least one digit
        is_float = True
        i += 1
        if i >= n or not 48 <= b[i] <= 57:
            return NOT_NUMERIC, i, False, 0, 0.0, False
        while i < n and 48 <= b[i] <= 57:
            if sig < 18:
                m = m * 10 + (b[i] - 48)
                sig += m > 0
                e10 -= 1
            else:
                dropped |= b[i] != 48
            i += 1
    if i < n and (b[i] == 101 or b[i] == 69):  # e E, a sign, at least one digit
        is_float = True
        i += 1
        eneg = False
        if i < n and (b[i] == 43 or b[i] == 45):
            eneg = b[i] == 45
            i += 1
        if i >= n or not 48 <= b[i] <= 57:
            return NOT_NUMERIC, i, False, 0, 0.0, False
        ex = 0
        while i < n and 48 <= b[i] <= 57:
            ex = min(ex * 10 + (b[i] - 48), 1_000_000)
            i += 1
        e10 += -ex if eneg else ex
    if i < n and not (b[i] == 32 or b[i] == 9 or b[i] == 10 or b[i] == 13 or b[i] == 44
                      or b[i] == 93):  # the token ends at a space, a newline, ',' or ']'
        return NOT_NUMERIC, i, False, 0, 0.0, False
    if not is_float:  # more than 18 digits: left to the parser, which knows int64's range
        if e10 > 0:
            return INT_RANGE, i, False, 0, 0.0, False
        return OK, i, False, -m if neg else m, 0.0, True
    if m == 0:
        return OK, i, True, 0, -0.0 if neg else 0.0, True
    if dropped or m >= 2 ** 53 or not -22 <= e10 <= 22:
        return OK, i, True, 0, 0.0, False
    v = m * pow10[e10] if e10 >= 0 else m / pow10[-e10]  # one rounding: exact (Clinger)
    return OK, i, True, 0, -v if neg else v, True


@jit
def _scan(b, i, pow10, fill, ints, floats, slow, shape):
    """The array whose ``[`` is ``b[i]``: a list of numbers, or a list of equally long
    lists of numbers. Returns (status, index past its ``]``, count of numbers, count of
    inexact floats, all integers). ``shape`` gets (rows, columns), rows -1 for a list of
    numbers. With ``fill``, ``ints`` / ``floats`` get the values (both; the caller keeps
    one) and ``slow`` the (index, start, end) of each inexact float."""
    n = len(b)
    count, nslow, all_int = 0, 0, True
    rows, cols = -1, -1
    i = _skip_ws(b, i + 1)
    nested = i < n and b[i] == 91
    if nested:
        rows = 0
    while True:
        i = _skip_ws(b, i)
        if i >= n:
            return NOT_NUMERIC, i, 0, 0, False
        if b[i] == 93:  # ']' (the list's end, or after a trailing comma)
            i += 1
            break
        k = 0  # numbers in this row
        if nested:
            if b[i] != 91:
                return NOT_NUMERIC, i, 0, 0, False
            i += 1
        while True:
            i = _skip_ws(b, i)
            if i < n and b[i] == 93 and nested:
                i += 1
                break
            start = i
            st, i, is_float, iv, fv, exact = _number(b, i, pow10)
            if st != OK:
                return st, i, 0, 0, False
            if fill:
                ints[count] = iv
                floats[count] = fv if is_float else iv
                if not exact:
                    slow[nslow, 0] = count
                    slow[nslow, 1] = start
                    slow[nslow, 2] = i
            nslow += not exact
            all_int &= not is_float
            count += 1
            k += 1
            if not nested:
                break
            i = _skip_ws(b, i)
            if i < n and b[i] == 44:
                i += 1
            elif not (i < n and b[i] == 93):
                return NOT_NUMERIC, i, 0, 0, False
        if nested:
            if k == 0 or (cols >= 0 and k != cols):
                return RAGGED, i, 0, 0, False
            cols = k
            rows += 1
        i = _skip_ws(b, i)
        if i < n and b[i] == 44:
            i += 1
        elif not (i < n and b[i] == 93):
            return NOT_NUMERIC, i, 0, 0, False
    shape[0] = rows
    shape[1] = cols
    return OK, i, count, nslow, all_int


def read_array(b: bytes, i: int) -> tuple[np.ndarray | None, int]:
    """The numeric array whose ``[`` is ``b[i]`` as (array, index past its ``]``): int64 if
    every number is an integer, else float64; shape (n,) or (rows, columns). ``(None, i)``
    when it is not one :func:`parse` takes."""
    buf = np.frombuffer(b, dtype=np.uint8)
    shape = np.zeros(2, dtype=np.int64)
    none_i = np.zeros(0, dtype=np.int64)
    none_f = np.zeros(0, dtype=np.float64)
    none_s = np.zeros((0, 3), dtype=np.int64)
    st, end, count, nslow, all_int = _scan(buf, i, _POW10, False, none_i, none_f, none_s,
                                           shape)
    if st != OK or count == 0:
        return None, i
    ints = np.empty(count, dtype=np.int64)
    floats = np.empty(count, dtype=np.float64)
    slow = np.empty((nslow, 3), dtype=np.int64)
    _scan(buf, i, _POW10, True, ints, floats, slow, shape)
    out = ints if all_int else floats
    for k, s, e in slow.tolist():  # past the fast path: Python's correctly rounded float
        out[k] = float(b[s:e])
    rows, cols = shape.tolist()
    return (out if rows < 0 else out.reshape(rows, cols)), end


def _put_back(node: Any, arrays: list[np.ndarray], seen: list[int]) -> None:
    """Replace each placeholder among the values of ``node``'s tables (and its arrays of
    tables) by its array, noting its number in ``seen``."""
    if isinstance(node, dict):
        for key, v in node.items():
            if type(v) is str and v.startswith(_TAG):
                k = v[len(_TAG):]
                if k.isdigit() and int(k) < len(arrays):
                    node[key] = arrays[int(k)]
                    seen.append(int(k))
            elif isinstance(v, dict) or (isinstance(v, list) and v and isinstance(v[0], dict)):
                _put_back(v, arrays, seen)
    elif isinstance(node, list):
        for v in node:
            _put_back(v, arrays, seen)


def parse(text: str, loads: Callable[[str], dict], min_bytes: int = MIN_ARRAY_BYTES) -> dict:
    """``loads(text)`` (a TOML parser), with the arrays of numbers of ``min_bytes`` or more
    read here as NumPy arrays (see the module doc); exactly ``loads(text)`` when there are
    none, when a placeholder does not come back once as a whole value, or when ``loads``
    fails on the text with placeholders (it then raises for the text as written)."""
    b = text.encode("utf-8")
    starts = np.empty(len(b) // max(min_bytes, 1) + 1, dtype=np.int64)
    starts = starts[:_candidates(np.frombuffer(b, dtype=np.uint8), min_bytes, starts)]
    pieces, arrays, pos = [], [], 0
    for i in starts.tolist():
        a, end = read_array(b, i)
        if a is None or end - i < min_bytes:
            continue
        pieces += [b[pos:i], b'"%s%d"' % (_TAG_TOML, len(arrays))]
        arrays.append(a)
        pos = end
    if not arrays:
        return loads(text)
    pieces.append(b[pos:])
    try:
        d = loads(b"".join(pieces).decode("utf-8"))
    except Exception:  # the parser's error, for the file as written
        return loads(text)
    seen: list[int] = []
    _put_back(d, arrays, seen)
    if sorted(seen) != list(range(len(arrays))):
        return loads(text)
    return d
