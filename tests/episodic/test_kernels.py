"""Every numba fast path equals its numpy reference (and the naive loop where there is one)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from episodic_air.config import LikelihoodConfig, MatchingConfig
from episodic_air.episodic.matching import Chain, EventMatcher, normalised_entropy
from episodic_air.episodic.selection import utilities
from episodic_air.memory import Episode, EpisodicMemory
from tests.episodic.synthetic import corridor_readings
from tests.episodic.test_matching import naive_update


def pair(
    cfg: MatchingConfig, sigma: np.ndarray, chains: list[Chain], parallel: bool = False,
    sensor: LikelihoodConfig | None = None,
) -> tuple[EventMatcher, EventMatcher]:
    fast = EventMatcher(cfg, sigma, backend="numba", sensor=sensor)
    ref = EventMatcher(cfg, sigma, backend="numpy", sensor=sensor)
    if parallel:
        fast.parallel_min_events = 1  # every episode takes the prange path (in chunks of up to 16384)
    fast.track(chains)
    ref.track(chains)
    return fast, ref


def assert_same(fast: EventMatcher, ref: EventMatcher, got: list, want: list, rtol: float = 1e-12) -> None:
    for i in range(len(fast.episode_ids)):
        np.testing.assert_allclose(fast.belief(i), ref.belief(i), rtol=rtol, atol=1e-14)
    for a, b in zip(got, want, strict=True):
        assert (a.episode_id, a.event, a.argmax) == (b.episode_id, b.event, b.argmax)
        assert a.entropy == pytest.approx(b.entropy, rel=rtol, abs=1e-13)
        assert a.peak == pytest.approx(b.peak, rel=rtol, abs=1e-14)


@pytest.mark.parametrize("window", [1, 5, 8, 12])  # <= 8: the unrolled band (zero-padded); 12: the generic loop
@pytest.mark.parametrize("stay", [0.0, 1.0])
@pytest.mark.parametrize("agg", ["sum", "mean"])
@pytest.mark.parametrize("outlier", [0.0, 0.05])  # 0.05: the robust (truncated) sensor model
def test_kernel_equals_numpy_and_naive(rng: np.random.Generator, stay: float, agg: str, window: int,
                                       outlier: float) -> None:
    cfg = MatchingConfig(epsilon_m=1e-3, kappa_m=0.4, stay_weight=stay, window=window, d_bar=2.5)
    sensor = LikelihoodConfig(aggregation=agg, outlier=outlier)  # type: ignore[arg-type]
    sigma = rng.uniform(0.3, 0.8, 32)
    obs = corridor_readings(40, 32, rng)
    chain = Chain(3, obs, (np.arange(40) // 5 % 3).astype(np.int32))
    fast, ref = pair(cfg, sigma, [chain], sensor=sensor)
    belief = fast.belief(0)
    for tau in range(10):
        o = obs[min(2 * tau, 39)] + rng.normal(0, 0.05, 32)
        b = int(chain.behaviors[min(2 * tau, 39)])
        got, want = fast.update(o, b), ref.update(o, b)
        assert_same(fast, ref, got, want)
        belief = naive_update(belief, obs, chain.behaviors, o, b, sigma, cfg, window=cfg.window, sensor=sensor)
        np.testing.assert_allclose(fast.belief(0), belief, rtol=1e-12, atol=1e-14)


def test_kernel_over_memory_views_is_one_group(rng: np.random.Generator) -> None:
    """Episodes of one memory share a buffer: one kernel call, no copy; same as the reference."""
    mem = EpisodicMemory(32)
    for n in (1, 2, 17, 60, 5):
        obs = corridor_readings(n, 32, rng)
        beh = rng.integers(0, 3, n).astype(np.int32)
        mem.append_episode(Episode(observations=obs, behaviors=beh, rewards=np.zeros(n), goal=obs[-1]))
    chains = []
    for p in range(len(mem)):
        sl = mem.episode_slice(p)
        chains.append(Chain(int(mem.episode_ids[p]), mem.observations[sl], mem.behaviors[sl]))
    fast, ref = pair(MatchingConfig(), np.full(32, 0.5), chains[::-1])
    assert len(fast.layout.groups) == 1
    assert np.shares_memory(fast.layout.groups[0][0], mem.observations)
    for _ in range(8):
        o = rng.uniform(0, 5, 32)
        assert_same(fast, ref, fast.update(o, 1), ref.update(o, 1))


@pytest.mark.parametrize("parallel", [False, True])
def test_kernel_relocalises_like_numpy(parallel: bool) -> None:
    cfg = MatchingConfig(epsilon_m=0.0)
    obs = np.arange(5, dtype=float)[:, None]
    fast, ref = pair(cfg, np.ones(1), [Chain(0, obs, np.zeros(5, np.int32))], parallel)
    for q in range(8):
        assert_same(fast, ref, fast.update(obs[min(q, 4)], 0), ref.update(obs[min(q, 4)], 0))
    assert fast.relocalisations == ref.relocalisations > 0


@pytest.mark.parametrize("outlier", [0.0, 0.05])
def test_parallel_path_equals_serial(rng: np.random.Generator, outlier: float) -> None:
    """A long episode takes the prange path; it must give the serial (and numpy) result."""
    n = 50_000 + 1234
    obs = np.repeat(corridor_readings(200, 4, rng), n // 200 + 1, axis=0)[:n] + rng.normal(0, 0.05, (n, 4))
    chain = Chain(1, obs, rng.integers(0, 3, n).astype(np.int32))
    fast, ref = pair(MatchingConfig(), np.full(4, 0.5), [chain],
                     sensor=LikelihoodConfig(aggregation="mean", temperature=0.2, outlier=outlier))
    fast.parallel_min_events = 50_000  # 4 chunks, the last one short
    for tau in range(3):
        o = obs[7 * tau]
        assert_same(fast, ref, fast.update(o, 1), ref.update(o, 1), rtol=1e-10)


def test_utilities_kernel_equals_reference(rng: np.random.Generator) -> None:
    for n, window in [(1, 0), (2, 0), (50, 0), (300, 3)]:
        rewards = rng.normal(0, 1, n)
        behaviors = rng.integers(0, 3, n).astype(np.int32)
        cfg = MatchingConfig(kappa_m=0.3, d_bar=1.7)
        np.testing.assert_allclose(
            utilities(rewards, behaviors, cfg, window),
            utilities(rewards, behaviors, cfg, window, backend="numpy"),
            rtol=1e-12,
            atol=1e-15,
        )


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.integers(1, 40), min_size=1, max_size=4),
    st.integers(0, 2**31),
    st.sampled_from([0.0, 1e-3]),
    st.sampled_from(["sum", "mean"]),
    st.sampled_from([0.05, 0.5]),
    st.sampled_from([0.0, 1.0]),
    st.booleans(),
)
def test_kernel_invariants_and_reference(
    sizes: list[int], seed: int, eps: float, agg: str, sigma: float, stay: float, parallel: bool
) -> None:
    rng = np.random.default_rng(seed)
    chains = [
        Chain(i, rng.choice([0.0, 0.2, 5.0], size=(n, 32)) + rng.uniform(0, 0.01, (n, 32)),
              rng.integers(0, 3, n).astype(np.int32))
        for i, n in enumerate(sizes)
    ]
    cfg = MatchingConfig(epsilon_m=eps, stay_weight=stay)
    fast, ref = pair(cfg, np.full(32, sigma), chains, parallel, sensor=LikelihoodConfig(aggregation=agg))  # type: ignore[arg-type]
    for _ in range(5):
        o = rng.choice([0.0, 0.2, 5.0], size=32) + rng.uniform(0, 0.01, 32)
        b = int(rng.integers(0, 3))
        got, want = fast.update(o, b), ref.update(o, b)
        # sigma = 0.05 gives log-likelihoods of -10^5 nats: both expand the square, which costs
        # ~1e-16 * ||x||^2 of accuracy, and sum it in different orders: compare to that rounding.
        assert_same(fast, ref, got, want, rtol=1e-12 if sigma > 0.1 else 1e-8)
        for i, c in enumerate(chains):
            bel = fast.belief(i)[1:]
            assert np.all(np.isfinite(bel)) and np.all(bel >= 0.0)
            assert bel.sum() == pytest.approx(1.0, abs=1e-12)
            assert got[i].entropy == pytest.approx(normalised_entropy(bel), abs=1e-12)
            assert 0.0 <= got[i].entropy <= 1.0
            assert 0 <= got[i].argmax < c.observations.shape[0]
            assert math.isclose(got[i].peak, float(bel.max()), rel_tol=1e-15)


def test_long_episode_beside_a_short_one_equals_numpy(rng: np.random.Generator) -> None:
    """One kernel call over a 30,000-event and a 50-event episode: the scratch is sized by the longest."""
    n = 30_000
    obs = np.repeat(corridor_readings(200, 8, rng), n // 200, axis=0) + rng.normal(0, 0.05, (n, 8))
    short = Chain(2, corridor_readings(50, 8, rng), rng.integers(0, 3, 50).astype(np.int32))
    chain = Chain(1, obs, rng.integers(0, 3, n).astype(np.int32))
    fast, ref = pair(MatchingConfig(stay_weight=2.0, epsilon_m=0.0), np.full(8, 0.5), [short, chain],
                     sensor=LikelihoodConfig(aggregation="mean", temperature=0.1))
    for tau in range(4):
        o = obs[11 * tau]
        assert_same(fast, ref, fast.update(o, 1), ref.update(o, 1), rtol=1e-10)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_bad_observation_is_refused_and_no_belief_changes(rng: np.random.Generator, backend: str) -> None:
    mt = EventMatcher(MatchingConfig(), np.full(8, 0.5), backend=backend)  # type: ignore[arg-type]
    mt.track([Chain(0, corridor_readings(30, 8, rng), np.zeros(30, np.int32)),
              Chain(1, corridor_readings(12, 8, rng), np.ones(12, np.int32))])
    mt.update(corridor_readings(1, 8, rng)[0], 0)
    before = [mt.belief(i) for i in range(2)]
    bad = {"short": np.ones(7), "long": np.ones(9), "2-D": np.ones((1, 8)),
           "NaN": np.r_[np.ones(7), np.nan], "inf": np.r_[np.inf, np.ones(7)]}
    for label, o in bad.items():
        with pytest.raises(ValueError, match="observation: expected (shape|finite)"):
            mt.update(o, 0)
        for i in range(2):
            np.testing.assert_array_equal(mt.belief(i), before[i], err_msg=label)


@pytest.mark.parametrize("parallel", [False, True])
def test_blocks_no_prediction_reaches_are_skipped_exactly(rng: np.random.Generator, parallel: bool) -> None:
    """epsilon_m = 0 and the belief near the start of a 3-block episode: the later blocks skip the sensor
    model and the log, and their beliefs are exactly 0 -- as in the numpy reference, which skips nothing."""
    n = 2 * 2048 + 700
    obs = np.repeat(corridor_readings(100, 8, rng), n // 100 + 1, axis=0)[:n] + rng.normal(0, 0.05, (n, 8))
    chain = Chain(4, obs, rng.integers(0, 3, n).astype(np.int32))
    fast, ref = pair(MatchingConfig(epsilon_m=0.0, stay_weight=2.0), np.full(8, 0.5), [chain], parallel)
    for tau in range(6):
        o = obs[tau]
        assert_same(fast, ref, fast.update(o, 1), ref.update(o, 1))
        if not parallel:
            assert np.isneginf(fast._scratch.block_tops[1:]).all() and np.isfinite(fast._scratch.block_tops[0])
        assert np.all(fast.belief(0)[2049:] == 0.0)
    # Mass left in a block that nothing reaches any more must be cleared, not kept: half the belief on
    # event 10, half on the last event (its block gets no prediction with the stay term off).
    fast, ref = pair(MatchingConfig(epsilon_m=0.0, stay_weight=0.0), np.full(8, 0.5), [chain], parallel)
    prior = np.zeros(n + 1)
    prior[10] = prior[n] = 0.5
    for m in (fast, ref):
        m.set_belief(0, prior)
    assert_same(fast, ref, fast.update(obs[11], 1), ref.update(obs[11], 1))
    assert fast.belief(0)[n] == 0.0 and fast.belief(0)[11:16].sum() == pytest.approx(1.0)


def test_parallel_kernels_are_not_cached_on_disk() -> None:
    """numba can segfault loading cached code that calls a parallel function once two processes have
    compiled it (numba issues 8578, 4807; reproduced here after `evaluate --workers 2`): the parallel
    path stays out of the disk cache and out of every cached function."""
    from numba.core.caching import NullCache

    from episodic_air.episodic import kernels

    assert isinstance(kernels.parallel_episode_update._cache, NullCache)
    assert isinstance(kernels._episode_parallel._cache, NullCache)
    assert not isinstance(kernels.limited_update._cache, NullCache)  # the default path is cached
    assert "_episode_parallel" not in kernels.limited_update.py_func.__code__.co_names


def test_a_time_update_is_the_normalised_prediction(rng: np.random.Generator) -> None:
    """``update(None, ...)``: Eq 11 with p(o | e) = 1, in both backends, equal to the band of the matrix."""
    cfg = MatchingConfig(epsilon_m=0.0, stay_weight=2.0)
    n = 15
    obs = corridor_readings(n, 32, rng)
    chain = Chain(2, obs, (np.arange(n) // 4 % 2).astype(np.int32))
    fast, ref = pair(cfg, np.full(32, 0.5), [chain], sensor=LikelihoodConfig(aggregation="mean"))
    for o in (obs[0], obs[2]):
        assert_same(fast, ref, fast.update(o, 0), ref.update(o, 0))
    before = fast.belief(0)
    matrix = fast.motion.matrix(chain.behaviors, 1)
    got_f, got_r = fast.update(None, 1), ref.predict(1)  # update(None, b) is the prediction step
    assert_same(fast, ref, got_f, got_r)
    banded = np.zeros(n + 1)
    for j in range(n + 1):  # the band of the limited mode: d = 0 (stay) .. window
        for q in range(max(j, 1), min(n, j + cfg.window) + 1):
            banded[q] += before[j] * matrix[j, q]
    np.testing.assert_allclose(fast.belief(0), banded / banded.sum(), rtol=1e-10, atol=1e-14)
    assert not np.allclose(fast.belief(0), before)  # the time update moved the belief


@pytest.mark.parametrize("backend", ["numba", "numpy"])
@pytest.mark.parametrize(("eps", "stay"), [(1e-3, 0.0), (0.0, 2.0)])
def test_predict_then_correct_is_the_update(rng: np.random.Generator, backend: str, eps: float, stay: float) -> None:
    """The two steps of Eq 11 one after the other give the fused update's beliefs and matches, and the
    correction alone is Bayes' rule on the current belief (a naive product, normalised)."""
    cfg = MatchingConfig(epsilon_m=eps, stay_weight=stay, kappa_m=0.4)
    sensor = LikelihoodConfig(aggregation="mean", temperature=0.5)
    sigma = rng.uniform(0.3, 0.8, 32)
    chains = [Chain(i, corridor_readings(n, 32, rng), (np.arange(n) // 4 % 3).astype(np.int32))
              for i, n in enumerate((30, 12))]
    fused, split = (EventMatcher(cfg, sigma, backend=backend, sensor=sensor) for _ in range(2))  # type: ignore[arg-type]
    fused.track(chains)
    split.track(chains)
    for tau in range(6):
        o = chains[0].observations[2 * tau] + rng.normal(0, 0.05, 32)
        b = int(chains[0].behaviors[2 * tau])
        before = split.belief(0)
        want = fused.update(o, b)
        split.predict(b)
        prior = split.belief(0)
        got = split.correct(o)
        for i in range(2):
            np.testing.assert_allclose(split.belief(i), fused.belief(i), rtol=1e-10, atol=1e-14)
        assert [(m.event, m.argmax) for m in got] == [(m.event, m.argmax) for m in want]
        ll = np.array([-0.5 * np.sum(((chains[0].observations[q] - o) / sigma) ** 2) / 32 / 0.5 for q in range(30)])
        bayes = prior[1:] * np.exp(ll - ll.max())
        np.testing.assert_allclose(split.belief(0)[1:], bayes / bayes.sum(), rtol=1e-9, atol=1e-14)
        if tau:
            assert not np.allclose(prior, before)  # the prediction moved the belief
    assert split.relocalisations == fused.relocalisations


def test_the_parallel_knob_routes_long_episodes_when_set(rng: np.random.Generator,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    """Setting ``parallel_min_events`` (before or after tracking) sends exactly the episodes that long to
    the prange path; the default sends none."""
    import episodic_air.episodic.matching as matching

    calls: list[int] = []
    real = matching.parallel_episode_update

    def counting(obs: np.ndarray, e: int, *args: object) -> int:
        calls.append(int(e))
        return int(real(obs, e, *args))  # type: ignore[arg-type]

    monkeypatch.setattr(matching, "parallel_episode_update", counting)
    chains = [Chain(i, corridor_readings(n, 4, rng), rng.integers(0, 3, n).astype(np.int32))
              for i, n in enumerate([30, 80, 200])]
    fast = EventMatcher(MatchingConfig(), np.full(4, 0.5))
    fast.track(chains)
    o = chains[0].observations[3]
    fast.update(o, 1)
    assert calls == []
    fast.parallel_min_events = 80
    fast.update(o, 1)
    assert sorted(calls) == [1, 2]  # the episodes of 80 and 200 events
    calls.clear()
    fast.track(chains[:2])
    fast.update(o, 1)
    assert calls == [1]
