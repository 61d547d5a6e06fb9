"""A compiled loop's progress, read by another thread while the loop runs.

The DOP853 stepper runs a whole paper run in one call that releases the GIL, and a second thread
evaluates the samples it has written so far (:class:`flexmodal.fast.stepper.SampleFollower`).
The stepper writes each sample's row, then the sample count; the reader reads the count, then
the rows below it.  For that order to hold on any machine (and not to be reordered by the
compiler), the count is written with release and read with acquire semantics: :func:`publish`
and :func:`observed`, two LLVM atomic instructions (a plain store and load on x86-64).
"""

from __future__ import annotations

import numba
from numba.core import cgutils, types
from numba.extending import intrinsic

__all__ = ["publish", "observed"]


def _pointer(context, builder, aryty, ary, index):
    a = context.make_array(aryty)(context, builder, ary)
    return cgutils.get_item_pointer(context, builder, aryty, a, [index], wraparound=False)


@intrinsic
def _publish(typingctx, arr, index, value):
    """``arr[index] = value`` (int64) with release ordering: the stores before it are seen first."""
    if not (isinstance(arr, types.Array) and arr.dtype == types.int64):
        return None
    sig = types.void(arr, types.intp, types.int64)

    def codegen(context, builder, signature, args):
        ptr = _pointer(context, builder, signature.args[0], args[0], args[1])
        builder.store_atomic(args[2], ptr, ordering="release", align=8)
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def _observe(typingctx, arr, index):
    """``arr[index]`` (int64) with acquire ordering: the loads after it see what was stored before
    the matching :func:`publish`."""
    if not (isinstance(arr, types.Array) and arr.dtype == types.int64):
        return None
    sig = types.int64(arr, types.intp)

    def codegen(context, builder, signature, args):
        ptr = _pointer(context, builder, signature.args[0], args[0], args[1])
        return builder.load_atomic(ptr, ordering="acquire", align=8)

    return sig, codegen


#: ``publish(arr, i, v)``: ``arr[i] = v`` for an int64 array, with release ordering (compiled code).
publish = _publish


@numba.njit(cache=True, nogil=True)
def observed(arr, i):
    """``arr[i]`` of an int64 array with acquire ordering (callable from Python)."""
    return _observe(arr, i)
