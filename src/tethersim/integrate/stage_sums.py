"""Runge-Kutta stage sums a block of the state at a time, the sums in vector registers.

For a block of WIDTH elements from column i, the sums over the stages
j = index[:count], in that order,

    a_q = (((0 + w[j0] K[j0, i+q]) + w[j1] K[j1, i+q]) + ...),   q < WIDTH,

each term an exact fused multiply-add (llvm.fma: one rounding, as the
FMA-contracted axpy loops over the state, one per stage, always gave them). numba's
scalar code keeps such sums in memory, or in scalars that LLVM does not vectorise
across the loop over the stages; here they are VECTORS values of <LANES x double>:
each stage is read once, and what is made of the sums is stored once. The same
FMA sequence per element: the same bits.

- `stage_block(K, w, index, count, i, y, h, out)`: out[i+q] = fma(h, a_q, y[i+q]),
  a stage's input y + h sum (contracted, as it always was); `stage_block_narrow` the
  same on LANES elements (the elements after the last whole block, but fewer than
  LANES: a scalar sum there waits out each FMA's latency, stage after stage);
- `end_block(K, wb, we5, we3, index, count, i, y, h, atol, rtol, y_new, e)`: the
  step's end, three sums over the same stages (each stage read once for the
  three): y_new[i+q] = y[i+q] + h b_q rounded twice (no FMA, as the step's own
  arithmetic always made it), then DOP853's two error sums of squares,
  e[0] += (e5_q / sc_q)^2 and e[1] += (e3_q / sc_q)^2 in the order of q, each an
  FMA, with sc = fma(max(|y|, |y_new|), rtol, atol) (max as Python's: the second
  where it is the greater) — the loop over the elements they replace, contracted;
  `end_block_narrow` the same on LANES elements.

- `fma(a, b, c)`: a b + c rounded once (a scalar llvm.fma).

No bounds are checked: K is 2-d with contiguous rows (C-contiguous, or for
stage_block a view of some of the columns of such an array), the others 1-d
contiguous, index[:count] valid rows of K and i + WIDTH <= the state's size.
"""
from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.arrayobj import make_array

LANES = 8  # doubles in a vector
VECTORS = 4  # independent sums in flight: an FMA's latency is several of its issue slots
WIDTH = LANES * VECTORS

_I32 = ir.IntType(32)


def _is_array(t, ndim=1):
    return (isinstance(t, types.Array) and t.ndim == ndim and t.layout == "C"
            and t.dtype == types.float64)


def _is_rows(t):
    """A 2-d float64 array whose rows are contiguous: C-contiguous, or a view of some
    columns of one (layout "A"; the caller vouches for the contiguous rows)."""
    return (isinstance(t, types.Array) and t.ndim == 2 and t.layout in ("C", "A")
            and t.dtype == types.float64)


def _is_index(t):
    return (isinstance(t, types.Array) and t.ndim == 1 and t.layout == "C"
            and t.dtype == types.int64)


