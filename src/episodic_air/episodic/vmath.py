"""exp and log as code LLVM can vectorise, for the numba kernels of :mod:`.kernels`.

A call to libm's scalar ``exp`` or ``log`` keeps LLVM from vectorising the loop around it, and the
two cost more per event than the rest of a limited-mode update. :func:`exp_term` and :func:`log_term`
are written in plain float and integer arithmetic (no calls, no branches the vectoriser cannot turn
into selects), so a loop calling them runs 4-8 lanes wide; the exponent of a float is set or read
through a bit cast (:mod:`.intrinsics`), and :func:`log_add`'s max is LLVM's ``maxnum``, which
vectorises too.

* :func:`exp_term`: ``exp(y)`` for ``y`` in ``(-700, 0]`` and 0 at or below -700 (the kernels' flush,
  see :mod:`.kernels`). Cody-Waite reduction ``y = k ln2 + r``, ``|r| <= ln2 / 2``, and the Taylor
  polynomial of degree 13 (truncation < 4e-18 relative), scaled by ``2^k`` built from its bits.
* :func:`log_term`: ``log(a)`` for ``a >= 0`` (``log 0 = -inf``; subnormals are scaled by 2^54 first).
  ``a = 2^e m``, ``m`` in ``[sqrt(1/2), sqrt(2))``, and ``log m = 2 atanh(s)``, ``s = (m - 1) / (m + 1)``,
  ``|s| <= 0.1716``, by its odd series to s^23 (truncation < 1e-18).
* :func:`exp_shifted` and :func:`log_add`: the loops over an array the kernels run.

Both are within 1 ulp of numpy's ``np.exp`` / ``np.log`` over their domains
(``tests/episodic/test_vmath.py``). The scalar functions keep their rounding order (``contract``
only: FMA allowed); a fast-math flag is LLVM's per instruction, so they keep it when LLVM inlines them
into a loop whose sums are ``reassoc`` (split into SIMD lanes). ``error_model="numpy"`` drops numba's
ZeroDivisionError check, which would also block vectorising.

Editing this file does not invalidate the on-disk numba cache of the kernels that call it (numba keys
a cache entry on its own file only): run ``make clean-numba`` after a change here.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from episodic_air.episodic.intrinsics import bits_of, float_of, fmax

__all__ = ["EXP_FLOOR", "exp_shifted", "exp_term", "log_add", "log_term"]

EXP_FLOOR = -700.0
"""Below this, exp(x - top) is taken as 0 (< 1e-304 of the peak: no belief goes subnormal)."""

_LN2_HI = 6.93147180369123816490e-01  # ln 2 split so that k * _LN2_HI is exact for |k| < 2^20
_LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.4426950408889634
_SQRT2 = 1.4142135623730951
_MIN_NORMAL = 2.2250738585072014e-308
_TWO54 = 18014398509481984.0
_MANTISSA = 0x000FFFFFFFFFFFFF
_ONE_BITS = 0x3FF0000000000000  # the exponent bits of 1.0

_EXACT = {"contract"}  # FMA allowed, no reassociation: the polynomials keep their order
_SUMS = {"reassoc", "contract"}  # the loops' sums split into SIMD lanes


@njit(cache=True, fastmath=_EXACT, error_model="numpy")
def exp_term(y: float) -> float:
    """exp(y) for y <= 0, exactly 0 at or below :data:`EXP_FLOOR` (-700)."""
    keep = y > EXP_FLOOR
    yc = y if keep else EXP_FLOOR
    kf = math.floor(yc * _INV_LN2 + 0.5)
    r = (yc - kf * _LN2_HI) - kf * _LN2_LO
    p = 1.0 / 6227020800.0
    p = p * r + 1.0 / 479001600.0
    p = p * r + 1.0 / 39916800.0
    p = p * r + 1.0 / 3628800.0
    p = p * r + 1.0 / 362880.0
    p = p * r + 1.0 / 40320.0
    p = p * r + 1.0 / 5040.0
    p = p * r + 1.0 / 720.0
    p = p * r + 1.0 / 120.0
    p = p * r + 1.0 / 24.0
    p = p * r + 1.0 / 6.0
    p = p * r + 0.5
    p = p * r + 1.0
    p = p * r + 1.0
    scale = float_of((np.int64(kf) + 1023) << 52)  # 2^k, k >= -1010: always a normal float
    return p * scale if keep else 0.0


@njit(cache=True, fastmath=_EXACT, error_model="numpy")
def log_term(a: float) -> float:
    """log(a) for a >= 0 (log 0 = -inf)."""
    small = a < _MIN_NORMAL
    scaled = a * _TWO54 if small else a
    expo = (-54.0 if a > 0.0 else -np.inf) if small else 0.0
    b = bits_of(scaled)
    m = float_of((b & _MANTISSA) | _ONE_BITS)  # the mantissa, in [1, 2)
    expo += float((b >> 52) - 1023)
    big = m > _SQRT2
    m = m * 0.5 if big else m
    k = expo + 1.0 if big else expo
    f = m - 1.0
    s = f / (2.0 + f)
    z = s * s
    q = 2.0 / 23.0
    q = q * z + 2.0 / 21.0
    q = q * z + 2.0 / 19.0
    q = q * z + 2.0 / 17.0
    q = q * z + 2.0 / 15.0
    q = q * z + 2.0 / 13.0
    q = q * z + 2.0 / 11.0
    q = q * z + 2.0 / 9.0
    q = q * z + 2.0 / 7.0
    q = q * z + 2.0 / 5.0
    q = q * z + 2.0 / 3.0
    log_m = f - s * (f - q * z)  # = 2s + s z q, since 2s = f - s f
    return k * _LN2_HI + (log_m + k * _LN2_LO)


@njit(cache=True, fastmath=_SUMS, error_model="numpy")
def exp_shifted(x: np.ndarray, top: float, e: np.ndarray) -> tuple[float, float]:
    """e = exp(x - top), flushed to 0 at or below -700; returns (sum e, sum e (x - top)).

    ``top`` must be >= every finite ``x_i`` (``x_i = -inf`` gives 0); ``e`` (of ``x``'s length) is the
    output, distinct from ``x`` (an output overlapping an input would make LLVM fall back to its scalar
    loop).
    """
    s_sum = 0.0
    t_sum = 0.0
    for i in range(x.shape[0]):
        y = x[i] - top
        val = exp_term(y)
        e[i] = val
        s_sum += val
        t_sum += val * max(y, EXP_FLOOR)  # a flushed term is 0 times a finite number, never 0 * -inf
    return s_sum, t_sum


@njit(cache=True, error_model="numpy")
def log_add(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> float:
    """out = log(a) + b for a >= 0 (log 0 = -inf); returns max(out) (-inf if ``a`` is empty).

    ``out`` is of ``a``'s length and distinct from ``a`` and ``b`` (an output aliasing an input would
    make LLVM fall back to its scalar loop).
    """
    top = -np.inf
    for i in range(a.shape[0]):
        val = log_term(a[i]) + b[i]
        out[i] = val
        top = fmax(top, val)
    return top
