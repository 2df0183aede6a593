"""The SDL interpreter's core: token sources, directives, scopes, macros and expressions.

POV-Ray reads a scene as one stream of tokens in which directives are executed the moment
they are met (POV-Ray 3.7 reference 3.3.2; source/parser/parser_tokenizer.cpp): ``#if``
skips tokens, ``#while``/``#for`` jump back to their condition, a macro call pushes the
macro's body as a new token source and ``#include`` a file's tokens. Done that way here
too, the directives may stand anywhere -- between an object's modifiers, inside an
expression, even around one half of a block -- as POV-Ray's own include files need.
Expressions are evaluated while they are parsed, by recursive descent in POV-Ray's
precedence order (reference 3.3.1.4); the block parsers are in ``objects.py``.

Scopes: the scene file is the global scope; each include file and each macro call gets a
local scope (``#local``), ``#declare`` always writes the global one, and a name is looked
up from the innermost scope outwards.
"""

from __future__ import annotations

import os
from pathlib import Path

from scanray.errors import SceneError
from scanray.scene.pov import builtins as B
from scanray.scene.pov import keywords as K
from scanray.scene.pov.lexer import T_DIR, T_EOF, T_NAME, T_NUM, T_OP, T_STR, tokenize_file
from scanray.scene.pov.values import Function, Macro, PovArray

#: Iterations any one #while / #for may run before the scene is refused.
MAX_LOOP = 10_000_000
#: Nested macro calls (recursion) before the scene is refused.
MAX_MACRO_DEPTH = 200
#: Nested #include files.
MAX_INCLUDE_DEPTH = 64

_OPENERS = frozenset(("if", "ifdef", "ifndef", "while", "for", "switch", "macro"))
_DIRECTIVES = frozenset(("declare", "local", "undef", "include", "if", "elseif", "else",
                         "end", "ifdef", "ifndef", "switch", "case", "range", "break",
                         "while", "for", "macro", "default", "version", "debug", "warning",
                         "error", "fopen", "fclose", "read", "write"))
_DOT = {"x": 0, "u": 0, "red": 0, "y": 1, "v": 1, "green": 1, "z": 2, "blue": 2, "t": 3,
        "filter": 3, "transmit": 4}
_PREC = {"+": 1, "-": 1, "*": 2, "/": 2}
_UNARY = frozenset("-+!")
_RESERVED = K.FUNCTIONS | K.CONSTANTS | K.COLOR_MODELS | K.COMPONENTS | K.WORDS | {
    "color", "colour", "array", "function"}


class Frame:
    """One token source: a file or a running macro body."""

    __slots__ = ("toks", "pos", "file", "kind", "conds", "macro")

    def __init__(self, toks, pos, file, kind, macro=None):
        self.toks = toks
        self.pos = pos
        self.file = file
        self.kind = kind  # "file" | "macro"
        self.conds = []  # open #if / #while / #for / #switch of this source
        self.macro = macro


class Ref:
    """A macro parameter bound to the caller's identifier (passed by reference)."""

    __slots__ = ("scope", "name")

    def __init__(self, scope: dict, name: str):
        self.scope = scope
        self.name = name

    def target(self) -> tuple[dict, str]:
        """The (scope, name) the reference ends at, through references to references."""
        scope, name = self.scope, self.name
        v = scope.get(name)
        while v.__class__ is Ref:
            scope, name = v.scope, v.name
            v = scope.get(name)
        return scope, name


