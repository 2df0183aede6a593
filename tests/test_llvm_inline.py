"""``@jit(inline="llvm")`` (scanray._llvm_inline): compiled once whatever the call sites,
inlined by LLVM into each caller, same results."""

import math

import numba
import pytest
from numba import config

from scanray import _llvm_inline
from scanray._jit import jit, jit_only, renamed

pytestmark = [pytest.mark.skipif(config.DISABLE_JIT, reason="compiled code only"),
              pytest.mark.usefixtures("empty_kernel_cache")]  # they count compiles


def _series_py(x, flip):
    """Large enough (a dozen calls into libm) that LLVM does not inline it by itself."""
    s = (math.sin(x) + math.cos(2.0 * x) + math.tan(3.0 * x) + math.exp(-x)
         + math.log1p(x * x) + math.atan(x) + math.sinh(0.5 * x) + math.cosh(0.25 * x)
         + math.erf(x) + math.expm1(x) + math.asinh(x) + math.atan2(x, 3.0))
    return -s if flip else s


_scaled = jit(inline="llvm")(renamed(_series_py, "marked"))
_plain = jit(renamed(_series_py, "plain"))


@jit
def _two_sites(x, flip):
    # one site with a literal argument, one with a variable: one compile of _scaled
    return _scaled(x, False) + _scaled(x + 1.0, flip)


@jit
def _two_plain_sites(x, flip):
    return _plain(x, flip) + _plain(x + 1.0, flip)


@jit
def _literal_plain(x):
    return _plain(x, False)


_numba_plain = numba.njit(renamed(_series_py, "numba"))


@numba.njit
def _numba_literal(x):
    return _numba_plain(x, False) + _numba_plain(x, x > 0.0)


def _calls(ir: str, name: str) -> int:
    return sum(1 for line in ir.splitlines() if " call " in line and name in line)


def test_compiled_once_and_inlined_at_every_site():
    assert _two_sites(1.5, True) == _series_py(1.5, False) + _series_py(2.5, True)
    # jitted code calls the twin without a CPython wrapper (_jit.jit_only), marked as well
    scaled = jit_only(_scaled)
    assert len(scaled.signatures) == 1  # the literal False typed as bool
    assert _llvm_inline.is_marked(_scaled.py_func) and _llvm_inline.is_marked(scaled.py_func)
    ir = _two_sites.inspect_llvm(_two_sites.signatures[0])
    assert _calls(ir, "_series_py__marked") == 0
    # every project function is typed plainly: one compile for a literal and a variable
    assert _two_plain_sites(1.5, True) == _series_py(1.5, True) + _series_py(2.5, True)
    _literal_plain(1.5)
    assert len(jit_only(_plain).signatures) == 1
    # where Numba itself compiles again for the literal
    _numba_literal(1.5)
    assert len(_numba_plain.signatures) == 2


def test_marks_the_definitions_of_marked_functions_only():
    from llvmlite import binding as ll

    mod = ll.parse_assembly("""
        define double @_ZN7scanray1m6markedB2v1E(double %x) { ret double %x }
        define double @_ZN7scanray1m8marked_2B2v2E(double %x) { ret double %x }
        define double @_ZN7scanray1m5otherE(double %x) { ret double %x }
        declare double @_ZN7scanray1m6markedB2v9E(double)
    """)

    class Fn:
        __module__ = "scanray.m"
        __qualname__ = "marked"

    _llvm_inline.mark(Fn)
    try:
        assert _llvm_inline.mark_module(mod) == 1
    finally:
        _llvm_inline._names.remove(("scanray.m", "marked"))
    marked = {f.name for f in mod.functions if b"alwaysinline" in b" ".join(f.attributes)}
    assert marked == {"_ZN7scanray1m6markedB2v1E"}


def test_same_results_as_a_call():
    for x in (0.0, -0.0, 1e-300, 3.25, -0.75, math.nan):
        for flip in (False, True):
            a = _two_sites(x, flip)
            b = _plain(x, False) + _plain(x + 1.0, flip)
            assert (a == b) or (math.isnan(a) and math.isnan(b))


def test_prefixes_tell_names_apart():
    class Fn:
        __module__ = "scanray.accel.bvh"

    a, b = Fn(), Fn()
    a.__qualname__, b.__qualname__ = "closest__bvh", "closest"
    _llvm_inline.mark(a)
    try:
        prefix = _llvm_inline._prefix_table()[-1]
        assert prefix == "_ZN7scanray5accel3bvh12closest__bvh"
        assert _llvm_inline.is_marked(a) and not _llvm_inline.is_marked(b)
    finally:
        _llvm_inline._names.remove(("scanray.accel.bvh", "closest__bvh"))
