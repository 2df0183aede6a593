"""The one place Numba options live.

``cache=True`` so a second process loads compiled kernels from disk instead of compiling;
``error_model="numpy"`` so that ``1/0`` in the slab test gives inf instead of raising;
``fastmath`` stays off: the accelerators must reproduce brute force bit for bit, and
reassociation would let the same intersection give different t on different code paths.
"""

from numba import njit as _njit

OPTIONS = {"cache": True, "error_model": "numpy", "fastmath": False, "nogil": True}


def jit(fn=None, **extra):
    """``@jit`` / ``@jit(parallel=True)``: numba.njit with the project's options."""
    opts = dict(OPTIONS, **extra)
    if fn is None:
        return lambda f: _njit(**opts)(f)
    return _njit(**opts)(fn)
