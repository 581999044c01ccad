import numpy as np
import pytest
import scipy.stats
from hypothesis import given, settings
from hypothesis import strategies as st

from episodic_air.config import MatchingConfig, SelectionConfig
from episodic_air.episodic.matching import Chain, Match
from episodic_air.episodic.selection import UtilityCache, expected_utility, select_behavior, utilities


def bellman_matrix(behaviors: np.ndarray, cfg: MatchingConfig) -> np.ndarray:
    """P[i, i+d] = Poisson(d) * (1 or kappa_m), all d >= 1 (Eq 13 with epsilon_m = 0)."""
    n = behaviors.shape[0]
    p = np.zeros((n, n))
    for i in range(n - 1):
        for k in range(i + 1, n):
            w = 1.0 if behaviors[k] == behaviors[i + 1] else cfg.kappa_m
            p[i, k] = w * scipy.stats.poisson.pmf(k - i, cfg.d_bar)
    return p


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 80), st.integers(0, 2**31), st.floats(0.2, 3.0), st.floats(0.0, 1.0))
def test_utilities_equal_direct_linear_solve(n: int, seed: int, d_bar: float, kappa: float) -> None:
    rng = np.random.default_rng(seed)
    rewards = rng.normal(0, 1, n)
    behaviors = rng.integers(0, 3, n).astype(np.int32)
    cfg = MatchingConfig(d_bar=d_bar, kappa_m=kappa)
    # (I - P) U = r, solved densely: the Bellman system of Eq 18 (sign corrected).
    ref = np.linalg.solve(np.eye(n) - bellman_matrix(behaviors, cfg), rewards)
    np.testing.assert_allclose(utilities(rewards, behaviors, cfg), ref, rtol=1e-10, atol=1e-12)


def test_goal_reward_propagates_backward() -> None:
    rewards = np.zeros(6)
    rewards[-1] = 1.0
    u = utilities(rewards, np.zeros(6, np.int32), MatchingConfig())
    assert np.all(np.diff(u) > 0)  # closer to the rewarded end = higher utility
    assert u[-2] == pytest.approx(np.exp(-1.0))  # one step away: Poisson(1; 1) * 1


def episodes_fixture() -> dict[int, tuple[np.ndarray, np.ndarray]]:
    r = np.zeros(10)
    r[-1] = 1.0
    beh_a = np.array([0, 0, 1, 1, 1, 2, 2, 2, 2, 2], np.int32)
    beh_b = np.array([0, 0, 2, 2, 2, 2, 2, 2, 2, 2], np.int32)
    return {1: (r, beh_a), 2: (r.copy(), beh_b), 3: (np.zeros(10), beh_a)}


def as_chains(eps: dict[int, tuple[np.ndarray, np.ndarray]]) -> dict[int, Chain]:
    """The recalled episodes selection reads (no readings needed: one dummy sensor)."""
    return {k: Chain(k, np.zeros((r.shape[0], 1)), b, r) for k, (r, b) in eps.items()}


def test_select_by_hand() -> None:
    eps = episodes_fixture()
    cfg = MatchingConfig()
    cache = UtilityCache(cfg)
    # Episode 1 matched at event 1 -> next stores 1; episode 2 at event 1 -> next stores 2.
    ms = [Match(1, 1, 1, 0.1, 0.9), Match(2, 1, 1, 0.1, 0.9), Match(3, -1, 4, 0.95, 0.05)]
    sel = select_behavior(ms, as_chains(eps), cache, SelectionConfig())
    u1 = utilities(*eps[1], cfg)
    u2 = utilities(*eps[2], cfg)
    q1 = sum(scipy.stats.poisson.pmf(d, 1.0) * (1 if eps[1][1][1 + d] == 1 else 0.5) * u1[1 + d] for d in range(1, 9))
    q2 = sum(scipy.stats.poisson.pmf(d, 1.0) * 1.0 * u2[1 + d] for d in range(1, 9))
    assert sel.scores[1] == pytest.approx(q1)
    assert sel.scores[2] == pytest.approx(q2)
    assert sel.behavior == (2 if q2 > q1 else 1)
    assert sel.support == {1: [1], 2: [2]}
    assert not sel.fallback


def test_gamma_plus_averages_over_episodes() -> None:
    eps = episodes_fixture()
    cache = UtilityCache(MatchingConfig())
    ms = [Match(1, 3, 3, 0.1, 0.9), Match(3, 3, 3, 0.1, 0.9)]  # both: next event stores 1
    sel = select_behavior(ms, as_chains(eps), cache, SelectionConfig())
    e1 = expected_utility(cache.get(1, *eps[1]), eps[1][1], 3, 1, MatchingConfig())
    assert sel.scores[1] == pytest.approx(e1 / 2)  # episode 3 has no reward: utility 0
    assert sel.support[1] == [1, 3]


def test_fallback_when_nothing_matched() -> None:
    eps = episodes_fixture()
    cache = UtilityCache(MatchingConfig())
    ms = [Match(1, -1, 2, 0.99, 0.01), Match(2, 9, 9, 0.0, 1.0)]  # novel, and matched at the last event
    sel = select_behavior(ms, as_chains(eps), cache, SelectionConfig(fallback_behavior=4))
    assert sel.fallback and sel.behavior == 4 and sel.scores == {}


def test_cache_computes_once() -> None:
    eps = episodes_fixture()
    cache = UtilityCache(MatchingConfig())
    a = cache.get(1, *eps[1])
    b = cache.get(1, *eps[1])
    assert a is b and len(cache) == 1


@settings(max_examples=30, deadline=None)
@given(st.integers(2, 60), st.integers(0, 2**31), st.floats(0.0, 1.0))
def test_cached_q_equals_expected_utility(n: int, seed: int, kappa: float) -> None:
    rng = np.random.default_rng(seed)
    rewards = rng.normal(0, 1, n)
    behaviors = rng.integers(0, 3, n).astype(np.int32)
    cfg = MatchingConfig(kappa_m=kappa)
    cache = UtilityCache(cfg)
    q = cache.q(1, rewards, behaviors)
    u = cache.get(1, rewards, behaviors)
    for i in range(n - 1):
        ref = expected_utility(u, behaviors, i, int(behaviors[i + 1]), cfg)
        assert q[i] == pytest.approx(ref, rel=1e-9, abs=1e-12)
