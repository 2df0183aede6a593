"""The lanes of a ray packet (:mod:`scanray.accel.bvh_packet`): one box against all its
rays as 8-wide vector slab tests, the rays hit coming back as a 64-bit mask, and the index
of a mask's lowest set bit (LLVM IR written out).

Numba's loop over the rays of a packet did not vectorise (the ray rows and the stores of
the hit flags may alias, and a bit mask built with shifts is a scalar chain), so the
lanes are written here as ``<8 x double>`` operations, eight rays an iteration, skipping
the groups of eight that have no ray left (deep in the tree a packet's live rays sit in
one or two rows of its 8 x 8 pixels). Each lane computes the entry and exit of
:func:`scanray.accel.bvh_simd.slab4` for its ray, operation for operation (same IEEE
operations, no fast-math flags), so a packet visits a node for a ray exactly when that
ray's own walk could have (Wald, Slusallek, Benthin and Wagner 2001, "Interactive
Rendering with Coherent Ray Tracing": SIMD over the rays of a packet instead of over the
children of a node).
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

#: Rays a packet (a block of 8 x 8 pixels), the bits of a mask
LANES = 64
#: Rays a vector operation
WIDTH = 8
#: Rows of a packet's ray buffer (a (ROWS * LANES,) float64 array, row r at r * LANES):
#: origin, direction, inverse direction for the near planes, the same scaled for the far
#: planes (bvh._ray_setup), the current end of the interval (the closest hit so far, or
#: the shadow ray's length), the hit's barycentrics
ROW_O, ROW_D, ROW_INV, ROW_FAR, ROW_T, ROW_U, ROW_V = 0, 3, 6, 9, 12, 13, 14
ROWS = 15
#: Its size, a literal for the kernels' fixed-size buffers (_stack.py)
BUFFER = ROWS * LANES

_F64V = ir.VectorType(ir.DoubleType(), WIDTH)


def _splat(builder, x):
    v = ir.Constant(_F64V, ir.Undefined)
    for k in range(WIDTH):
        v = builder.insert_element(v, x, ir.Constant(ir.IntType(32), k))
    return v


@intrinsic
def slab_lanes(typingctx, R, live, bounds, tmin):
    """The masks of the rays of ``live`` (uint64, bit p ray p) that hit each of a node's
    four child boxes: bit p of mask c set where ray p's slab interval of box c, clipped to
    [tmin, R[ROW_T]], is not empty. ``bounds``: 24 float64, box c's near planes
    (x, y, z) then its far planes at 6 c. ``R``: the packet's ray buffer (module doc).
    A group of eight rays is loaded once for the four boxes."""
    if not (isinstance(R, types.Array) and R.dtype == types.float64 and R.ndim == 1
            and isinstance(bounds, types.UniTuple) and len(bounds) == 24):
        return None
    ret = types.UniTuple(types.uint64, 4)
    sig = ret(R, types.uint64, types.UniTuple(types.float64, 24), types.float64)

    def codegen(context, builder, sig, args):
        ary = context.make_array(sig.args[0])(context, builder, args[0])
        i64 = ir.IntType(64)
        base = ary.data
        b = [_splat(builder, x) for x in cgutils.unpack_tuple(builder, args[2])]
        lo = _splat(builder, args[3])
        inf = ir.Constant(_F64V, float("inf"))
        live = args[1]
        acc = [cgutils.alloca_once_value(builder, ir.Constant(i64, 0)) for _ in range(4)]

        def row(r, off):
            p = builder.gep(base, [builder.add(ir.Constant(i64, r * LANES), off)])
            return builder.load(builder.bitcast(p, _F64V.as_pointer()), align=8)

        def pick_gt(a, c):  # a if a > c else c
            return builder.select(builder.fcmp_ordered(">", a, c), a, c)

        def pick_lt(a, c):  # a if a < c else c
            return builder.select(builder.fcmp_ordered("<", a, c), a, c)

        def group(off):
            o = [row(ROW_O + k, off) for k in range(3)]
            inv = [row(ROW_INV + k, off) for k in range(3)]
            far = [row(ROW_FAR + k, off) for k in range(3)]
            tmax = row(ROW_T, off)
            for c in range(4):
                bc = b[6 * c:6 * c + 6]
                t0 = lo
                for k in range(3):
                    t0 = pick_gt(builder.fmul(builder.fsub(bc[k], o[k]), inv[k]), t0)
                tf = inf
                for k in range(3):
                    tf = pick_lt(builder.fmul(builder.fsub(bc[3 + k], o[k]), far[k]), tf)
                hit = builder.and_(builder.fcmp_ordered("<=", t0, tf),
                                   builder.fcmp_ordered("<=", t0, tmax))
                bits = builder.zext(builder.bitcast(hit, ir.IntType(WIDTH)), i64)
                builder.store(builder.or_(builder.load(acc[c]), builder.shl(bits, off)),
                              acc[c])

        with cgutils.for_range(builder, ir.Constant(i64, LANES // WIDTH)) as loop:
            off = builder.mul(loop.index, ir.Constant(i64, WIDTH))
            some = builder.and_(builder.lshr(live, off), ir.Constant(i64, (1 << WIDTH) - 1))
            with builder.if_then(builder.icmp_unsigned("!=", some, ir.Constant(i64, 0))):
                group(off)
        return context.make_tuple(builder, ret, [builder.and_(builder.load(a), live)
                                                 for a in acc])

    return sig, codegen


@intrinsic
def lowest_bit(typingctx, m):
    """Index of the lowest set bit of the uint64 ``m`` (``m`` != 0; ``llvm.cttz``)."""
    sig = types.int64(types.uint64)

    def codegen(context, builder, sig, args):
        i64 = ir.IntType(64)
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(i64, [i64, ir.IntType(1)]), "llvm.cttz.i64")
        return builder.call(fn, [args[0], ir.Constant(ir.IntType(1), 1)])

    return sig, codegen
