"""Atomic operations on one entry of an ``int64`` array, for numba's compiled code.

numba has no atomics on the CPU; these are LLVM's own instructions (``atomicrmw``,
``cmpxchg``, atomic ``load``/``store``), all sequentially consistent: every thread sees
them in one order, and what a thread wrote before an atomic store is visible to a
thread that has read that store.  The disc sweep uses them to hand out its chunks to
whichever thread is free and to let one thread at a time move the chunks' heads
(:func:`dem.simulation._disc_pass`).  Each compiles to one instruction or two, inlined
into the caller, so numba's disk cache keeps them with it.
"""

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["fetch_add", "load", "store", "compare_swap"]


def _entry(context, builder, array_type, array, index):
    """Pointer to ``array[index]`` (no bounds check: the callers' indices are fixed)."""
    data = context.make_array(array_type)(context, builder, array)
    return cgutils.get_item_pointer(context, builder, array_type, data, [index])


def _int64(context, builder, value, value_type):
    return context.cast(builder, value, value_type, types.int64)


def _check(array):
    if not (isinstance(array, types.Array) and array.dtype == types.int64 and array.ndim == 1):
        raise TypeError(f"dem.atomic works on 1-D int64 arrays, got {array}")


@intrinsic
def fetch_add(typingctx, array, index, value):
    """``array[index] += value`` at once; returns the entry before the addition."""
    _check(array)

    def codegen(context, builder, signature, args):
        entry = _entry(context, builder, signature.args[0], args[0], args[1])
        return builder.atomic_rmw("add", entry, _int64(context, builder, args[2], signature.args[2]), "seq_cst")

    return types.int64(array, index, value), codegen


@intrinsic
def load(typingctx, array, index):
    """``array[index]``, read at once."""
    _check(array)

    def codegen(context, builder, signature, args):
        return builder.load_atomic(_entry(context, builder, signature.args[0], args[0], args[1]), "seq_cst", 8)

    return types.int64(array, index), codegen


@intrinsic
def store(typingctx, array, index, value):
    """``array[index] = value``, written at once."""
    _check(array)

    def codegen(context, builder, signature, args):
        entry = _entry(context, builder, signature.args[0], args[0], args[1])
        builder.store_atomic(_int64(context, builder, args[2], signature.args[2]), entry, "seq_cst", 8)
        return context.get_dummy_value()

    return types.void(array, index, value), codegen


@intrinsic
def compare_swap(typingctx, array, index, expected, new):
    """If ``array[index] == expected``, set it to ``new``, at once; returns whether it did."""
    _check(array)

    def codegen(context, builder, signature, args):
        entry = _entry(context, builder, signature.args[0], args[0], args[1])
        old_new = builder.cmpxchg(entry, _int64(context, builder, args[2], signature.args[2]),
                                  _int64(context, builder, args[3], signature.args[3]), "seq_cst", "seq_cst")
        return builder.extract_value(old_new, 1)

    return types.boolean(array, index, expected, new), codegen
