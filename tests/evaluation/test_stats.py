"""The intervals of an evaluation summary: Wilson for rates, a percentile bootstrap for path ratios and times."""

import itertools

import numpy as np
import pytest
import scipy.stats
from hypothesis import given, settings
from hypothesis import strategies as st

from episodic_air.evaluation.evaluate import summarise
from episodic_air.evaluation.stats import BOOTSTRAP_SEED, MIN_SUCCESSES_FOR_CI, bootstrap_mean_ci95, wilson_ci95


def test_wilson_against_closed_form() -> None:
    # Wilson interval for 8/10 by hand: centre (p + z^2/2n)/(1 + z^2/n), half z sqrt(p(1-p)/n + z^2/4n^2)/(1 + z^2/n)
    z = scipy.stats.norm.ppf(0.975)
    p, n = 0.8, 10
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    np.testing.assert_allclose(wilson_ci95(8, 10), (centre - half, centre + half), rtol=1e-12)
    assert wilson_ci95(0, 5)[0] == 0.0 and wilson_ci95(5, 5)[1] == 1.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_bootstrap_by_hand_on_one_outlier(seed: int) -> None:
    # Ratios 1, 1, 1, 1, 2: a resample holds k ~ Binomial(5, 1/5) copies of the 2, its mean is 1 + k/5.
    # P(k = 0) = 0.328 > 2.5 %, so the lower bound is 1.0; P(k <= 2) = 0.942 < 97.5 % <= P(k <= 3) = 0.993,
    # so the upper bound is 1 + 3/5. Both margins are far wider than the Monte-Carlo error of 10,000 draws.
    cdf = scipy.stats.binom.cdf([0, 1, 2, 3], 5, 0.2)
    assert cdf[0] > 0.025 and cdf[2] < 0.975 <= cdf[3]
    assert bootstrap_mean_ci95([1.0, 1.0, 1.0, 1.0, 2.0], np.random.default_rng(seed)) == (1.0, 1.6)


def test_bootstrap_against_the_exact_bootstrap_distribution() -> None:
    # Every one of the 5^5 equally likely resamples of five values, enumerated: the exact percentiles.
    x = np.array([1.02, 1.10, 1.31, 1.75, 3.40])
    exact = np.sort([x[list(i)].mean() for i in itertools.product(range(5), repeat=5)])
    ref = exact[int(np.ceil(0.025 * exact.size)) - 1], exact[int(np.ceil(0.975 * exact.size)) - 1]
    ci = bootstrap_mean_ci95(x, np.random.default_rng(7), resamples=200_000)
    assert ci is not None
    np.testing.assert_allclose(ci, ref, atol=0.02)


def test_bootstrap_none_under_five_values() -> None:
    rng = np.random.default_rng(0)
    for n in range(MIN_SUCCESSES_FOR_CI):
        assert bootstrap_mean_ci95([1.5] * n, rng) is None
    assert bootstrap_mean_ci95([1.5] * MIN_SUCCESSES_FOR_CI, rng) == (1.5, 1.5)


def test_bootstrap_seed_reproduces_and_another_seed_differs() -> None:
    x = 1.0 + np.random.default_rng(3).lognormal(-1.0, 1.0, size=20)
    a = bootstrap_mean_ci95(x, np.random.default_rng(1))
    assert a == bootstrap_mean_ci95(x, np.random.default_rng(1))
    assert a != bootstrap_mean_ci95(x, np.random.default_rng(2))


def test_bootstrap_stays_at_or_above_one_where_a_t_interval_does_not() -> None:
    # Two short paths and three long ones: the Student-t interval reaches below 1, the bootstrap cannot.
    x = np.array([1.0, 1.01, 6.0, 8.0, 9.5])
    t_lo = x.mean() - scipy.stats.t.ppf(0.975, x.size - 1) * scipy.stats.sem(x)
    assert t_lo < 1.0
    ci = bootstrap_mean_ci95(x, np.random.default_rng(0))
    assert ci is not None and 1.0 <= ci[0] < x.mean() < ci[1] <= x.max()


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(min_value=1.0, max_value=30.0), min_size=5, max_size=40), st.integers(0, 2**32 - 1))
def test_bootstrap_inside_the_range_and_around_its_mean(ratios: list[float], seed: int) -> None:
    ci = bootstrap_mean_ci95(ratios, np.random.default_rng(seed), resamples=2000)
    assert ci is not None
    lo, hi = ci
    m = float(np.mean(ratios))
    # nothing clipped: each bound is a resampled mean, within the range but for the sum's rounding
    tol = 1e-12 * max(ratios)
    assert min(ratios) - tol <= lo <= hi <= max(ratios) + tol
    assert lo <= m * (1 + 1e-12) and m <= hi * (1 + 1e-12)


def _row(cond: str, name: str, ok: bool, ratio: float, time_s: float) -> dict[str, object]:
    return {"condition": cond, "controller": name, "success": ok, "path_length_m": 4.0 * ratio,
            "shortest_path_m": 4.0, "time_s": time_s, "matching_us_median": None}


def test_summary_intervals_only_from_five_successes() -> None:
    ratios = [1.05, 1.2, 1.1, 2.5, 1.0, 1.3]
    rows = [_row("nominal", "air", True, r, 10.0 * r) for r in ratios] + [_row("nominal", "air", False, 1.0, 0.0)]
    rows += [_row("nominal", "wander", ok, r, 30.0) for ok, r in [(True, 3.0), (True, 5.0), (False, 1.0)]]
    s = summarise(rows)["nominal"]["controllers"]
    air, wander = s["air"], s["wander"]
    assert air["successes"] == 6 and air["trials"] == 7
    assert air["path_ratio_mean"] == pytest.approx(np.mean(ratios))  # the arithmetic mean, as before
    ref = bootstrap_mean_ci95([4.0 * r / 4.0 for r in ratios], np.random.default_rng(BOOTSTRAP_SEED))
    assert ref is not None and air["path_ratio_ci95"] == list(ref)
    assert air["path_ratio_ci95"][0] <= air["path_ratio_mean"] <= air["path_ratio_ci95"][1]
    assert 0.0 <= air["time_s_ci95"][0] <= air["time_s_mean"] <= air["time_s_ci95"][1]
    assert wander["path_ratio_mean"] == pytest.approx(4.0) and wander["time_s_mean"] == pytest.approx(30.0)
    assert wander["path_ratio_ci95"] is None and wander["time_s_ci95"] is None  # 2 successes: no interval
    assert summarise(rows) == summarise(list(rows))  # a pure function of the rows
    assert summarise(rows, seed=1)["nominal"]["controllers"]["air"]["path_ratio_ci95"] != air["path_ratio_ci95"]
