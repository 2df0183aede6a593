"""scanray._inlining: Numba's inliner made cheaper, with the same IR."""

import copy

import numpy as np
from numba import njit
from numba.core import ir
from numba.core.compiler import run_frontend

from scanray import _inlining


def _sample(a, b):
    s = 0.0
    for i in range(a.shape[0]):
        if a[i] > b:
            s += a[i] * b
        else:
            s -= (a[i], b)[0]
    return s


def _dump(block) -> str:
    import io
    import sys

    out, sys.stdout = sys.stdout, io.StringIO()
    try:
        block.dump()
        return sys.stdout.getvalue()
    finally:
        sys.stdout = out


def test_copy_ir_node_is_deepcopy_for_ir():
    f_ir = run_frontend(_sample)
    seen = 0
    for block in f_ir.blocks.values():
        ours, theirs = _inlining.copy_ir_node(block), copy.deepcopy(block)
        assert _dump(ours) == _dump(theirs) == _dump(block)
        assert ours is not block and ours.body[0] is not block.body[0]
        # the variables are copies in a copied scope, as deepcopy makes them
        vs = [v for st in ours.body for v in st.list_vars()]
        seen += len(vs)
        assert all(v.scope is not block.scope for v in vs)
        assert all(v.scope is ours.scope for v in vs)
        assert ours.scope == block.scope  # same names (EqualityCheckMixin)
        # changing the copy leaves the original alone
        before = _dump(block)
        ours.body.clear()
        ours.scope.redefine("extra_name", block.loc)
        assert _dump(block) == before
        assert "extra_name" not in block.scope.localvars._con
    assert seen > 10


def test_copy_ir_node_keeps_sharing_and_atoms():
    shared = [1, 2]
    x = {"a": shared, "b": shared, "t": (shared, "s"), "f": _sample, "n": None}
    y = _inlining.copy_ir_node(x)
    assert y == x and y["a"] is y["b"] is y["t"][0] and y["a"] is not shared
    assert y["f"] is _sample
    t = (1, "two", 3.0)
    assert _inlining.copy_ir_node(t) is t  # as deepcopy: nothing inside to copy


def test_block_copies_share_one_scope_per_copy_of_an_ir():
    f_ir = run_frontend(_sample)
    copier = _inlining._BlockCopies(ir.Block)
    first = [copier(b) for b in f_ir.blocks.values()]
    second = [copier(b) for b in f_ir.blocks.values()]  # the next copy_ir of that IR
    assert len({id(b.scope) for b in first}) == 1
    assert len({id(b.scope) for b in second}) == 1
    assert first[0].scope is not second[0].scope is not f_ir.blocks[0].scope
    for a, b, o in zip(first, second, f_ir.blocks.values(), strict=True):
        assert _dump(a) == _dump(b) == _dump(o)


@njit(inline="always")
def _inlined_twice(x):
    return x * 2.0 + 1.0


@njit  # not cached: each run compiles it through the installed inliner
def _uses_inlined(x):
    return _inlined_twice(x) + _inlined_twice(x + 1.0)


def test_installed_inliner_compiles_the_same_results():
    _inlining.install()
    from numba.core.inline_closurecall import InlineWorker

    assert getattr(InlineWorker.run_untyped_passes, "memoised", False)
    _inlining.install()  # once only
    assert _uses_inlined(np.float64(2.0)) == (2.0 * 2 + 1) + (3.0 * 2 + 1)
