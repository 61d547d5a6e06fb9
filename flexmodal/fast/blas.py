"""BLAS matrix products called from compiled code: the fast path's dense blocks.

Two products of the closed loop are dense blocks: the Galerkin plant's input map (its acceleration
rows against the 2 + nq forces, 33 x 164 at N = 32) and its mode shapes at the nodes (the sensor
field block, :func:`flexmodal.fast.model.field_block`).  A numba loop cannot vectorise a row's dot
product without reassociating the sum (``fastmath``), and a column sweep reloads and stores the
output for every column; BLAS's kernels block for registers and cache.  Measured on the packed
N = 32 model (throwaway script, min of 7 x 20 000 calls): the input map 1.28 -> 0.46 us, the three
fields 1.8 -> 0.7 us.

The calls go to the BLAS that numba's own ``np.dot`` uses (SciPy's ``cython_blas``, through the
symbols ``numba_xxgemv`` and ``numba_xxgemm`` of numba's helper library), as LLVM calls generated
by two intrinsics: nothing is allocated, no shape checks are compiled (a numba ``np.dot`` compiled
~0.9 s more in the first process) and the cache stays valid across processes (a symbol, not an
address).

OpenBLAS runs a product in several threads above a size: ``m n >= 2304 x 4`` for gemv,
``m n k >= 65536 x 4`` for gemm (``interface/gemv.c``, ``interface/gemm.c``, the default
``GEMM_MULTITHREAD_THRESHOLD`` of 4).  A right-hand side evaluation takes a few microseconds and a
sweep runs one simulation per core, so waking BLAS threads would cost more than it saves:
:func:`gemv_rows` splits a larger block into row chunks below :data:`GEMV_SINGLE_THREAD` entries
(each row's dot product is the same whichever chunk holds it).  The field block's gemm stays far
below its threshold (3 x 162 x 64 = 31 104 at N = 64).
"""

from __future__ import annotations

import numba
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic
from numba.np.linalg import ensure_blas

__all__ = ["gemm_acc", "gemv_rows", "GEMV_SINGLE_THREAD"]

ensure_blas()  # SciPy's BLAS (a core dependency): a clear ImportError here rather than in a kernel

#: Entries (rows x columns) below which OpenBLAS runs a gemv in the calling thread.
GEMV_SINGLE_THREAD = 2304 * 4

_char = ir.IntType(8)
_void_p = ir.IntType(8).as_pointer()


def _data(context, builder, ty, value):
    """The data pointer of an array argument, as ``void *``."""
    return builder.bitcast(context.make_array(ty)(context, builder, value).data, _void_p)


def _slot(context, builder, ty, value):
    """A stack slot holding a float64 (BLAS takes alpha and beta by reference)."""
    v = context.cast(builder, value, ty, types.float64)
    return builder.bitcast(cgutils.alloca_once_value(builder, v), _void_p)


@intrinsic
def _gemv(typingctx, a, x, y, rows, cols):
    """``y[:rows] += A @ x[:cols]``, ``A`` (rows, cols) row-major from ``a``'s first entry (see
    :func:`gemv_rows`); returns the BLAS wrapper's status (0; -1 if SciPy's BLAS could not be loaded)."""
    sig = types.int32(a, x, y, rows, cols)

    def codegen(context, builder, signature, args):
        intp = context.get_value_type(types.intp)
        fnty = ir.FunctionType(ir.IntType(32), [_char, _char, intp, intp, _void_p, _void_p, intp, _void_p,
                                                _void_p, _void_p])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "numba_xxgemv")
        ta, tx, ty, tr, tc = signature.args
        r = context.cast(builder, args[3], tr, types.intp)
        c = context.cast(builder, args[4], tc, types.intp)
        one = _slot(context, builder, types.float64, context.get_constant(types.float64, 1.0))
        # row-major (rows, cols) is column-major (cols, rows) with leading dimension cols: y = A^T x
        a_p, x_p, y_p = (_data(context, builder, t, v) for t, v in zip((ta, tx, ty), args[:3], strict=True))
        return builder.call(fn, (ir.Constant(_char, ord("d")), ir.Constant(_char, ord("t")), c, r, one,
                                 a_p, c, x_p, one, y_p))

    return sig, codegen


@intrinsic
def _gemm(typingctx, a, b, c, m, k, n, beta):
    """``C = A @ B + beta C`` (see :func:`gemm_acc`); returns the BLAS wrapper's status."""
    sig = types.int32(a, b, c, m, k, n, beta)

    def codegen(context, builder, signature, args):
        intp = context.get_value_type(types.intp)
        fnty = ir.FunctionType(ir.IntType(32), [_char, _char, _char, intp, intp, intp, _void_p, _void_p, intp,
                                                _void_p, intp, _void_p, _void_p, intp])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "numba_xxgemm")
        ta, tb, tc, tm, tk, tn, tbeta = signature.args
        mm = context.cast(builder, args[3], tm, types.intp)
        kk = context.cast(builder, args[4], tk, types.intp)
        nn = context.cast(builder, args[5], tn, types.intp)
        one = _slot(context, builder, types.float64, context.get_constant(types.float64, 1.0))
        bt = _slot(context, builder, tbeta, args[6])
        no = ir.Constant(_char, ord("n"))
        # row-major C = A B is column-major C^T = B^T A^T: gemm(n, n, n, m, k, B, n, A, k, beta, C, n)
        a_p, b_p, c_p = (_data(context, builder, t, v) for t, v in zip((ta, tb, tc), args[:3], strict=True))
        return builder.call(fn, (ir.Constant(_char, ord("d")), no, no, nn, mm, kk, one, b_p, nn, a_p, kk, bt,
                                 c_p, nn))

    return sig, codegen


@numba.njit(cache=True, error_model="numpy", inline="always")
def gemm_acc(a, b, c, m, k, n, beta):
    """``C = A @ B + beta C`` for row-major ``A`` (m, k), ``B`` (k, n), ``C`` (m, n) from the first
    entries of the float64 1-D arrays ``a``, ``b``, ``c`` (contiguous views: their first entries are
    where the data start).  Returns the BLAS wrapper's status (0; -1 if SciPy's BLAS could not be
    loaded)."""
    return _gemm(a, b, c, m, k, n, beta)


@numba.njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def gemv_rows(a, x, y, rows, cols):
    """``y[:rows] += A @ x[:cols]`` with ``A`` (rows, cols) row-major from ``a``'s first entry
    (float64 1-D arrays, contiguous views), one BLAS gemv per row chunk of fewer than
    :data:`GEMV_SINGLE_THREAD` entries (one chunk up to that size): OpenBLAS then never wakes its
    threads for it."""
    step = max(1, (GEMV_SINGLE_THREAD - 1) // max(cols, 1))
    r = 0
    while r < rows:
        nr = min(step, rows - r)
        _gemv(a[r * cols:], x, y[r:], nr, cols)
        r += nr
