"""The kernels' LLVM intrinsics do what numpy's forms do (they are only callable from compiled code)."""

import numpy as np
from numba import njit

from episodic_air.episodic.intrinsics import bits_of, float_of, fmax, prefetch


@njit
def _bits_round_trip(x: np.ndarray, bits: np.ndarray, back: np.ndarray) -> None:
    for i in range(x.shape[0]):
        bits[i] = bits_of(x[i])
        back[i] = float_of(bits[i])


@njit
def _max_of(x: np.ndarray) -> float:
    top = -np.inf
    for i in range(x.shape[0]):
        top = fmax(top, x[i])
    return top


@njit
def _sum_prefetched(a: np.ndarray) -> float:
    flat = a.shape[0] * a.shape[1]
    acc = 0.0
    for r in range(a.shape[0]):
        prefetch(a, min((r + 4) * a.shape[1], flat - 1))
        for s in range(a.shape[1]):
            acc += a[r, s]
    return acc


def test_bit_casts_are_numpy_views(rng: np.random.Generator) -> None:
    x = np.concatenate([rng.normal(0.0, 1e3, 500), [0.0, -0.0, np.inf, -np.inf, 5e-324, 1.7976931348623157e308]])
    bits, back = np.empty(x.shape[0], dtype=np.int64), np.empty_like(x)
    _bits_round_trip(x, bits, back)
    np.testing.assert_array_equal(bits, x.view(np.int64))
    np.testing.assert_array_equal(back.view(np.int64), x.view(np.int64))


def test_fmax_is_the_max_of_values_that_are_not_nan(rng: np.random.Generator) -> None:
    x = rng.normal(0.0, 30.0, 1001)
    assert _max_of(x) == x.max()
    assert _max_of(np.array([-np.inf, -np.inf])) == -np.inf and _max_of(np.zeros(0)) == -np.inf
    assert _max_of(np.array([-np.inf, -3.0, np.inf, 2.0])) == np.inf


def test_prefetch_changes_nothing(rng: np.random.Generator) -> None:
    a = rng.normal(0.0, 1.0, (37, 5))
    before = a.copy()
    assert np.isclose(_sum_prefetched(a), a.sum(), rtol=1e-12)
    np.testing.assert_array_equal(a, before)
