"""The kernels' vectorisable exp and log equal numpy's to 1 ulp, and handle their edge cases."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from episodic_air.episodic.vmath import EXP_FLOOR, exp_shifted, log_add


def ulps(got: np.ndarray, want: np.ndarray) -> np.ndarray:
    return np.abs(got - want) / np.spacing(np.abs(want))


def run_exp(x: np.ndarray, top: float) -> tuple[np.ndarray, float, float]:
    e = np.empty_like(x)
    s, t = exp_shifted(x, top, e)
    return e, s, t


def run_log(a: np.ndarray, b: np.ndarray | None = None) -> np.ndarray:
    out = np.empty_like(a)
    log_add(a, np.zeros_like(a) if b is None else b, out)
    return out


def test_exp_within_one_ulp_over_its_domain(rng: np.random.Generator) -> None:
    y = np.concatenate([-rng.uniform(0.0, 700.0, 200_000), -rng.uniform(0.0, 1.0, 50_000),
                        -np.log(2.0) * np.arange(0, 1010) / 2.0, [0.0, -1e-300, -5e-324, -699.999999]])
    y = y[y > EXP_FLOOR]
    e, _, _ = run_exp(y, 0.0)
    assert ulps(e, np.exp(y)).max() <= 1.0
    assert e[np.flatnonzero(y == 0.0)[0]] == 1.0  # exp(0) exactly: the peak of a belief is e_max / S = 1 / S


def test_exp_flushes_at_the_floor_and_sums_like_fsum(rng: np.random.Generator) -> None:
    top = 12.5
    x = top + np.array([0.0, -3.0, EXP_FLOOR, EXP_FLOOR - 1e-9, -1e4, -np.inf, EXP_FLOOR + 1e-9, -0.1])
    e, s, t = run_exp(x, top)
    y = x - top
    want = np.where(y > EXP_FLOOR, np.exp(np.maximum(y, EXP_FLOOR)), 0.0)
    np.testing.assert_array_equal(e == 0.0, want == 0.0)  # exactly the terms at or under -700 are 0
    assert ulps(e[want > 0], want[want > 0]).max() <= 1.0
    assert s == pytest.approx(math.fsum(want), rel=1e-15)
    assert t == pytest.approx(math.fsum(want[want > 0] * y[want > 0]), rel=1e-15)
    x = rng.normal(0.0, 30.0, 5001)
    e, s, t = run_exp(x, float(x.max()))
    assert np.isfinite(e).all() and (e >= 0.0).all()
    assert s == pytest.approx(math.fsum(e), rel=1e-13)


def test_log_within_one_ulp_including_subnormals(rng: np.random.Generator) -> None:
    a = np.concatenate([
        np.exp(rng.uniform(-744.0, 709.0, 200_000)),  # down into the subnormals, up to 8e307
        rng.uniform(0.5, 2.0, 50_000),  # around 1 and the sqrt(2) split
        2.0 ** np.arange(-1074, 1024, dtype=float),  # every power of two, the subnormal ones too
        [1.0, np.nextafter(1.0, 2.0), np.nextafter(1.0, 0.0), math.sqrt(2.0), np.nextafter(math.sqrt(2.0), 0.0),
         5e-324, 2.2250738585072014e-308, np.nextafter(2.2250738585072014e-308, 0.0), 1.7976931348623157e308],
    ])
    got, want = run_log(a), np.log(a)
    exact = want == 0.0
    assert np.all(got[exact] == 0.0)
    assert ulps(got[~exact], want[~exact]).max() <= 1.0


def test_log_of_zero_is_minus_inf_and_adds_b() -> None:
    a = np.array([0.0, 1.0, math.e, 0.0, 0.25])
    b = np.array([3.0, -2.0, 1.0, -1e300, 0.5])
    got = run_log(a, b)
    assert got[0] == -np.inf and got[3] == -np.inf
    np.testing.assert_allclose(got[[1, 2, 4]], [-2.0, 2.0, 0.5 + math.log(0.25)], rtol=1e-15)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(min_value=0.0, max_value=1e308, allow_subnormal=True), min_size=1, max_size=40))
def test_log_matches_numpy_on_any_nonnegative_floats(values: list[float]) -> None:
    a = np.array(values)
    with np.errstate(divide="ignore"):
        want = np.log(a)
    got = run_log(a)
    assert np.array_equal(np.isneginf(got), a == 0.0)
    ok = a > 0.0
    assert np.all(np.abs(got[ok] - want[ok]) <= np.spacing(np.abs(want[ok])))


def test_log_add_returns_the_max_it_wrote(rng: np.random.Generator) -> None:
    a = np.concatenate([rng.uniform(0.0, 2.0, 1000), [0.0, 0.0]])
    b = rng.normal(0.0, 50.0, a.shape[0])
    out = np.empty_like(a)
    assert log_add(a, b, out) == out.max() and np.isneginf(out[-2:]).all()
    assert log_add(np.zeros(3), np.ones(3), np.empty(3)) == -np.inf  # every a = 0
    assert log_add(np.zeros(0), np.zeros(0), np.empty(0)) == -np.inf
