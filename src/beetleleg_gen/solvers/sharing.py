"""Work sharing between threads: a counter the threads take the next case from.

A parallel batch kernel that splits its cases among threads in advance finishes when its slowest
thread does: on a machine where one core is slower for a while (another process or virtual machine on
it, a lower clock), a static split leaves the other core idle at the end. Threads that each take the
next case from a shared counter, as they become free, finish together instead -- the C lock-step
contender in ``bench/`` does the same with ``#pragma omp atomic capture``. numba has no atomic
operation on CPU arrays, so :func:`take` is an LLVM ``atomicrmw add`` on the counter's first element
(numba's own atomics are for CUDA only).

Which thread runs a case changes from call to call; what a case computes does not (each case's
arithmetic is its own), so results stay bit for bit the same.

Examples
--------
>>> import numpy as np
>>> from numba import njit
>>> @njit
... def first_three(counter):
...     return take(counter), take(counter), take(counter)
>>> counter = np.zeros(1, dtype=np.int64)
>>> first_three(counter), int(counter[0])
((0, 1, 2), 3)
"""

from __future__ import annotations

from numba import njit, types
from numba.extending import intrinsic

__all__ = ["take"]


@intrinsic
def _fetch_add(typingctx, counter, value):
    """``counter[0] += value`` as one atomic operation (sequentially consistent); returns the old value.
    ``counter``: a one-dimensional C-contiguous int64 array; ``value``: an integer."""
    if not (isinstance(counter, types.Array) and counter.dtype == types.int64 and counter.ndim == 1
            and counter.layout == "C" and isinstance(value, types.Integer)):
        return None
    sig = types.int64(counter, value)

    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, args[0])
        v = context.cast(builder, args[1], signature.args[1], types.int64)
        return builder.atomic_rmw("add", ary.data, v, "seq_cst")
    return sig, codegen


@njit(cache=False, inline='always')
def take(counter):
    """The next index from ``counter`` (an int64 array of one element, shared by the threads), each
    index handed to exactly one caller: 0, 1, 2, ... in the order the calls reach it."""
    return _fetch_add(counter, 1)
