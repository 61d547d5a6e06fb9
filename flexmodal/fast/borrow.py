"""Arrays without reference counting inside the compiled loops.

Every numba array carries a pointer to its memory's reference count, and every view of it (a row
``K[s]``, a slice ``fv[a:b]``) takes and drops that count with an atomic instruction.  The closed
loop takes a few dozen views an evaluation (the work array's parts, the model's parameter blocks,
the stepper's stage rows): on the N = 32 paper run the count updates were ~7 % of the run's CPU
time (``perf``: numba's ``NRT_incref``/``NRT_decref``).  :func:`borrowed` gives the same array with
no count (a NULL meminfo, which numba's reference counting skips), so views of it cost nothing.

Only for arrays that stay alive for the whole call by another reference: the compiled functions
apply it to their arguments (the caller holds them), never to an array they allocate themselves
(numba frees a local array after its last use, whatever borrows it).
"""

from __future__ import annotations

from numba.extending import intrinsic
from numba.np.arrayobj import populate_array

__all__ = ["borrowed"]


@intrinsic
def _borrowed(typingctx, arr):
    """:data:`borrowed` (the intrinsic's definition)."""
    sig = arr(arr)

    def codegen(context, builder, signature, args):
        ty = signature.args[0]
        src = context.make_array(ty)(context, builder, args[0])
        out = context.make_array(ty)(context, builder)
        populate_array(out, data=src.data, shape=src.shape, strides=src.strides, itemsize=src.itemsize,
                       meminfo=None)
        return out._getvalue()

    return sig, codegen


#: ``borrowed(arr)``: ``arr`` (same type, data, shape and strides) without its reference count (see
#: the module: only for an array the caller keeps alive for the whole call).  A numba intrinsic, used
#: directly (an inline wrapper with a docstring, at ~17 call sites, cost ~0.5 s of compile time).
borrowed = _borrowed
