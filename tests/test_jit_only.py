"""Jitted code calls a project function through its twin without a CPython wrapper
(scanray._jit.jit_only); Python calls the function itself, wrapper and all."""

import numpy as np
import pytest
from numba import config

from scanray._jit import jit, jit_only

pytestmark = [pytest.mark.skipif(config.DISABLE_JIT, reason="compiled code only"),
              pytest.mark.usefixtures("empty_kernel_cache")]  # they count compiles


@jit
def _leaf(a, i):
    return a[i] * 2.0


@jit
def _caller(a):
    s = 0.0
    for i in range(a.shape[0]):
        s += _leaf(a, i)
    return s


def _has_wrapper(cres) -> bool:
    return cres.library.get_pointer_to_function(cres.fndesc.llvm_cpython_wrapper_name) != 0


def test_jitted_callers_compile_the_twin_python_the_function():
    a = np.arange(5.0)
    assert _caller(a) == 20.0
    twin = jit_only(_leaf)
    assert twin is not _leaf and twin is jit_only(_leaf)
    assert twin.py_func.__qualname__ == "_leaf__jit"
    assert not _leaf.overloads  # only its twin was compiled, for the caller
    [cres] = twin.overloads.values()
    assert not _has_wrapper(cres)
    assert _leaf(a, 3) == 6.0  # a Python call compiles the function itself, with a wrapper
    [cres] = _leaf.overloads.values()
    assert _has_wrapper(cres)
    # a twin has no twin of its own; the callers' own wrappers are there
    assert jit_only(twin) is twin
    assert all(_has_wrapper(c) for c in _caller.overloads.values())
