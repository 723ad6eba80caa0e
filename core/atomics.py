"""An atomic integer add for the kernel's parallel passes (Numba has none on the CPU).

The body pass and the force pass hand out their chunks to whichever thread is free
(``kernel_static._bodies_chunks``, the kernel's ``_contacts_forces_claimed``): each thread takes
its own block's chunks through a counter and, when done, takes what is left of the other
blocks' through theirs. Claiming a chunk is one ``fetch_add`` on that counter.
"""

from __future__ import annotations

from numba import types
from numba.core import cgutils
from numba.core.extending import intrinsic


@intrinsic
def fetch_add(typingctx, arr, index, value):
    """``old = arr[index]; arr[index] += value`` as one atomic operation; returns ``old``.

    ``arr``: a 1-d int64 array; ``index``, ``value``: integers. Relaxed ("monotonic") order:
    the counter only has to hand every chunk to exactly one thread; what a chunk writes is
    seen by the others through the barrier at the end of the parallel loop."""
    if not (isinstance(arr, types.Array) and arr.ndim == 1 and arr.dtype == types.int64):
        return None
    if not isinstance(index, types.Integer) or not isinstance(value, types.Integer):
        return None
    sig = types.int64(arr, index, value)

    def codegen(context, builder, signature, args):
        a, i, v = args
        ary = context.make_array(signature.args[0])(context, builder, a)
        i = context.cast(builder, i, signature.args[1], types.intp)
        v = context.cast(builder, v, signature.args[2], types.int64)
        ptr = cgutils.get_item_pointer(context, builder, signature.args[0], ary, [i])
        return builder.atomic_rmw("add", ptr, v, "monotonic")

    return sig, codegen
