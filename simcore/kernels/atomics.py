"""An atomic counter for the kernels: how the threads share out the blocks of a pass.

Contract: ``fetch_add(counter, k, v)`` adds ``v`` to ``counter[k]`` (an int64 array) atomically and returns
the value before the addition. Numba has no atomics of its own; this is LLVM's ``atomicrmw add`` with
monotonic ordering, which is enough for a counter whose only job is to hand out distinct block numbers:
what the blocks write is read after the parallel region ends, past its barrier.
"""
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def fetch_add(typingctx, counter, k, v):
    """old = counter[k]; counter[k] += v, as one atomic operation (int64 counter, integer k and v)."""
    if not (isinstance(counter, types.Array) and counter.dtype == types.int64 and counter.ndim == 1):
        return None
    sig = types.int64(counter, k, v)

    def codegen(context, builder, signature, args):
        arr, index, value = args
        ary = context.make_array(signature.args[0])(context, builder, arr)
        ptr = cgutils.get_item_pointer(context, builder, signature.args[0], ary, [index])
        value = context.cast(builder, value, signature.args[2], types.int64)
        return builder.atomic_rmw("add", ptr, value, "monotonic")

    return sig, codegen