class Core:
    """Token reading with directives, scopes, and the expression evaluator."""

    def __init__(self, include_path=(), strict=False, warn=None, width=320, height=240,
                 clock=0.0, max_loop=MAX_LOOP):
        self.include_path = [Path(p) for p in include_path]
        self.strict = strict
        self.warn_fn = warn or (lambda msg: None)
        self.max_loop = max_loop
        self.frames: list[Frame] = []
        self.scopes: list[dict] = [{}]
        self.consts = B.constants(width, height, clock)
        self.macro_names: set[str] = set()
        self.random = B.Random()
        self.include_stack: list[str] = []
        self.scene_dir: Path | None = None
        self.macro_depth = 0
        self.fn_depth = 0
        # names primary() must see: constants, built-ins, colour words
        self.special = frozenset(self.consts) | K.FUNCTIONS | K.COLOR_MODELS | {
            "color", "colour", "version"}
        self.version = 3.7
        self.version_set = False  # a #version met: POV-Ray's languageVersionSet
        self.f: Frame | None = None
        self.warned: set = set()

    # ---- messages ------------------------------------------------------------
    def where(self, t=None) -> str:
        f = self.f
        if t is None:
            t = f.toks[min(f.pos, len(f.toks) - 1)]
        return f"{f.file}:{t[2]}:{t[3]}"

    def error(self, msg, t=None) -> SceneError:
        return SceneError(msg, self.where(t))

    def expected(self, what, t=None) -> SceneError:
        t = t if t is not None else self.f.toks[self.f.pos]
        return self.error(f"expected {what}, got {show(t)}", t)

    def unsupported(self, feature: str, where: str) -> None:
        """One warning line per unsupported feature and place; the first one is an error
        under --strict."""
        if self.strict:
            raise SceneError(f"unsupported POV-Ray feature {feature!r} (--strict)", where)
        key = (feature, where)
        if key not in self.warned:
            self.warned.add(key)
            self.warn_fn(f"{where}: unsupported POV-Ray feature {feature!r} ignored")

    def approximated(self, feature: str, how: str, where: str) -> None:
        """One warning line per approximated feature, where it is first met; never an
        error (--strict included): the feature renders, only not exactly."""
        key = ("approximated", feature)
        if key not in self.warned:
            self.warned.add(key)
            self.warn_fn(f"{where}: POV-Ray {feature} approximated by {how}")

    # ---- token sources -------------------------------------------------------
    def push_file(self, path: str) -> None:
        real = os.path.realpath(path)
        if real in self.include_stack:
            raise self.error(f"#include cycle: {path} includes itself")
        if len(self.include_stack) >= MAX_INCLUDE_DEPTH:
            raise self.error(f"#include nested deeper than {MAX_INCLUDE_DEPTH} files")
        toks = tokenize_file(path)
        self.include_stack.append(real)
        first = not self.frames
        self.frames.append(Frame(toks, 0, path, "file"))
        self.f = self.frames[-1]
        if not first:
            self.scopes.append({})

    def pop_frame(self) -> None:
        f = self.frames.pop()
        if f.conds:
            kind = f.conds[-1][0]
            raise SceneError(f"#{kind} is never closed (expected #end)",
                             f"{f.file}:{f.toks[-1][2]}:{f.toks[-1][3]}")
        if f.kind == "file":
            self.include_stack.pop()
        else:
            self.macro_depth -= 1
        self.scopes.pop()
        self.f = self.frames[-1]

    def cur(self):
        """The current token after executing directives and expanding macro calls."""
        f = self.f
        t = f.toks[f.pos]
        k = t[0]
        if k is T_OP or k is T_NUM or (k is T_NAME and t[1] not in self.macro_names):
            return t  # the common case, without the loop
        while True:
            f = self.f
            t = f.toks[f.pos]
            k = t[0]
            if k is T_DIR:
                f.pos += 1
                self.directive(t)
                continue
            if k is T_NAME and t[1] in self.macro_names:
                m = self.lookup(t[1])
                if isinstance(m, Macro):
                    f.pos += 1
                    self.call_macro(m, t)
                    continue
            if k is T_EOF and len(self.frames) > 1:
                self.pop_frame()
                continue
            return t

    def peek(self):
        """The next token without executing a directive (for optional continuations: an
        operator, a ';'); the end of a macro body is crossed (``M(1) + 2``), the end of an
        include file is not (it would leave the file before its last directive ran)."""
        while True:
            f = self.f
            t = f.toks[f.pos]
            if t[0] is T_DIR and t[1] == "end" and f.kind == "macro" and not f.conds:
                f.pos += 1
                self.pop_frame()
                continue
            return t

    def next(self):
        t = self.cur()
        self.f.pos += 1
        return t

    def accept_op(self, op) -> bool:
        t = self.peek()
        if t[0] is T_OP and t[1] == op:
            self.f.pos += 1
            return True
        return False

    def expect_op(self, op):
        t = self.cur()
        if t[0] is not T_OP or t[1] != op:
            raise self.expected(f"'{op}'", t)
        self.f.pos += 1
        return t

    def is_op(self, t, op) -> bool:
        return t[0] is T_OP and t[1] == op

    def raw_next(self):
        f = self.f
        t = f.toks[f.pos]
        if t[0] is T_EOF:
            raise self.error("unexpected end of file", t)
        f.pos += 1
        return t

    # ---- scopes --------------------------------------------------------------
    def lookup(self, name):
        for s in reversed(self.scopes):
            if name in s:
                v = s[name]
                if v.__class__ is Ref:
                    s, name = v.target()
                    return s.get(name)
                return v
        return None

    def defined(self, name) -> bool:
        return any(name in s for s in self.scopes)

    def target(self, name, local) -> tuple[dict, str]:
        """Where ``#local`` / ``#declare`` of ``name`` writes, found before the value is
        read (as POV-Ray's Parser::Parse_Declare does: the value may end a macro body):
        ``#local`` the innermost scope; ``#declare`` the innermost scope that already
        holds the name (through a by-reference macro parameter, the caller's
        identifier), the global one when none does."""
        if local:
            return self.scopes[-1], name
        for scope in reversed(self.scopes):
            if name in scope:
                v = scope[name]
                return v.target() if v.__class__ is Ref else (scope, name)
        return self.scopes[0], name

    def assign(self, name, value, local, target=None):
        scope, name = target or self.target(name, local)
        scope[name] = value
        if isinstance(value, Macro):
            self.macro_names.add(name)

    # ---- directives ----------------------------------------------------------
    def directive(self, t):
        d = t[1]
        if d not in _DIRECTIVES:
            raise self.error(f"unknown directive #{d}", t)
        getattr(self, "d_" + d)(t)

    def d_declare(self, t, local=False):
        nt = self.raw_next()
        if nt[0] is T_NAME and nt[1] == "deprecated":
            if self.f.toks[self.f.pos][1] == "once":
                self.f.pos += 1
            if self.f.toks[self.f.pos][0] is T_STR:
                self.f.pos += 1
            nt = self.raw_next()
        if nt[0] is not T_NAME:
            raise self.expected("an identifier", nt)
        name = nt[1]
        if name in _RESERVED:
            raise self.error(f"{name!r} is a reserved word and cannot be declared", nt)
        idx = []
        while self.is_op(self.f.toks[self.f.pos], "["):
            self.f.pos += 1
            idx.append(int(self.float_full()))
            self.expect_op("]")
        self.expect_op("=")
        arr = self.lookup(name) if idx else None
        target = None if idx else self.target(name, local)
        value = self.rvalue()
        self.accept_op(";")
        if idx:
            if not isinstance(arr, PovArray):
                raise self.error(f"{name} is not an array", nt)
            arr.items[arr.flat_index(idx, self.where(nt))] = value
        else:
            self.assign(name, value, local, target)

    def d_local(self, t):
        self.d_declare(t, local=True)

    def d_undef(self, t):
        nt = self.raw_next()
        for s in reversed(self.scopes):
            if nt[1] in s:
                del s[nt[1]]
                break

    def d_include(self, t):
        name = self.full()
        if not isinstance(name, str):
            raise self.error("#include expects a file name string", t)
        path = self.find_include(name)
        if path is None:
            raise self.error(f"#include {name!r}: not found in the scene's folder, "
                             f"--include-path or a POV-Ray include folder", t)
        self.push_file(str(path))

    def find_include(self, name: str) -> Path | None:
        from scanray.scene.pov.includes import search_path

        p = Path(name)
        if p.is_absolute():
            return p if p.is_file() else None
        for d in search_path(self.scene_dir, self.include_path):
            c = d / name
            if c.is_file():
                return c
        return None

    def d_version(self, t):
        self.version_set = True
        self.version = float(self.full())
        self.accept_op(";")

    def d_debug(self, t):
        v = self.full()
        self.warn_fn(str(v).rstrip("\n") if isinstance(v, str) else B.describe(v))

    def d_warning(self, t):
        v = self.full()
        self.warn_fn(f"{self.where(t)}: #warning: {v if isinstance(v, str) else B.describe(v)}")

    def d_error(self, t):
        v = self.full()
        raise self.error(f"#error: {v if isinstance(v, str) else B.describe(v)}", t)

    def _file_io(self, t):
        where = self.where(t)
        self.unsupported(f"#{t[1]}", where)
        # skip the directive's operands: a parenthesised list, or up to two words/strings
        if self.is_op(self.f.toks[self.f.pos], "("):
            self.skip_balanced("(", ")")
        else:
            for _ in range(3):
                nt = self.f.toks[self.f.pos]
                if nt[0] in (T_NAME, T_STR) and nt[2] == t[2]:
                    self.f.pos += 1

    d_fopen = d_fclose = d_read = d_write = _file_io

    def d_default(self, t):
        self.parse_default(t)

    def cond(self) -> bool:
        self.expect_op("(")
        v = self.full()
        self.expect_op(")")
        return truth(v, self, None)

    def d_if(self, t):
        if self.cond():
            self.f.conds.append(("if",))
        else:
            self.skip_branch()

    def d_ifdef(self, t, negate=False):
        self.expect_op("(")
        nt = self.raw_next()
        ok = self.defined(nt[1])
        if ok and self.is_op(self.f.toks[self.f.pos], "["):
            # an array element: defined once it is given a value (POV-Ray 3.7)
            idx = []
            while self.is_op(self.f.toks[self.f.pos], "["):
                self.f.pos += 1
                idx.append(int(self.float_full()))
                self.expect_op("]")
            arr = self.lookup(nt[1])
            ok = isinstance(arr, PovArray) and (
                arr.items[arr.flat_index(idx, self.where(nt))] is not None)
        self.expect_op(")")
        if ok != negate:
            self.f.conds.append(("if",))
        else:
            self.skip_branch()

    def d_ifndef(self, t):
        self.d_ifdef(t, negate=True)

    def d_elseif(self, t):
        self._branch_done(t, "#elseif")

    def d_else(self, t):
        f = self.f
        if f.conds and f.conds[-1][0] == "switch":
            return  # falling through into #else of a #switch
        self._branch_done(t, "#else")

    def _branch_done(self, t, what):
        f = self.f
        if not f.conds or f.conds[-1][0] != "if":
            raise self.error(f"{what} without #if", t)
        f.conds.pop()
        self.skip_to_end(1)

    def d_end(self, t):
        f = self.f
        if not f.conds:
            if f.kind == "macro":
                self.pop_frame()
                return
            raise self.error("#end without #if, #while, #for, #switch or #macro", t)
        c = f.conds[-1]
        kind = c[0]
        if kind in ("if", "switch"):
            f.conds.pop()
        elif kind == "while":
            end = f.pos
            f.pos = c[1]
            if self.cond():
                c[2] += 1
                if c[2] > self.max_loop:
                    raise self.error(f"#while ran past {self.max_loop} iterations", t)
            else:
                f.conds.pop()
                f.pos = end
        elif kind == "for":
            _, name, stop, step, body, count = c
            v = self.lookup(name)
            if not isinstance(v, float):
                raise self.error(f"#for: the loop variable {name} is no longer a float", t)
            v += step
            self.set_loop_var(name, v)
            if (step > 0 and v <= stop + B.EPSILON) or (step < 0 and v >= stop - B.EPSILON):
                c[5] += 1
                if c[5] > self.max_loop:
                    raise self.error(f"#for ran past {self.max_loop} iterations", t)
                f.pos = body
            else:
                f.conds.pop()

    def set_loop_var(self, name, v):
        for s in reversed(self.scopes):
            if name in s:
                if s[name].__class__ is Ref:
                    s, name = s[name].target()
                s[name] = v
                return
        self.scopes[-1][name] = v

    def d_while(self, t):
        start = self.f.pos  # the condition's '('
        if self.cond():
            self.f.conds.append(["while", start, 1])
        else:
            self.skip_to_end(1)

    def d_for(self, t):
        self.expect_op("(")
        nt = self.raw_next()
        if nt[0] is not T_NAME:
            raise self.expected("the loop variable", nt)
        self.expect_op(",")
        a = self.float_full()
        self.expect_op(",")
        b = self.float_full()
        step = 1.0
        if self.accept_op(","):
            step = self.float_full()
        self.expect_op(")")
        if step == 0:
            raise self.error("#for with a zero step never ends", t)
        self.set_loop_var(nt[1], a)
        if (step > 0 and a <= b + B.EPSILON) or (step < 0 and a >= b - B.EPSILON):
            self.f.conds.append(["for", nt[1], b, step, self.f.pos, 1])
        else:
            self.skip_to_end(1)

    def d_switch(self, t):
        self.expect_op("(")
        v = self.full()
        self.expect_op(")")
        f = self.f
        # find the first matching #case / #range, or #else, at this level
        for nt in self._level_directives():
            d = nt[1]
            if d == "case":
                self.expect_op("(")
                c = self.full()
                self.expect_op(")")
                if equal(v, c):
                    break
            elif d == "range":
                self.expect_op("(")
                lo = self.float_full()
                self.expect_op(",")
                hi = self.float_full()
                self.expect_op(")")
                if lo <= fnum(v, self, t) <= hi:
                    break
            elif d == "else":
                break
        else:
            return  # no case matched and no #else: past the #end
        f.conds.append(("switch",))

    def _fall_through(self, t):
        f = self.f
        if not f.conds or f.conds[-1][0] != "switch":
            raise self.error(f"#{t[1]} outside #switch", t)
        self.skip_balanced("(", ")")

    d_case = d_range = _fall_through

    def d_break(self, t):
        f = self.f
        # leave the innermost #switch, #while or #for (and any #if inside it)
        for k in range(len(f.conds) - 1, -1, -1):
            if f.conds[k][0] in ("switch", "while", "for"):
                levels = len(f.conds) - k
                del f.conds[k:]
                self.skip_to_end(levels)
                return
        raise self.error("#break outside #switch, #while or #for", t)

    def d_macro(self, t):
        nt = self.raw_next()
        if nt[0] is not T_NAME:
            raise self.expected("the macro's name", nt)
        self.expect_op("(")
        params = []
        while True:
            pt = self.raw_next()
            if self.is_op(pt, ")"):
                break
            if pt[0] is T_NAME and pt[1] == "optional":
                pt = self.raw_next()
            if self.is_op(pt, ")") and params:
                break  # a trailing comma, as POV-Ray allows
            if pt[0] is not T_NAME:
                raise self.expected("a parameter name", pt)
            params.append(pt[1])
            st = self.f.toks[self.f.pos]
            if self.is_op(st, ")"):
                self.f.pos += 1
                break
            if self.is_op(st, ","):
                self.f.pos += 1
            elif st[0] is not T_NAME:  # POV-Ray reads a missing comma between names
                raise self.expected("',' or ')'", st)
        f = self.f
        m = Macro(nt[1], params, f.toks, f.pos, f.file, self.where(nt))
        self.skip_to_end(1)
        self.assign(nt[1], m, local=False)

    def call_macro(self, m: Macro, t):
        self.expect_op("(")
        args = []
        while True:
            nt = self.cur()
            if self.is_op(nt, ")"):
                self.f.pos += 1
                break
            if self.is_op(nt, ","):  # an omitted optional argument
                args.append(None)
                self.f.pos += 1
                continue
            ref = self._by_reference(nt)
            if ref is not None:
                self.f.pos += 1
                args.append(ref)
            else:
                args.append(self.rvalue())
            if not self.accept_op(",") and self.accept_op(")"):
                break  # (a missing comma between arguments is read, as POV-Ray does)
        if len(args) > len(m.params):
            raise self.error(f"macro {m.name} takes {len(m.params)} arguments, got "
                             f"{len(args)}", t)
        if self.macro_depth >= MAX_MACRO_DEPTH:
            raise self.error(f"macro {m.name}: calls nested deeper than {MAX_MACRO_DEPTH} "
                             f"(runaway recursion?)", t)
        scope = {}
        for p, a in zip(m.params, args, strict=False):
            if a is not None:
                scope[p] = a
        self.macro_depth += 1
        self.frames.append(Frame(m.tokens, m.start, m.file, "macro", m))
        self.f = self.frames[-1]
        self.scopes.append(scope)

    def _by_reference(self, nt):
        """A macro argument that is a lone declared identifier (not a function) as a
        reference to it: POV-Ray passes it by reference, so ``#declare Param = ...`` in
        the macro changes the caller's identifier (Parser::Parse_RValue); None for any
        other argument, which is passed by value."""
        if nt[0] is not T_NAME:
            return None
        f = self.f
        after = f.toks[f.pos + 1] if f.pos + 1 < len(f.toks) else None
        if after is None or not (self.is_op(after, ",") or self.is_op(after, ")")):
            return None
        for s in reversed(self.scopes):
            if nt[1] in s:
                v = s[nt[1]]
                ref = v if v.__class__ is Ref else Ref(s, nt[1])
                scope, name = ref.target()
                if name not in scope or isinstance(scope[name], Function | Macro):
                    return None
                return ref
        return None

    def call_function(self, fn: Function, t) -> float:
        """Evaluate a user-defined function's body with its parameters bound."""
        self.expect_op("(")
        args = []
        if not self.accept_op(")"):
            while True:
                args.append(self.full())
                if self.accept_op(")"):
                    break
                self.expect_op(",")
        if len(args) != len(fn.params):
            raise self.error(f"function takes {len(fn.params)} arguments, got {len(args)}", t)
        if self.macro_depth >= MAX_MACRO_DEPTH:
            raise self.error(f"function calls nested deeper than {MAX_MACRO_DEPTH}", t)
        self.macro_depth += 1
        self.fn_depth += 1
        self.frames.append(Frame(fn.tokens, fn.start, fn.file, "function"))
        self.f = self.frames[-1]
        self.scopes.append(dict(zip(fn.params, args, strict=True)))
        try:
            v = self.full()
            self.expect_op("}")
        except SceneError as e:
            # pattern functions, transforms, splines...: not float expressions we evaluate
            if self.strict:
                raise SceneError(f"{e.detail} (in a function body: only float expressions "
                                 f"are supported there)", e.source) from None
            self.unsupported("function body beyond float expressions (0 is used)", fn.where)
            v = 0.0
        self.frames.pop()
        self.scopes.pop()
        self.f = self.frames[-1]
        self.macro_depth -= 1
        self.fn_depth -= 1
        return v

    # ---- skipping --------------------------------------------------------------
    def skip_balanced(self, open_, close):
        self.expect_op(open_)
        depth = 1
        while depth:
            t = self.raw_next()
            if t[0] is T_OP:
                if t[1] == open_:
                    depth += 1
                elif t[1] == close:
                    depth -= 1

    def skip_to_end(self, levels):
        """Skip tokens, not executing them, past the #end closing ``levels`` open levels."""
        depth = levels
        while depth:
            t = self.raw_next()
            if t[0] is T_DIR:
                if t[1] in _OPENERS:
                    depth += 1
                elif t[1] == "end":
                    depth -= 1

    def _level_directives(self):
        """Skip tokens unexecuted, yielding each directive of this nesting level (other than
        the openers and #end of nested ones); stops past the #end that closes the level."""
        depth = 0
        while True:
            t = self.raw_next()
            if t[0] is not T_DIR:
                continue
            d = t[1]
            if d in _OPENERS:
                depth += 1
            elif d == "end":
                if depth == 0:
                    return
                depth -= 1
            elif depth == 0:
                yield t

    def skip_branch(self):
        """A false #if branch: skip to its #else, a true #elseif, or its #end."""
        for t in self._level_directives():
            if t[1] == "else" or (t[1] == "elseif" and self.cond()):
                self.f.conds.append(("if",))
                return

    # ---- expressions -------------------------------------------------------------
    def full(self):
        """An expression with comparisons, & | and ? : (inside parentheses)."""
        a = self.or_()
        if self.accept_op("?"):
            b = self.full()
            self.expect_op(":")
            c = self.full()
            return b if truth(a, self, None) else c
        return a

    def or_(self):
        a = self.and_()
        while self.accept_op("|"):
            b = self.and_()
            a = 1.0 if truth(a, self, None) or truth(b, self, None) else 0.0
        return a

    def and_(self):
        a = self.rel()
        while self.accept_op("&"):
            b = self.rel()
            a = 1.0 if truth(a, self, None) and truth(b, self, None) else 0.0
        return a

    def rel(self):
        a = self.expr()
        while True:  # left to right: (0 < M < 360) is ((0 < M) < 360), as in POV-Ray
            t = self.peek()
            if t[0] is T_OP and t[1] in ("<", "<=", "=", "!=", ">=", ">"):
                self.f.pos += 1
                b = self.expr()
                a = compare(t[1], a, b, self, t)
            else:
                return a

    def float_full(self) -> float:
        t = self.cur()
        return fnum(self.full(), self, t)

    def expr(self):
        """A sum: what stands outside parentheses (a vector's component, a parameter).
        ``+ -`` then ``* /`` by precedence climbing (one call level per operand)."""
        return self._binary(1)

    def _binary(self, minp):
        a = self.unary()
        while True:
            f = self.f
            t = f.toks[f.pos]
            k = t[0]
            if k is T_DIR or k is T_EOF:
                t = self.peek()  # may leave a finished macro body
                f = self.f
                k = t[0]
            if k is not T_OP:
                return a
            p = _PREC.get(t[1])
            if p is None or p < minp:
                return a
            f.pos += 1
            b = self._binary(p + 1)
            a = arith(t[1], a, b, self, t)

    def unary(self):
        t = self.cur()
        k = t[0]
        f = self.f
        if k is T_NUM:
            f.pos += 1
            v = t[1]
        elif k is T_NAME and t[1] not in self.special:
            # the common case: a declared float, vector or string (cur() expanded macros)
            w = t[1]
            for sc in reversed(self.scopes):
                if w in sc:
                    v = sc[w]
                    break
            else:
                v = None
            if v.__class__ is float or v.__class__ is tuple or v.__class__ is str:
                f.pos += 1
            else:
                v = self.primary()
                f = self.f
        elif k is T_OP and t[1] in _UNARY:
            f.pos += 1
            if t[1] == "-":
                return arith("neg", self.unary(), None, self, t)
            if t[1] == "+":
                return self.unary()
            return 0.0 if truth(self.unary(), self, t) else 1.0
        else:
            v = self.primary()
            f = self.f
        while True:
            d = f.toks[f.pos]
            if d[0] is T_OP and d[1] == ".":
                f.pos += 1
                nt = self.raw_next()
                v = dot_access(v, nt, self)
            else:
                return v

    def primary(self):
        t = self.next()
        k = t[0]
        if k is T_NUM or k is T_STR:
            return t[1]
        if k is T_OP:
            if t[1] == "(":
                v = self.full()
                self.expect_op(")")
                return v
            if t[1] == "<":
                return self.vector_rest()
            raise self.expected("an expression", t)
        if k is T_NAME:
            w = t[1]
            c = self.consts.get(w)
            if c is not None and not (self.fn_depth and w in self.scopes[-1]):
                return c
            if w == "version":
                return self.version
            if w in K.FUNCTIONS:
                return self.builtin(w, t)
            if w in K.COLOR_MODELS:
                return self.color_model(w, t)
            if w == "color" or w == "colour":
                self.f.pos -= 1
                return self.color_spec()
            v = self.lookup(w)
            if isinstance(v, Function) and self.is_op(self.f.toks[self.f.pos], "("):
                return self.call_function(v, t)
            if v is None:
                if w in _RESERVED:
                    raise self.expected("an expression", t)
                raise self.error(f"undeclared identifier {w!r}", t)
            if isinstance(v, PovArray):
                if self.is_op(self.f.toks[self.f.pos], "["):
                    idx = []
                    while self.accept_op("["):
                        idx.append(int(self.float_full()))
                        self.expect_op("]")
                    v = v.items[v.flat_index(idx, self.where(t))]
                    if v is None:
                        raise self.error(f"{w}{idx}: array element not initialised", t)
                return v
            return v
        raise self.expected("an expression", t)

    def vector_rest(self):
        """The components after '<' up to '>' (commas between them may be left out)."""
        comps = []
        while True:
            t = self.cur()
            v = self._binary(1)
            comps.append(v if v.__class__ is float else fnum(v, self, t))
            if self.accept_op(">"):
                break
            self.accept_op(",")
        if len(comps) < 2:
            raise self.error("a vector needs at least 2 components", t)
        return tuple(comps)

    def builtin(self, w, t):
        if w == "defined":
            self.expect_op("(")
            nt = self.raw_next()
            self.expect_op(")")
            return 1.0 if self.defined(nt[1]) else 0.0
        self.expect_op("(")
        args = []
        if not self.accept_op(")"):
            while True:
                args.append(self.full())
                if self.accept_op(")"):
                    break
                self.expect_op(",")
        where = self.where(t)
        if w == "seed":
            return self.random.seed(fnum(args[0], self, t)) if len(args) == 1 else \
                B.call("seed", args, where)
        if w == "rand":
            try:
                return self.random.rand(fnum(args[0], self, t))
            except (ValueError, IndexError) as e:
                raise SceneError(f"rand(): {e}", where) from None
        if w in ("dimensions", "dimension_size"):
            a = args[0] if args else None
            if not isinstance(a, PovArray):
                raise SceneError(f"{w}(): expected an array", where)
            if w == "dimensions":
                return float(len(a.dims))
            return float(a.dims[int(fnum(args[1], self, t)) - 1])
        if w not in B.FUNCTIONS:
            self.unsupported(f"{w}()", where)
            return 0.0
        return B.call(w, args, where)

    def color_model(self, w, t):
        v = self.expr()
        if isinstance(v, (int, float)):
            v = (float(v),) * 5 if w.endswith("ft") else (float(v),) * (3 + len(w) - 3)
        if not isinstance(v, tuple):
            raise self.expected("a colour vector", t)
        model = w[1:] if w.startswith("srgb") else w
        need = len(model)
        if len(v) < need:
            v = v + (0.0,) * (need - len(v))
        r, g, b = v[0], v[1], v[2]
        if w.startswith("srgb"):
            from scanray.image.tonemap import srgb_to_linear

            r, g, b = (float(c) for c in srgb_to_linear(__import__("numpy").array([r, g, b])))
        f = tr = 0.0
        if model == "rgbf":
            f = v[3]
        elif model == "rgbt":
            tr = v[3]
        elif model == "rgbft":
            f, tr = v[3], v[4]
        return (r, g, b, f, tr)

    def color_spec(self):
        """``color``/``colour``, then an optional colour expression and components
        (``color red 1 green 0.5``); a bare colour expression is accepted too."""
        t = self.cur()
        if t[0] is T_NAME and (t[1] == "color" or t[1] == "colour"):
            self.f.pos += 1
        c = [0.0] * 5
        t = self.cur()
        if not (t[0] is T_NAME and t[1] in K.COMPONENTS):
            c = list(to_color(self.expr(), self, t))
        while True:
            t = self.peek()
            if t[0] is T_NAME and t[1] in K.COMPONENTS:
                self.f.pos += 1
                v = fnum(self.expr(), self, t)
                if t[1] == "gray":
                    c[0] = c[1] = c[2] = v
                else:
                    c[_DOT[t[1]]] = v
            else:
                return tuple(c)

    def rvalue(self):
        raise NotImplementedError  # objects.py

    def parse_default(self, t):
        raise NotImplementedError  # objects.py