class _Code:
    """What the two intrinsics share: vector types, intrinsics, array access."""

    def __init__(self, context, builder):
        self.context, self.builder = context, builder
        self.intp = context.get_value_type(types.intp)
        self.vec = ir.VectorType(ir.DoubleType(), LANES)
        module = builder.module
        self.fma = cgutils.get_or_insert_function(
            module, ir.FunctionType(self.vec, [self.vec] * 3), f"llvm.fma.v{LANES}f64")
        self.fabs = cgutils.get_or_insert_function(
            module, ir.FunctionType(self.vec, [self.vec]), f"llvm.fabs.v{LANES}f64")
        self.sfma = cgutils.get_or_insert_function(
            module, ir.FunctionType(ir.DoubleType(), [ir.DoubleType()] * 3), "llvm.fma.f64")

    def array(self, ty, value):
        return make_array(ty)(self.context, self.builder, value)

    def index(self, value, ty):
        return self.context.cast(self.builder, value, ty, types.intp)

    def splat(self, x):
        v = cgutils.get_null_value(self.vec)
        for q in range(LANES):
            v = self.builder.insert_element(v, x, ir.Constant(_I32, q))
        return v

    def ptr(self, data, offset, v):
        """The vector v of a block at element offset of data."""
        p = self.builder.gep(data, [self.builder.add(offset, ir.Constant(self.intp, v * LANES))])
        return self.builder.bitcast(p, self.vec.as_pointer())

    def load(self, data, offset, v):
        return self.builder.load(self.ptr(data, offset, v), align=8)

    def store(self, value, data, offset, v):
        self.builder.store(value, self.ptr(data, offset, v), align=8)

    def sums(self, k_ty, k_val, weights, ix_arr, count, col, vectors=VECTORS):
        """The block's sums (module doc) for each weight array: [[vector] * vectors]."""
        b = self.builder
        k_arr = self.array(k_ty, k_val)
        # the row stride in elements (a C-contiguous array's: its row length)
        row = b.sdiv(cgutils.unpack_tuple(b, k_arr.strides, 2)[0], ir.Constant(self.intp, 8))
        zero = ir.Constant(self.vec, [0.0] * LANES)
        accs = [[cgutils.alloca_once_value(b, zero) for _ in range(vectors)] for _ in weights]
        with cgutils.for_range(b, count) as loop:
            j = b.load(b.gep(ix_arr.data, [loop.index]))
            splats = [self.splat(b.load(b.gep(w.data, [j]))) for w in weights]
            base = b.add(b.mul(j, row), col)
            for v in range(vectors):
                ks = self.load(k_arr.data, base, v)
                for splat, acc in zip(splats, accs):
                    b.store(b.call(self.fma, [splat, ks, b.load(acc[v])]), acc[v])
        return [[b.load(a) for a in acc] for acc in accs]


def _stage_block(vectors):
    """The stage_block intrinsic on `vectors` vectors of LANES elements."""

    def typer(typingctx, K, w, index, count, i, y, h, out):
        if not (_is_rows(K) and _is_array(w) and _is_index(index)
                and isinstance(count, types.Integer) and isinstance(i, types.Integer)
                and _is_array(y) and isinstance(h, types.Float) and _is_array(out)):
            return None

        def codegen(context, builder, sig, args):
            c = _Code(context, builder)
            col = c.index(args[4], sig.args[4])
            (acc,) = c.sums(sig.args[0], args[0], [c.array(sig.args[1], args[1])],
                            c.array(sig.args[2], args[2]), c.index(args[3], sig.args[3]), col,
                            vectors)
            y_data = c.array(sig.args[5], args[5]).data
            out_data = c.array(sig.args[7], args[7]).data
            hv = c.splat(context.cast(builder, args[6], sig.args[6], types.float64))
            for v in range(vectors):
                c.store(builder.call(c.fma, [hv, acc[v], c.load(y_data, col, v)]), out_data,
                        col, v)
            return context.get_dummy_value()

        return types.none(K, w, index, count, i, y, h, out), codegen

    return typer


def stage_block(typingctx, K, w, index, count, i, y, h, out):
    """out[i:i + WIDTH] = y + h sum_j w[j] K[j] on the block from i (module doc)."""
    return _stage_block(VECTORS)(typingctx, K, w, index, count, i, y, h, out)


def stage_block_narrow(typingctx, K, w, index, count, i, y, h, out):
    """stage_block on the LANES elements from i (module doc)."""
    return _stage_block(1)(typingctx, K, w, index, count, i, y, h, out)


stage_block = intrinsic(stage_block)
stage_block_narrow = intrinsic(stage_block_narrow)


