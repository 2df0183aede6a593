"""The four slab tests of a 4-wide BVH node as one vector computation, and a prefetch of the
nodes and leaves put on the stack (LLVM IR written out).

Numba hands LLVM one scalar slab test per child; LLVM's SLP vectoriser did not merge the
four (Numba 0.68, LLVM 22: ~60 scalar float instructions a node visit, each bound loaded
on its own and widened with ``vcvtss2sd``). :func:`slab4` emits the same arithmetic on
``<4 x double>`` vectors instead: the four float32 bounds of each plane are one 16-byte
load, widened together, and the children hit come back as a 4-bit mask (one compare into
a mask register), so the walk branches once on the mask rather than once per child (the
single-ray traversal of Wald et al. 2014, "Embree: A Kernel Framework for Efficient CPU
Ray Tracing": one SIMD box test a node, a movemask, then a branch on the hits).
The children's walk codes are decoded in the same pass, from loads that do not wait on
the box test. Which child a walk takes next is left to branches on the mask (bvh.closest):
a branch is predicted, so the next node's loads start before this node's test is done,
where a value computed from the mask (a compressed lane, a sorted stack) made every visit
wait for the one before: packing the lowest child hit out with ``vpcompressq`` was 9 %
slower on the bunny's primary rays than a branch on the slot, and sorting the children
with a network of selects 40 % slower on the spheres-100,000 scene.

Each lane computes the same entry distance as :func:`scanray.accel.bvh._interval`,
operation for operation (same IEEE operations, no fast-math flags), and the same hit/miss
decision: the exit is clipped to tmax there and the entry compared with it; here the
entry is compared with the unclipped exit and with tmax, and both must hold (the same
for every exit, NaN included: both forms then miss), which takes one step off the
longest chain of dependent operations of a visit. The exits are robust by the inverse
direction they use, scaled once a ray (``bvh._ray_setup``, tolerances.SLAB_ROBUST), so a
visit spends no operation on widening them.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

_F32X4 = ir.VectorType(ir.FloatType(), 4)
_F64X4 = ir.VectorType(ir.DoubleType(), 4)


def _splat(builder, x):
    """A <4 x double> holding x in every lane."""
    v = ir.Constant(_F64X4, ir.Undefined)
    for k in range(4):
        v = builder.insert_element(v, x, ir.Constant(ir.IntType(32), k))
    return v


@intrinsic
def slab4(typingctx, bx, i, nx, ny, nz, fx, fy, fz, ox, oy, oz, ix, iy, iz, jx, jy, jz, tmin,
          tmax):
    """``(mask, (t0, t1, t2, t3), (k0, k1, k2, k3))`` of the ray against the four
    child boxes of node row ``i`` of ``bx`` (the (m, 16) float64 node rows ``A[1]``, bvh
    module doc; read in place): bit c of ``mask`` set where child c's slab interval
    clipped to [tmin, tmax] is not empty, t_c its entry distance, k_c its walk code (its
    node row (>= 0) for an inner child, ``-1 - (first * 65536 + count)`` for a leaf of
    records [first, first + count)). ``nx``..``fz`` are the first columns of the near and
    far planes per axis (``_ray_setup``), (ox, oy, oz) the origin, (ix, iy, iz) the
    inverse direction for the near planes and (jx, jy, jz) the scaled one for the far
    planes."""
    if not (isinstance(bx, types.Array) and bx.dtype == types.float64 and bx.ndim == 2
            and bx.layout == "C"):
        return None
    ret = types.Tuple((types.int64, types.UniTuple(types.float64, 4),
                       types.UniTuple(types.int64, 4)))
    sig = ret(bx, i, nx, ny, nz, fx, fy, fz, ox, oy, oz, ix, iy, iz, jx, jy, jz, tmin, tmax)

    def codegen(context, builder, sig, args):
        ary = context.make_array(sig.args[0])(context, builder, args[0])
        i64 = ir.IntType(64)
        # the scalar arguments: the row and the six plane columns as int64, the rest float64
        cast = [context.cast(builder, a, t, types.int64 if n < 7 else types.float64)
                for n, (a, t) in enumerate(zip(args[1:], sig.args[1:], strict=True))]
        cols = cast[1:7]
        f64 = cast[7:18]
        row = builder.mul(cast[0], cgutils.unpack_tuple(builder, ary.strides)[0])
        base = builder.gep(builder.bitcast(ary.data, ir.IntType(8).as_pointer()), [row])
        org = [_splat(builder, f64[k]) for k in range(3)]
        inv = [_splat(builder, f64[3 + k]) for k in range(6)]

        def plane(col, axis, inv):
            """(bound - o) * inv of the four children on plane column ``col``."""
            p = builder.gep(base, [builder.mul(col, ir.Constant(i64, 4))])
            v = builder.load(builder.bitcast(p, _F32X4.as_pointer()), align=4)
            return builder.fmul(builder.fsub(builder.fpext(v, _F64X4), org[axis]), inv)

        def pick_gt(a, b):  # a if a > b else b
            return builder.select(builder.fcmp_ordered(">", a, b), a, b)

        def pick_lt(a, b):  # a if a < b else b
            return builder.select(builder.fcmp_ordered("<", a, b), a, b)

        tx0, ty0, tz0 = (plane(cols[k], k, inv[k]) for k in range(3))
        tx1, ty1, tz1 = (plane(cols[3 + k], k, inv[3 + k]) for k in range(3))
        t0 = pick_gt(tx0, _splat(builder, f64[9]))
        t0 = pick_gt(ty0, t0)
        t0 = pick_gt(tz0, t0)
        tf = pick_lt(tx1, ir.Constant(_F64X4, float("inf")))
        tf = pick_lt(ty1, tf)
        tf = pick_lt(tz1, tf)
        hit = builder.and_(builder.fcmp_ordered("<=", t0, tf),
                           builder.fcmp_ordered("<=", t0, _splat(builder, f64[10])))
        mask = builder.zext(builder.bitcast(hit, ir.IntType(4)), i64)
        i32 = ir.IntType(32)
        ts = context.make_tuple(builder, sig.return_type.types[1],
                                [builder.extract_element(t0, ir.Constant(i32, k))
                                 for k in range(4)])
        # walk codes: int32 columns 24..27 the targets, 28..29 the four 16-bit leaf sizes
        v4 = ir.VectorType(i64, 4)
        tgt = builder.load(builder.bitcast(builder.gep(base, [ir.Constant(i64, 96)]),
                                           ir.VectorType(i32, 4).as_pointer()), align=4)
        tgt = builder.sext(tgt, v4)
        cnt = builder.load(builder.bitcast(builder.gep(base, [ir.Constant(i64, 112)]),
                                           ir.VectorType(ir.IntType(16), 4).as_pointer()),
                           align=2)
        cnt = builder.zext(cnt, v4)
        leaf = builder.sub(ir.Constant(v4, -1),
                           builder.add(builder.mul(tgt, ir.Constant(v4, 65536)), cnt))
        codes = builder.select(builder.icmp_unsigned("==", cnt, ir.Constant(v4, 0)), tgt,
                               leaf)
        ks = context.make_tuple(builder, sig.return_type.types[2],
                                [builder.extract_element(codes, ir.Constant(i32, k))
                                 for k in range(4)])
        return context.make_tuple(builder, sig.return_type, [mask, ts, ks])

    return sig, codegen


@intrinsic
def prefetch_row(typingctx, ary, i, lines):
    """Ask the cache for the first ``lines`` (a literal) 64-byte lines of row ``i`` of the 2-D
    array ``ary`` (``llvm.prefetch``: a read, kept at every cache level). Only a hint: a
    row the walk puts on its stack is on its way while the nearer children are walked
    (incoherent rays miss the L2 on most nodes and leaves: ~20% of a profile's samples
    sat on the first load of a node's boxes)."""
    if not (isinstance(ary, types.Array) and ary.ndim == 2
            and isinstance(lines, types.IntegerLiteral)):
        return None
    n = lines.literal_value

    def codegen(context, builder, sig, args):
        a = context.make_array(sig.args[0])(context, builder, args[0])
        row = builder.mul(context.cast(builder, args[1], sig.args[1], types.int64),
                          cgutils.unpack_tuple(builder, a.strides)[0])
        i8p = ir.IntType(8).as_pointer()
        p = builder.gep(builder.bitcast(a.data, i8p), [row])
        i32 = ir.IntType(32)
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32]),
            "llvm.prefetch.p0")
        for k in range(n):
            q = builder.gep(p, [ir.Constant(ir.IntType(64), 64 * k)])
            builder.call(fn, [q, ir.Constant(i32, 0), ir.Constant(i32, 3), ir.Constant(i32, 1)])
        return context.get_dummy_value()

    return types.void(ary, i, lines), codegen