# ---- value helpers -------------------------------------------------------------------
def show(t) -> str:
    if t[0] is T_EOF:
        return "end of file"
    if t[0] is T_STR:
        return f'"{t[1]}"'
    if t[0] is T_DIR:
        return f"#{t[1]}"
    if t[0] is T_NUM:
        return f"{t[1]:g}"
    return repr(t[1])


def fnum(v, ctx, t) -> float:
    if isinstance(v, float):
        return v
    if isinstance(v, int) and not isinstance(v, bool):
        return float(v)
    raise ctx.error(f"expected a float, got {B.describe(v)}", t)


def truth(v, ctx, t) -> bool:
    return abs(fnum(v, ctx, t)) > B.EPSILON


def to_color(v, ctx, t) -> tuple:
    """A colour as (r, g, b, filter, transmit); a float fills every component, as POV-Ray
    promotes it; a shorter vector is padded with zeros."""
    if isinstance(v, float):
        return (v, v, v, v, v)
    if isinstance(v, tuple):
        return (v + (0.0,) * 5)[:5]
    raise ctx.error(f"expected a colour, got {B.describe(v)}", t)


def to_vec3(v, ctx, t) -> tuple:
    if isinstance(v, float):
        return (v, v, v)
    if isinstance(v, tuple):
        return (v + (0.0, 0.0, 0.0))[:3]
    raise ctx.error(f"expected a vector, got {B.describe(v)}", t)


