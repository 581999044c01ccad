"""exp and log as loops LLVM can vectorise, for the numba kernels of :mod:`.kernels`.

A call to libm's scalar ``exp`` or ``log`` keeps LLVM from vectorising the loop around it, and the
two cost more per event than the rest of a limited-mode update. These are written in
plain float and integer arithmetic (no calls, no branches the vectoriser cannot turn into selects),
so each loop runs 4-8 lanes wide; the exponent of a float is set or read through an int64 *view* of
a scratch buffer (the only bit cast numba offers), which is why they take scratch arrays.

* :func:`exp_shifted`: ``e_i = exp(x_i - top)`` for ``x_i - top`` in ``(-700, 0]`` and 0 below -700
  (the kernels' flush, see :mod:`.kernels`), with ``S = sum e`` and ``T = sum e (x - top)``. Cody-Waite
  reduction ``y = k ln2 + r``, ``|r| <= ln2 / 2``, and the Taylor polynomial of degree 13
  (truncation < 4e-18 relative), scaled by ``2^k`` built from its bits.
* :func:`log_add`: ``log(a_i) + b_i`` for ``a_i >= 0`` (``log 0 = -inf``; subnormals are scaled by
  2^54 first). ``a = 2^e m``, ``m`` in ``[sqrt(1/2), sqrt(2))``, and ``log m = 2 atanh(s)``,
  ``s = (m - 1) / (m + 1)``, ``|s| <= 0.1716``, by its odd series to s^23 (truncation < 1e-18).

Both are within 1 ulp of numpy's ``np.exp`` / ``np.log`` over their domains
(``tests/episodic/test_vmath.py``). The loops that must keep their rounding order (the reductions
and polynomials) use ``contract`` only; the sums use ``reassoc`` so they split into SIMD lanes.
``error_model="numpy"`` drops numba's ZeroDivisionError check, which would also block vectorising.

Editing this file does not invalidate the on-disk numba cache of the kernels that call it (numba keys
a cache entry on its own file only): run ``make clean-numba`` after a change here.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["EXP_FLOOR", "exp_shifted", "log_add"]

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

_EXACT = {"contract"}  # FMA allowed, no reassociation: the reduction and the polynomials keep their order


@njit(cache=True, fastmath=_EXACT, error_model="numpy")
def _exp_parts(x: np.ndarray, top: float, poly: np.ndarray, y_out: np.ndarray, bits: np.ndarray) -> None:
    """poly_i = exp(r_i) (0 if flushed), bits_i = the float bits of 2^k_i, y_out_i = max(x_i - top, -700)."""
    for i in range(x.shape[0]):
        y = x[i] - top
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
        poly[i] = p if keep else 0.0
        bits[i] = (np.int64(kf) + 1023) << 52  # 2^k, k >= -1010: always a normal float
        y_out[i] = yc


@njit(cache=True, fastmath={"reassoc", "contract"}, error_model="numpy")
def _scale_and_sum(e: np.ndarray, scale: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    s_sum = 0.0
    t_sum = 0.0
    for i in range(e.shape[0]):
        val = e[i] * scale[i]
        e[i] = val
        s_sum += val
        t_sum += val * y[i]
    return s_sum, t_sum


@njit(cache=True)
def exp_shifted(x: np.ndarray, top: float, e: np.ndarray, y: np.ndarray, bits: np.ndarray) -> tuple[float, float]:
    """e = exp(x - top), flushed to 0 at or below -700; returns (sum e, sum e (x - top)).

    ``top`` must be >= every finite ``x_i`` (``x_i = -inf`` gives 0). ``e``, ``y`` (float64) and ``bits``
    (int64) are scratch of ``x``'s length; ``e`` is the output, distinct from ``x``.
    """
    _exp_parts(x, top, e, y, bits)
    return _scale_and_sum(e, bits.view(np.float64), y)


@njit(cache=True, fastmath=_EXACT, error_model="numpy")
def _log_split(a: np.ndarray, scaled: np.ndarray, expo: np.ndarray, mant_bits: np.ndarray) -> None:
    """a = 2^expo * mantissa: expo as a float (-inf for a = 0), the mantissa's bits set in [1, 2)."""
    for i in range(a.shape[0]):
        ai = a[i]
        small = ai < _MIN_NORMAL
        scaled[i] = ai * _TWO54 if small else ai
        expo[i] = (-54.0 if ai > 0.0 else -np.inf) if small else 0.0
    raw = scaled.view(np.int64)
    for i in range(a.shape[0]):
        b = raw[i]
        mant_bits[i] = (b & _MANTISSA) | _ONE_BITS
        expo[i] += float((b >> 52) - 1023)


@njit(cache=True, fastmath=_EXACT, error_model="numpy")
def _log_finish(expo: np.ndarray, mant: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    for i in range(out.shape[0]):
        m = mant[i]
        big = m > _SQRT2
        m = m * 0.5 if big else m
        k = expo[i] + 1.0 if big else expo[i]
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
        out[i] = (k * _LN2_HI + (log_m + k * _LN2_LO)) + b[i]


@njit(cache=True)
def log_add(a: np.ndarray, b: np.ndarray, out: np.ndarray, scratch: np.ndarray, bits: np.ndarray) -> None:
    """out = log(a) + b for a >= 0 (log 0 = -inf).

    ``out``, ``scratch`` (float64) and ``bits`` (int64) are of ``a``'s length and distinct from ``a``, ``b``
    and each other (an output aliasing an input would make LLVM fall back to its scalar loop).
    """
    _log_split(a, out, scratch, bits)  # out holds the scaled a until _log_finish overwrites it
    _log_finish(scratch, bits.view(np.float64), b, out)
