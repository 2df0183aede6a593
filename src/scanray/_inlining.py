"""Numba's IR inliner without its repeated work: the first render's compile time.

``@jit(inline="always")`` functions are inlined by Numba itself, at the IR level, before
typing (_jit.py says why the hot ones are). Numba 0.68's ``InlineWorker`` does two things
at every call site that grow with the size of what is inlined, not with the call site:

- ``run_untyped_passes`` translates the callee afresh, running the whole untyped pipeline
  over it, and so, recursively, inlining the callee's own inlinable callees again;
- ``inline_ir`` copies the callee's IR twice with ``copy.deepcopy`` (one copy to change,
  one kept unchanged to return, which the inlining pass drops).

The accelerator queries are large (the BVH's ``closest`` holds every primitive's
intersection) and are inlined at several sites, so the default render spent ~19 s of CPU
in the ``inline_inlinables`` pass of ``trace`` and ``shadow_transmittance``, 12.5 s of it
in ``inline_ir`` (``copy_ir`` was the largest Python cost of the whole compile in
cProfile). With :func:`install`: 1.3 s in ``inline_ir``, and the first default render
compiles in ~57 s of CPU instead of ~64-74 s (benchmarks/compile_times.py, load 1-3).

:func:`install` changes neither result, only their cost:

- the untyped IR of each callee is made once per (function, flags) and handed out again:
  the pipeline's result depends only on those, and ``inline_ir`` copies it before it
  changes anything;
- the copies are made by :func:`copy_ir_node`, which does what ``copy.deepcopy`` does to
  Numba IR (the same objects, the same sharing, the nodes' own ``__deepcopy__`` kept)
  without the general machinery's per-object dispatch.

Both patch ``numba.core.inline_closurecall`` internals of Numba 0.59-0.68 (pyproject bounds
the version); where they are missing nothing is changed and Numba's own code runs.
``tests/test_inlining.py`` checks that the copies dump the same IR as ``copy.deepcopy``'s;
the default scene and six examples rendered with kernels compiled either way were
bit-identical.
"""

from __future__ import annotations

import copy
import types

#: values ``copy.deepcopy`` returns as they are
_ATOMIC = (type(None), int, float, bool, complex, str, bytes, type, range,
           types.FunctionType, types.BuiltinFunctionType, types.ModuleType, property,
           type(Ellipsis), type(NotImplemented))


def copy_ir_node(x, memo: dict | None = None):
    """``copy.deepcopy(x, memo)`` for Numba IR (blocks, statements, expressions, variables,
    scopes, locations): plain objects are rebuilt field by field, lists, tuples and dicts
    element by element, and anything else (an object with its own ``__deepcopy__``, a
    ``defaultdict``, an object with ``__slots__``) goes to ``copy.deepcopy`` with the same
    memo, so shared objects stay shared exactly as there."""
    if memo is None:
        memo = {}
    return _copy(x, memo)


def _copy(x, memo: dict):
    cls = type(x)
    if cls in _ATOMIC:
        return x
    found = memo.get(id(x), memo)
    if found is not memo:
        return found
    if cls is list:
        y = []
        memo[id(x)] = y
        _keep(x, memo)
        y.extend(_copy(v, memo) for v in x)
        return y
    if cls is dict:
        y = {}
        memo[id(x)] = y
        _keep(x, memo)
        for k, v in x.items():
            y[_copy(k, memo)] = _copy(v, memo)
        return y
    if cls is tuple:
        y = tuple(_copy(v, memo) for v in x)
        found = memo.get(id(x), memo)  # a cycle through the tuple made it already
        if found is not memo:
            return found
        if any(a is not b for a, b in zip(x, y, strict=True)):
            memo[id(x)] = y
            _keep(x, memo)
            return y
        return x
    own = getattr(cls, "__deepcopy__", None)
    if own is not None:  # Numba's Var, Const, Global, FreeVar: as copy.deepcopy calls it
        y = own(x, memo)
        if y is not x:
            memo[id(x)] = y
            _keep(x, memo)
        return y
    state = getattr(x, "__dict__", None)
    if (state is None or hasattr(cls, "__slots__")
            or cls.__reduce_ex__ is not object.__reduce_ex__
            or getattr(cls, "__getstate__", object.__getstate__) is not object.__getstate__
            or getattr(cls, "__setstate__", None) is not None):
        return copy.deepcopy(x, memo)
    # a plain object: what copy._reconstruct does with __reduce_ex__(4)'s
    # (copyreg.__newobj__, (cls,), __dict__)
    y = cls.__new__(cls)
    memo[id(x)] = y
    _keep(x, memo)
    y.__dict__.update(_copy(state, memo))
    return y


def _keep(x, memo: dict) -> None:
    """copy's ``_keep_alive``: the originals live as long as the memo (ids stay unique)."""
    kept = memo.get(id(memo))
    if kept is None:
        memo[id(memo)] = [x]
    else:
        kept.append(x)


class _BlockCopies:
    """``copy.deepcopy`` for ``copy_ir``, which copies a function's blocks one call each.

    Every variable refers to the function's scope, which lists all of its variables, so
    each block's own deep copy copied the whole scope again: a callee of B blocks and V
    variables cost B x V copies (~2.8 million variables copied for the default render).
    Here the blocks of one ``copy_ir`` share one memo, and so one copy of the scope, with
    the same variables in it. Nothing reads a difference: ``inline_ir`` takes the callee's
    scope as the one (equal) scope of its blocks, redefines names in it, reads its names,
    and then points every block at the caller's scope.

    One ``copy_ir`` is told from the next by what it copies: it copies each block of an IR
    once, so a block of another scope, or one copied already, starts a new memo.
    """

    def __init__(self, block_type) -> None:
        self.block_type = block_type
        self.scope = None
        self.memo: dict = {}

    def __call__(self, x, memo: dict | None = None):
        if memo is not None or type(x) is not self.block_type:
            return copy_ir_node(x, memo)
        if x.scope is not self.scope or id(x) in self.memo:
            self.scope, self.memo = x.scope, {}
        return copy_ir_node(x, self.memo)


def install() -> None:
    """Patch Numba's inliner as the module doc says (once; a no-op after that)."""
    try:
        from numba.core import inline_closurecall as ic
    except ImportError:  # pragma: no cover - a Numba without the module
        return
    worker = getattr(ic, "InlineWorker", None)
    run = getattr(worker, "run_untyped_passes", None)
    if run is None or getattr(run, "memoised", False):
        return
    if getattr(ic, "copy", None) is copy and hasattr(ic, "ir"):
        # inline_ir's copy_ir calls ``copy.deepcopy`` on each block of the callee
        ic.copy = types.SimpleNamespace(**{k: getattr(copy, k) for k in dir(copy)
                                           if not k.startswith("__")})
        ic.copy.deepcopy = _BlockCopies(ic.ir.Block)
    memo: dict = {}

    def run_untyped_passes(self, func, enable_ssa=False):
        key = (func, enable_ssa, bool(getattr(self.flags, "no_rewrites", False)),
               self._compiler_pipeline)
        if key not in memo:
            memo[key] = run(self, func, enable_ssa)
        else:
            self.flags.enable_ssa = enable_ssa  # as Numba's own call leaves the flags
        return memo[key]

    run_untyped_passes.memoised = True
    worker.run_untyped_passes = run_untyped_passes
