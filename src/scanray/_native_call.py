"""A parallel kernel that calls its loop body by address: the body compiled once.

Numba turns a ``prange`` loop into four code libraries (the loop body as a gufunc, two
wrappers and the kernel), and a library holds its own copy of all it calls: each of them
optimised the whole inlined trace again and generated its machine code again, ~6.4 s of
the first default render's ~28 s compile (docs/startup.md). Here the loop body is an
ordinary jitted function, compiled, optimised and turned into machine code once, and the
parallel kernel calls it through its address, given as an argument when it runs
(:func:`address`): those four libraries hold a call, not the body.

Because the address arrives at run time, the cached parallel kernel does not depend on
another library being loaded first, and one parallel kernel serves every body with the
same arguments (the stratified and the adaptive tile loop, any accelerator with the same
tuple types). A call costs one copy of the arguments per iteration (a tile of 256 pixels
here), where the body's own calls stay inlined.

The call is Numba's own calling convention for the body's native function (what one
jitted function uses to call another): ``status = fn(&ret, &excinfo, args...)``. The
body must not raise (the render's tile loops do not: no NRT, bounds unchecked, NumPy's
error model); a status it returned would be ignored.
"""

from __future__ import annotations

from numba import config, types
from numba._dispatcher import compute_fingerprint
from numba.core import cgutils, compiler
from numba.extending import intrinsic

from scanray._jit import jit_only


class NoAliasCompiler(compiler.Compiler):
    """Numba's compiler, with the function's array arguments marked ``noalias``: what
    Numba's parfor lowering gives a loop body whose arguments it found not to alias."""

    def __init__(self, typingctx, targetctx, library, args, return_type, flags, locals):
        flags = flags.copy()
        flags.noalias = True
        super().__init__(typingctx, targetctx, library, args, return_type, flags, locals)


#: the type of the index :func:`call_at` passes its body after the arguments
INDEX = types.int64

_addresses: dict = {}  # (body, fingerprint of the arguments' types) -> address


def body_signature(body, args: tuple) -> tuple:
    """The types ``body`` (a dispatcher) is compiled for to be called by :func:`call_at`
    with ``args``: theirs, then :data:`INDEX`."""
    return (*(body.typeof_pyval(a) for a in args), INDEX)


def address(body, args: tuple) -> int:
    """The address of ``body``'s native code for the types of ``args`` followed by an
    :data:`INDEX` (what :func:`call_at` calls it with), compiled or loaded from the cache
    first. ``body`` itself under NUMBA_DISABLE_JIT.

    Remembered by the fingerprint Numba's dispatcher computes for its own type lookup
    (dtype, dimensions, layout, writability of every array): typing the ~50 arrays of a
    render's arguments took ~1 ms, and a render runs its tiles in ~30 batches."""
    if config.DISABLE_JIT:
        return body
    body = jit_only(body)  # called by address: no CPython wrapper needed
    try:
        key = (body, compute_fingerprint(args))
    except (TypeError, ValueError):  # a value without a fingerprint: typed every time
        key = None
    else:
        if key in _addresses:
            return _addresses[key]
    sig = body_signature(body, args)
    body.compile(sig)  # a no-op once compiled
    cres = body.overloads[sig]
    addr = cres.library.get_pointer_to_function(cres.fndesc.llvm_func_name)
    if key is not None:
        _addresses[key] = addr
    return addr


if config.DISABLE_JIT:

    def call_at(fn, args, i):
        """``fn(*args, i)`` (plain Python under NUMBA_DISABLE_JIT)."""
        fn(*args, i)

else:

    @intrinsic
    def call_at(typingctx, fn, args, i):
        """``fn(*args, i)`` where ``fn`` is the :func:`address` of a jitted function that
        returns nothing, typed for ``args``' types and an :data:`INDEX` ``i``."""
        if not (isinstance(fn, types.Integer) and isinstance(args, types.BaseTuple)
                and isinstance(i, types.Integer)):
            return None
        argtys = (*args.types, INDEX)

        def codegen(context, builder, signature, llargs):
            fnty = context.call_conv.get_function_type(types.none, argtys)
            ptr = builder.inttoptr(llargs[0], fnty.as_pointer())
            vals = [*cgutils.unpack_tuple(builder, llargs[1], len(args.types)),
                    context.cast(builder, llargs[2], i, INDEX)]
            context.call_conv.call_function(builder, ptr, types.none, argtys, vals)
            return context.get_dummy_value()

        return types.none(fn, args, i), codegen
