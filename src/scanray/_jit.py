"""The one place Numba options live.

``cache=True`` so a second process loads compiled kernels from disk instead of compiling;
``error_model="numpy"`` so that ``1/0`` in the slab test gives inf instead of raising;
``fastmath`` stays off: the accelerators must reproduce brute force bit for bit, and
reassociation would let the same intersection give different t on different code paths.

Kernels are compiled WITHOUT Numba's reference-counting runtime (``_nrt=False``) unless
they ask for it with ``@jit(nrt=True)``: with it, every call that passes the scene tuple
increfs and decrefs each of its ~20 arrays (measured: 350 ns a call instead of 10 ns,
which was most of a ray's cost). The price: such kernels cannot allocate arrays, so
scratch memory (ray stacks, traversal stacks) is allocated in NumPy by the caller and
passed in. Only build kernels and one-off entry points use ``nrt=True``.

Even without NRT, a call that LLVM does not inline and that passes the scene tuple costs
~65 ns (the tuple's array structs are copied); the few functions called once per
primitive test or per ray with it (``intersect_prim``, the accelerator dispatch) are
inlined by Numba itself with ``@jit(inline="always")`` (measured: 13 ns a sphere test
through ``intersect_prim`` instead of 77 ns).
"""

from numba import njit as _njit

OPTIONS = {"cache": True, "error_model": "numpy", "fastmath": False, "nogil": True}


def jit(fn=None, *, nrt: bool = False, **extra):
    """``@jit`` / ``@jit(parallel=True)`` / ``@jit(nrt=True)``: numba.njit with the
    project's options; ``nrt=True`` for kernels that allocate arrays."""
    opts = dict(OPTIONS, _nrt=nrt, **extra)
    if fn is None:
        return lambda f: _njit(**opts)(f)
    return _njit(**opts)(fn)
