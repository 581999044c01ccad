"""LLVM operations the numba kernels need and numba has no Python form of, as numba intrinsics.

* :func:`bits_of` / :func:`float_of`: a float64's bits as an int64 and back (LLVM's ``bitcast``):
  :mod:`.vmath` sets and reads exponents with them;
* :func:`fmax`: max of two floats that are not NaN (LLVM's ``maxnum``): a max reduction over a loop
  vectorises, which ``x if x > top else top`` does not (LLVM vectorises that select only in a function
  marked no-NaN as a whole, which numba's per-instruction fast-math flags do not reach);
* :func:`prefetch`: a hint to load the cache line holding one element of a C-contiguous array (LLVM's
  ``prefetch``, for reading, kept in every cache level): :mod:`.kernels` streams the readings ahead of
  the loop that reads them.

Each is compiled into the calling function; none is called from Python. Editing this file does not
invalidate the on-disk numba cache of its callers (numba keys a cache entry on its own file only): run
``make clean-numba`` after a change here.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, cast

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

__all__ = ["bits_of", "float_of", "fmax", "prefetch"]


@intrinsic
def _bits_of(typingctx, x):  # type: ignore[no-untyped-def]
    if x != types.float64:
        return None

    def codegen(context, builder, sig, args):  # type: ignore[no-untyped-def]
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def _float_of(typingctx, b):  # type: ignore[no-untyped-def]
    if b != types.int64:
        return None

    def codegen(context, builder, sig, args):  # type: ignore[no-untyped-def]
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


@intrinsic
def _fmax(typingctx, a, b):  # type: ignore[no-untyped-def]
    if a != types.float64 or b != types.float64:
        return None

    def codegen(context, builder, sig, args):  # type: ignore[no-untyped-def]
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.maxnum", [d], ir.FunctionType(d, [d, d]))
        return builder.call(fn, args, fastmath=("nnan", "nsz"))

    return types.float64(types.float64, types.float64), codegen


@intrinsic
def _prefetch(typingctx, arr, i):  # type: ignore[no-untyped-def]
    if not (isinstance(arr, types.Array) and arr.layout == "C" and isinstance(i, types.Integer)):
        return None

    def codegen(context, builder, sig, args):  # type: ignore[no-untyped-def]
        data = context.make_array(sig.args[0])(context, builder, args[0]).data
        i8p = ir.PointerType(ir.IntType(8))
        i32 = ir.IntType(32)
        fn = builder.module.declare_intrinsic(
            "llvm.prefetch", [i8p], ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
        )
        where = builder.bitcast(builder.gep(data, [args[1]]), i8p)
        # (address, 0: a read, 3: keep in every cache level, 1: the data cache)
        builder.call(fn, [where, ir.Constant(i32, 0), ir.Constant(i32, 3), ir.Constant(i32, 1)])
        return context.get_dummy_value()

    return types.void(arr, types.intp), codegen


# The intrinsics as the compiled code calls them (the decorated functions' signatures are numba's typing hooks).
bits_of = cast(Callable[[float], int], _bits_of)
"""The int64 whose bits are those of the float64 ``x``."""
float_of = cast(Callable[[int | np.int64], float], _float_of)
"""The float64 whose bits are those of the int64 ``b``."""
fmax = cast(Callable[[float, float], float], _fmax)
"""max(a, b) of two float64 that are not NaN."""
prefetch = cast(Callable[[Any, int], None], _prefetch)
"""Prefetch the cache line of element ``i`` (flat, C order; the array's bounds are the caller's to keep)
of a C-contiguous array."""
