"""POV-Ray 3.7's lexical rules, with Lark's lexer: numbers, strings, names, directives,
punctuation. Comments nest (``/* /* */ */``), which no regular language can express, so
they are blanked out first by :func:`strip_comments` (lines and columns are kept).

A token is a tuple ``(kind, value, line, column)``; ``kind`` is one of the ``T_*`` strings.
Keywords are case-sensitive and are told from identifiers by the parser (keywords.py).
"""

from __future__ import annotations

import os
import re

from lark import Lark, UnexpectedCharacters

from scanray.errors import SceneError

T_NUM = "num"  # value: float
T_STR = "str"  # value: the string with escapes resolved
T_NAME = "name"  # value: the word (keyword or identifier)
T_DIR = "dir"  # value: the directive's name without '#' ("declare", "if", ...)
T_OP = "op"  # value: the punctuation ("<=", "{", ...)
T_EOF = "eof"

#: The lexical grammar (POV-Ray 3.7 reference, 3.3.1 "Language Basics").
LEXICON = r"""
start: (NUMBER | STRING | DIRECTIVE | NAME | OP)*
NUMBER: /(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?/
STRING: /"(\\.|[^"\\])*"/
DIRECTIVE: /#[ \t]*[A-Za-z_]+/
NAME: /[A-Za-z_][A-Za-z0-9_]*/
OP: /<=|>=|!=|[{}()\[\]<>,;=+\-*\/?:!&|.]/
%ignore /\s+/
"""

_lark: Lark | None = None
_cache: dict[tuple[str, float], list] = {}
_COMMENT = re.compile(r'"(?:\\.|[^"\\])*"|/\*|\*/|//[^\n]*')
_ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "\\": "\\", '"': '"', "a": "\a", "b": "\b",
            "f": "\f", "v": "\v", "'": "'"}


def _lexer() -> Lark:
    global _lark
    if _lark is None:
        _lark = Lark(LEXICON, parser="lalr", lexer="basic")
    return _lark


def strip_comments(text: str, source: str) -> str:
    """Blank out ``//`` and nesting ``/* */`` comments, keeping every line and column."""
    out = []
    depth = 0
    pos = 0
    start = 0
    for m in _COMMENT.finditer(text):
        tok = m.group()
        if depth == 0:
            if tok == "/*":
                out.append(text[pos:m.start()])
                depth = 1
                start = m.start()
            elif tok.startswith("//"):
                out.append(text[pos:m.start()])
                out.append(" " * len(tok))
                pos = m.end()
            continue  # strings (and a stray */) outside comments stay as they are
        if tok == "/*":
            depth += 1
        elif tok == "*/":
            depth -= 1
            if depth == 0:
                out.append(re.sub(r"[^\n]", " ", text[start:m.end()]))
                pos = m.end()
    if depth:
        line = text.count("\n", 0, start) + 1
        raise SceneError("this comment is never closed (expected */)", f"{source}:{line}:1")
    out.append(text[pos:])
    return "".join(out)


def _unescape(s: str) -> str:
    if "\\" not in s:
        return s
    return re.sub(r"\\(.)", lambda m: _ESCAPES.get(m.group(1), "\\" + m.group(1)), s)


def tokenize(text: str, source: str) -> list[tuple]:
    """Tokens of a file, ending with one ``T_EOF`` token."""
    clean = strip_comments(text, source)
    toks = []
    append = toks.append
    try:
        for t in _lexer().lex(clean):
            ty = t.type
            if ty == "NAME":
                append((T_NAME, str(t), t.line, t.column))
            elif ty == "OP":
                append((T_OP, str(t), t.line, t.column))
            elif ty == "NUMBER":
                append((T_NUM, float(t), t.line, t.column))
            elif ty == "STRING":
                append((T_STR, _unescape(str(t)[1:-1]), t.line, t.column))
            else:
                append((T_DIR, str(t)[1:].strip(), t.line, t.column))
    except UnexpectedCharacters as e:
        raise SceneError(f"unexpected character {clean[e.pos_in_stream]!r}",
                         f"{source}:{e.line}:{e.column}") from None
    line = clean.count("\n") + 1
    append((T_EOF, None, line, len(clean) - clean.rfind("\n")))
    return toks


def tokenize_file(path: str) -> list[tuple]:
    """:func:`tokenize` of a file, cached by (path, mtime) for the process: the standard
    include files are read once however many scenes include them."""
    try:
        key = (os.path.realpath(path), os.path.getmtime(path))
    except OSError:
        raise SceneError("no such file", path) from None
    toks = _cache.get(key)
    if toks is None:
        try:
            with open(path, encoding="utf-8", errors="surrogateescape") as f:
                text = f.read()
        except OSError as e:
            raise SceneError(f"cannot read: {e}", path) from None
        toks = tokenize(text, path)
        _cache[key] = toks
    return toks
