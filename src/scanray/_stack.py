"""Fixed-size traversal stacks on the machine stack, for tree walks inside jitted queries.

A query such as ``bvh.closest`` runs once per ray and keeps its own stack of nodes still to
visit (pbrt-v4's ``nodesToVisit[64]``). ``np.empty(64)`` inside the query is a heap
allocation with reference counting, measured here at ~22 ns a call (Numba 0.68), a sizeable
part of a ~150 ns ray. These intrinsics instead reserve the array with LLVM ``alloca`` in
the caller's frame: no allocation, no reference count, freed on return. The arrays must not
escape the function that made them (never return or store them).
"""

from __future__ import annotations

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


def _alloca_array(dtype):
    """An intrinsic ``f(n)`` returning an (n,) C array of ``dtype`` backed by an ``alloca``
    slot, with no meminfo: usable in kernels compiled without NRT (see _jit.py), where
    ``numba.carray`` is refused because it returns an array not passed in."""
    arrty = types.Array(dtype, 1, "C")

    @intrinsic
    def alloca_array(typingctx, size):
        if not isinstance(size, types.IntegerLiteral):
            return None
        n = size.literal_value

        def codegen(context, builder, sig, args):
            # alloca_once places the slot in the entry block: one reservation per call
            ptr = cgutils.alloca_once(builder, context.get_value_type(dtype), size=n)
            ary = context.make_array(arrty)(context, builder)
            itemsize = context.get_abi_sizeof(context.get_value_type(dtype))
            intp = context.get_value_type(types.intp)
            context.populate_array(ary, data=ptr, shape=[intp(n)], strides=[intp(itemsize)],
                                   itemsize=intp(itemsize), meminfo=None)
            return ary._getvalue()

        return arrty(size), codegen

    return alloca_array


stack_i64 = _alloca_array(types.int64)
stack_i64.__doc__ = "An uninitialised (size,) int64 array on the machine stack; size literal."
stack_f64 = _alloca_array(types.float64)
stack_f64.__doc__ = "An uninitialised (size,) float64 array on the machine stack; size literal."