def arith(op, a, b, ctx, t):
    if op == "neg":
        if isinstance(a, float):
            return -a
        if isinstance(a, tuple):
            return tuple(-x for x in a)
        raise ctx.error(f"cannot negate {B.describe(a)}", t)
    fa = isinstance(a, float)
    fb = isinstance(b, float)
    if fa and fb:
        if op == "+":
            return a + b
        if op == "-":
            return a - b
        if op == "*":
            return a * b
        if b == 0.0:
            raise ctx.error("division by zero", t)
        return a / b
    if not (fa or isinstance(a, tuple)) or not (fb or isinstance(b, tuple)):
        raise ctx.error(f"cannot apply '{op}' to {B.describe(a)} and {B.describe(b)}", t)
    n = max(len(a) if not fa else 0, len(b) if not fb else 0)
    av = (a,) * n if fa else a + (0.0,) * (n - len(a))
    bv = (b,) * n if fb else b + (0.0,) * (n - len(b))
    if op == "+":
        return tuple(p + q for p, q in zip(av, bv, strict=True))
    if op == "-":
        return tuple(p - q for p, q in zip(av, bv, strict=True))
    if op == "*":
        return tuple(p * q for p, q in zip(av, bv, strict=True))
    if any(q == 0.0 for q in bv):
        raise ctx.error("division by zero", t)
    return tuple(p / q for p, q in zip(av, bv, strict=True))