def _end_block(vectors):
    """The end_block intrinsic on `vectors` vectors of LANES elements."""

    def typer(typingctx, K, wb, we5, we3, index, count, i, y, h, atol, rtol, y_new, e):
        if not (_is_array(K, 2) and _is_array(wb) and _is_array(we5) and _is_array(we3)
                and _is_index(index) and isinstance(count, types.Integer)
                and isinstance(i, types.Integer) and _is_array(y) and isinstance(h, types.Float)
                and _is_array(atol) and isinstance(rtol, types.Float) and _is_array(y_new)
                and _is_array(e)):
            return None

        def codegen(context, builder, sig, args):
            c = _Code(context, builder)
            col = c.index(args[6], sig.args[6])
            weights = [c.array(sig.args[k], args[k]) for k in (1, 2, 3)]
            accb, acc5, acc3 = c.sums(sig.args[0], args[0], weights, c.array(sig.args[4], args[4]),
                                      c.index(args[5], sig.args[5]), col,
                                      vectors)
            y_data = c.array(sig.args[7], args[7]).data
            atol_data = c.array(sig.args[9], args[9]).data
            new_data = c.array(sig.args[11], args[11]).data
            e_data = c.array(sig.args[12], args[12]).data
            f64 = types.float64
            hv = c.splat(context.cast(builder, args[8], sig.args[8], f64))
            rv = c.splat(context.cast(builder, args[10], sig.args[10], f64))
            e_ptrs = [builder.gep(e_data, [ir.Constant(c.intp, k)]) for k in (0, 1)]
            e5, e3 = (builder.load(p) for p in e_ptrs)
            for v in range(vectors):
                yv = c.load(y_data, col, v)
                # two roundings: a flag of no effect on fmul and fadd ('arcp' is about
                # division) keeps numba's fast-math pass, which flags only instructions
                # without any, from allowing their contraction in a fast-math caller
                new = builder.fadd(yv, builder.fmul(hv, accb[v], flags=("arcp",)),
                                   flags=("arcp",))
                c.store(new, new_data, col, v)
                ya, na = builder.call(c.fabs, [yv]), builder.call(c.fabs, [new])
                big = builder.select(builder.fcmp_ordered(">", na, ya), na, ya)
                sc = builder.call(c.fma, [big, rv, c.load(atol_data, col, v)])
                a5, a3 = builder.fdiv(acc5[v], sc), builder.fdiv(acc3[v], sc)
                for q in range(LANES):
                    x5 = builder.extract_element(a5, ir.Constant(_I32, q))
                    x3 = builder.extract_element(a3, ir.Constant(_I32, q))
                    e5 = builder.call(c.sfma, [x5, x5, e5])
                    e3 = builder.call(c.sfma, [x3, x3, e3])
            builder.store(e5, e_ptrs[0])
            builder.store(e3, e_ptrs[1])
            return context.get_dummy_value()

        return types.none(K, wb, we5, we3, index, count, i, y, h, atol, rtol, y_new, e), codegen

    return typer


def end_block(typingctx, K, wb, we5, we3, index, count, i, y, h, atol, rtol, y_new, e):
    """The step's end on the block from i (module doc): y_new[i:i + WIDTH], e[0:2] +=."""
    return _end_block(VECTORS)(typingctx, K, wb, we5, we3, index, count, i, y, h, atol, rtol,
                               y_new, e)


def end_block_narrow(typingctx, K, wb, we5, we3, index, count, i, y, h, atol, rtol, y_new, e):
    """end_block on the LANES elements from i (module doc)."""
    return _end_block(1)(typingctx, K, wb, we5, we3, index, count, i, y, h, atol, rtol,
                         y_new, e)


end_block = intrinsic(end_block)
end_block_narrow = intrinsic(end_block_narrow)


@intrinsic
def fma(typingctx, a, b, c):
    """a b + c, rounded once."""
    if not all(isinstance(x, types.Float) for x in (a, b, c)):
        return None

    def codegen(context, builder, sig, args):
        f64 = types.float64
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.DoubleType(), [ir.DoubleType()] * 3),
            "llvm.fma.f64")
        return builder.call(fn, [context.cast(builder, v, t, f64)
                                 for v, t in zip(args, sig.args)])

    return types.float64(a, b, c), codegen
