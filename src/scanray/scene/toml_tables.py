"""Runs of plain sphere tables in a big TOML scene, read by a kernel instead of the parser.

A scene of 100,000 spheres written one ``[[objects]]`` table a sphere is 10 MB of TOML:
rtoml spends ~0.6 s building 100,000 dicts of lists and floats, and the loader ~0.3 s
taking them apart again. Here one pass over the file's bytes reads each run of consecutive
plain sphere tables into columns (centres, radii, material names), the parser reads the
rest of the file with one placeholder table where each run was, and the loader makes the
run's spheres from the columns (:class:`SphereRun`, scene/load.py).

What a plain sphere table is: a ``[[objects]]`` header line, then only blank lines, comment
lines and the keys ``kind = "sphere"`` (required), ``center = [x, y, z]``, ``radius = r``
and ``material = "name"``, each at most once, as bare keys, one a line, with numbers
written as TOML writes them (toml_arrays' reader: decimal integers and floats, the same
bits as the parser's) and strings of printable ASCII without escapes. Anything else (a
``name``, a ``transform``, an escape, a key written twice, a number the reader leaves to
the parser) leaves that table to the parser, and a run is cut there. Runs shorter than
:data:`MIN_RUN` tables are left too.

Nothing here decides what the file means. Each placeholder must come back from the parser
as an element of ``objects`` holding nothing else, exactly once (a header inside a
multi-line string, or a ``[objects.transform]`` after a run, would change that), or the
file is parsed again as written, errors and all. The loader, too, parses again as written
when a run's spheres fail a check, so every error message names the table as before.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from scanray._jit import jit
from scanray.scene.sphere_run import SphereRun
from scanray.scene.toml_arrays import _POW10, OK, _number

#: runs of fewer tables are left to the parser (each run costs the parser one small table)
MIN_RUN = 64

#: the placeholder table's kind: no TOML file holds it unless it writes this escape itself
_TAG = "\x00scanray-spheres-"
_TAG_TOML = rb"\u0000scanray-spheres-"

# the keys, as bytes; a table's flags: which of them it has, and whether it is taken
_KIND = np.frombuffer(b"kind", np.uint8)
_CENTER = np.frombuffer(b"center", np.uint8)
_RADIUS = np.frombuffer(b"radius", np.uint8)
_MATERIAL = np.frombuffer(b"material", np.uint8)
_SPHERE = np.frombuffer(b"sphere", np.uint8)
_HEADER = np.frombuffer(b"[[objects]]", np.uint8)
HAS_CENTER, HAS_RADIUS, HAS_MATERIAL, HAS_KIND, TAKEN = 1, 2, 4, 8, 16

# columns of the kernel's table rows: the table's span, flags, its material's span and its
# number among the file's distinct material names
START, END, FLAGS, MAT_START, MAT_END, NAME = range(6)
#: distinct material names numbered by the kernel (past them, in Python)
MAX_NAMES = 256


@jit
def _at(b, i, word) -> bool:
    """b[i:] starts with ``word``."""
    if i + len(word) > len(b):
        return False
    for k in range(len(word)):
        if b[i + k] != word[k]:
            return False
    return True


@jit
def _blank(b, i):
    """Past spaces and tabs from b[i]."""
    while i < len(b) and (b[i] == 32 or b[i] == 9):
        i += 1
    return i


@jit
def _line_end(b, i):
    """Index of the newline ending the line of b[i] (len(b) on the last line)."""
    while i < len(b) and b[i] != 10:
        i += 1
    return i


@jit
def _next_line(b, i):
    """Where the next line starts if, from b[i], the line holds nothing but blanks and a
    comment of characters TOML allows in one (tab, printable ASCII, UTF-8) before its LF or
    CRLF (len(b) on the last line), else -1."""
    n = len(b)
    i = _blank(b, i)
    if i < n and b[i] == 35:  # '#'
        i += 1
        while i < n and (b[i] == 9 or 32 <= b[i] <= 126 or b[i] >= 128):
            i += 1
    if i < n and b[i] == 13 and i + 1 < n and b[i + 1] == 10:  # CRLF
        i += 1
    if i == n:
        return n
    return i + 1 if b[i] == 10 else -1


@jit
def _string(b, i):
    """A one-line string at b[i] without escapes: (ok, first, end of its characters, index
    past its closing quote). Printable ASCII only; a multi-line opener is not one."""
    if i >= len(b) or not (b[i] == 34 or b[i] == 39):  # " '
        return False, i, i, i
    q = b[i]
    j = i + 1
    while j < len(b) and 32 <= b[j] <= 126 and b[j] != q and not (q == 34 and b[j] == 92):
        j += 1
    if j >= len(b) or b[j] != q:
        return False, i, i, i
    return True, i + 1, j, j + 1


@jit
def _read_number(b, i, pow10, t, col, slow, n_slow):
    """The number token at b[i], column ``col`` of table t: (ok, index past it, its value,
    count of slow numbers so far). A number the fast reader leaves to Python's ``float`` is
    counted, and noted in ``slow`` as (table, column, start, end) while there is room."""
    st, j, is_float, iv, fv, exact = _number(b, i, pow10)
    ok = st == OK
    if ok and not exact:
        if n_slow < len(slow):
            slow[n_slow, 0], slow[n_slow, 1] = t, col
            slow[n_slow, 2], slow[n_slow, 3] = i, j
        n_slow += 1
    return ok, j, fv if is_float else float(iv), n_slow


@jit
def _table(b, h, pow10, t, row, nums, slow, n_slow):
    """The table whose body starts at b[h] (the line after its ``[[objects]]`` header; the
    header's start is ``row[START]``, set by the caller): its ``row``
    (start, end, flags, material span) and ``nums`` (centre, radius); returns (index where
    the table ends, count of slow numbers so far: :func:`_read_number`)."""
    n = len(b)
    i = h
    flags = 0
    ok = True
    cx, cy, cz, r = 0.0, 0.0, 0.0, 0.0
    ms, me = 0, 0
    while i < n:
        j = _blank(b, i)
        if j < n and b[j] == 91:  # '[': the next header ends the table
            break
        nxt = _next_line(b, j)
        if nxt >= 0:  # a blank line or a comment
            i = nxt
            continue
        if not ok:  # the table is lost already: on to its end
            i = _line_end(b, j) + 1
            continue
        key = 0
        if _at(b, j, _KIND):
            key, j = HAS_KIND, j + 4
        elif _at(b, j, _CENTER):
            key, j = HAS_CENTER, j + 6
        elif _at(b, j, _RADIUS):
            key, j = HAS_RADIUS, j + 6
        elif _at(b, j, _MATERIAL):
            key, j = HAS_MATERIAL, j + 8
        j = _blank(b, j)
        if key == 0 or flags & key or j >= n or b[j] != 61:  # '='
            ok = False
            i = _line_end(b, j) + 1
            continue
        flags |= key
        j = _blank(b, j + 1)
        if key == HAS_KIND or key == HAS_MATERIAL:
            good, s, e, j = _string(b, j)
            ok = good
            if key == HAS_KIND:
                ok = good and e - s == 6 and _at(b, s, _SPHERE)
            ms, me = (s, e) if key == HAS_MATERIAL else (ms, me)
        elif key == HAS_RADIUS:
            ok, j, r, n_slow = _read_number(b, j, pow10, t, 3, slow, n_slow)
        else:  # '[' x ',' y ',' z (',')? ']' on one line
            ok = j < n and b[j] == 91
            j += 1
            for c in range(3):
                good, j, v, n_slow = _read_number(b, _blank(b, j), pow10, t, c, slow, n_slow)
                if c == 0:
                    cx = v
                elif c == 1:
                    cy = v
                else:
                    cz = v
                ok = ok and good
                j = _blank(b, j)
                if j < n and b[j] == 44:  # ','
                    j = _blank(b, j + 1)
                elif c < 2:
                    ok = False
            ok = ok and j < n and b[j] == 93  # ']'
            j += 1
        nxt = _next_line(b, j) if ok else -1
        ok = nxt >= 0
        i = nxt if ok else _line_end(b, j) + 1
    i = min(i, n)
    taken = ok and flags & HAS_KIND
    row[END] = i
    row[FLAGS] = flags | (TAKEN if taken else 0)
    row[MAT_START], row[MAT_END] = ms, me
    nums[0], nums[1], nums[2], nums[3] = cx, cy, cz, r
    return i, n_slow


@jit
def _same(b, s0, e0, s1, e1) -> bool:
    """b[s0:e0] == b[s1:e1]."""
    if e0 - s0 != e1 - s1:
        return False
    for k in range(e0 - s0):
        if b[s0 + k] != b[s1 + k]:
            return False
    return True


@jit
def _tables(b, pow10, rows, nums, slow, names):
    """Every ``[[objects]]`` table of the file, its row of ``rows`` and ``nums`` (see
    :func:`_table`; ``rows`` has a row for every ``[[objects]]`` the file holds),
    and the span of its material's first table in ``rows[t, MAT_START:MAT_END + 1]``
    replaced by its number among the distinct names, whose spans go to ``names`` (-1 when
    there are more than ``len(names)``: the caller numbers them). Returns (count of tables,
    count of slow numbers: those noted, if it is at most ``len(slow)``, else a pass with
    room for them is needed, and count of distinct names). One pass over the lines."""
    n = len(b)
    i, t, n_slow, n_names = 0, 0, 0, 0
    while i < n:
        j = _blank(b, i)
        body = _next_line(b, j + len(_HEADER)) if _at(b, j, _HEADER) else -1
        if body >= 0:
            rows[t, START] = i
            i, n_slow = _table(b, body, pow10, t, rows[t], nums[t], slow, n_slow)
            ms, me = rows[t, MAT_START], rows[t, MAT_END]
            k = 0
            while k < n_names and not _same(b, names[k, 0], names[k, 1], ms, me):
                k += 1
            if k == n_names and n_names < len(names):
                names[k, 0], names[k, 1] = ms, me
                n_names += 1
            rows[t, NAME] = k if k < n_names else -1
            t += 1
        else:
            i = _line_end(b, j) + 1
    return t, n_slow, n_names


def _run(b: bytes, rows: np.ndarray, nums: np.ndarray, names: np.ndarray) -> SphereRun:
    flags = rows[:, FLAGS]
    index = rows[:, NAME].copy()
    if (index < 0).any():  # more distinct names than the kernel numbers
        raw = [b[s:e] for s, e in rows[:, MAT_START:MAT_END + 1].tolist()]
        palette: dict[bytes, int] = {}
        index = np.array([palette.setdefault(x, len(palette)) for x in raw], np.int64)
        spelled = list(palette)
    else:
        spelled = [b[s:e] for s, e in names.tolist()]
    index[(flags & HAS_MATERIAL) == 0] = -1
    return SphereRun(np.ascontiguousarray(nums[:, :3]), np.ascontiguousarray(nums[:, 3]),
                     [x.decode("ascii") for x in spelled], index,
                     (flags & HAS_CENTER) != 0, (flags & HAS_RADIUS) != 0)


def _runs(taken: np.ndarray, rows: np.ndarray) -> list[tuple[int, int]]:
    """[first, end) of each run of MIN_RUN or more taken tables, each table starting where
    the one before ends."""
    cont = np.zeros(len(rows), bool)  # table i carries on the run of table i - 1
    cont[1:] = taken[1:] & taken[:-1] & (rows[1:, START] == rows[:-1, END])
    first = np.flatnonzero(taken & ~cont)
    stops = np.append(np.flatnonzero(~cont), len(rows))
    end = stops[np.searchsorted(stops, first, side="right")]
    return [(a, e) for a, e in zip(first.tolist(), end.tolist(), strict=True)
            if e - a >= MIN_RUN]


def parse(text: str, loads: Callable[[str], dict]) -> dict:
    """``loads(text)`` (a TOML parser, or toml_arrays.parse over one), with each run of
    plain sphere tables coming back as one :class:`SphereRun` in ``objects`` (see the module
    doc); exactly ``loads(text)`` when there is none, or when a placeholder does not come
    back as told (and ``loads``'s error for the text as written when it fails)."""
    b = text.encode("utf-8")
    # every table the kernel finds has this header: a bound for its rows, and no kernel at
    # all for a file with too few (bytes.count: ~2 ms for 10 MB)
    cap = b.count(b"[[objects]]")
    if cap < MIN_RUN:
        return loads(text)
    buf = np.frombuffer(b, np.uint8)
    rows = np.zeros((cap, 6), np.int64)
    nums = np.zeros((cap, 4))
    slow = np.zeros((1024, 4), np.int64)
    names = np.zeros((MAX_NAMES, 2), np.int64)
    n_tab, n_slow, n_names = _tables(buf, _POW10, rows, nums, slow, names)
    if n_slow > len(slow):
        slow = np.zeros((n_slow, 4), np.int64)
        _tables(buf, _POW10, rows, nums, slow, names)
    if n_tab < MIN_RUN:
        return loads(text)
    rows, nums, names = rows[:n_tab], nums[:n_tab], names[:n_names]
    for t, c, s, e in slow[:n_slow].tolist():  # past the fast path: Python's float
        nums[t, c] = float(b[s:e])
    if n_slow and not np.isfinite(nums).all():  # 1e400: whether it is inf is the parser's
        return loads(text)
    runs = _runs((rows[:, FLAGS] & TAKEN) != 0, rows)
    if not runs:
        return loads(text)
    pieces, pos = [], 0
    for k, (a, e) in enumerate(runs):
        pieces += [b[pos:rows[a, START]], b'[[objects]]\nkind = "%s%d"\n' % (_TAG_TOML, k)]
        pos = int(rows[e - 1, END])
    pieces.append(b[pos:])
    try:
        d = loads(b"".join(pieces).decode("utf-8"))
    except Exception:  # the parser's error, for the file as written
        return loads(text)
    objs = d.get("objects") if isinstance(d, dict) else None
    found = [k for k, x in enumerate(objs if isinstance(objs, list) else [])
             if type(x) is dict and len(x) == 1 and type(x.get("kind")) is str
             and x["kind"].startswith(_TAG)]
    if [objs[k]["kind"] for k in found] != [f"{_TAG}{k}" for k in range(len(runs))]:
        return loads(text)
    for k, (a, e) in zip(found, runs, strict=True):
        objs[k] = _run(b, rows[a:e], nums[a:e], names)
    return d