def equal(a, b) -> bool:
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    if isinstance(a, float) and isinstance(b, float):
        return abs(a - b) < B.EPSILON
    return False


def compare(op, a, b, ctx, t) -> float:
    if isinstance(a, str) and isinstance(b, str) and op in ("=", "!="):
        r = a == b
        return 1.0 if r == (op == "=") else 0.0
    a = fnum(a, ctx, t)
    b = fnum(b, ctx, t)
    r = {"<": a < b, "<=": a <= b, "=": abs(a - b) < B.EPSILON,
         "!=": abs(a - b) >= B.EPSILON, ">=": a >= b, ">": a > b}[op]
    return 1.0 if r else 0.0


def dot_access(v, nt, ctx) -> float:
    name = nt[1]
    if isinstance(v, float):
        return v  # a float promoted to a vector has it in every component
    if not isinstance(v, tuple):
        raise ctx.error(f"'.{name}' needs a vector or colour, got {B.describe(v)}", nt)
    if name == "gray":
        return 0.297 * v[0] + 0.589 * v[1] + 0.114 * v[2]
    k = _DOT.get(name)
    if k is None:
        raise ctx.error(f"unknown component '.{name}'", nt)
    if k >= len(v):
        raise ctx.error(f"'.{name}' of a {len(v)}-component vector", nt)
    return v[k]
