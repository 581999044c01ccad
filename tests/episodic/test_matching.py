import dataclasses
import math

import numpy as np
import pytest
import scipy.stats
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from episodic_air.config import LikelihoodConfig, MatchingConfig, default_config
from episodic_air.episodic.matching import Chain, EventMatcher, normalised_entropy
from episodic_air.episodic.motion import MotionModel, poisson_pmf
from tests.episodic.synthetic import corridor_readings


def naive_update(
    belief: np.ndarray, obs: np.ndarray, behaviors: np.ndarray, o: np.ndarray, executed: int,
    sigma: np.ndarray, cfg: MatchingConfig, window: int | None = None, sensor: LikelihoodConfig | None = None,
) -> np.ndarray:
    """Eq 11 as written: a double loop over target q and source j (index 0 = virtual start)."""
    n = obs.shape[0]
    sensor = LikelihoodConfig() if sensor is None else sensor
    # The robust model truncates each sensor's term at -ln((1 - w) / w) (w = 0: the Gaussian's, no floor).
    floor = -math.log((1.0 - sensor.outlier) / sensor.outlier) if sensor.outlier > 0 else -math.inf
    loglik = [sum(max(-0.5 * ((obs[q, s] - o[s]) / sigma[s]) ** 2, floor) for s in range(obs.shape[1]))
              for q in range(n)]
    if sensor.aggregation == "mean":
        loglik = [v / obs.shape[1] for v in loglik]
    loglik = [v / sensor.temperature for v in loglik]
    top = max(loglik)
    post = np.zeros(n + 1)
    for q in range(1, n + 1):
        total = 0.0
        w = 1.0 if behaviors[q - 1] == executed else cfg.kappa_m
        for j in range(n + 1):
            d = q - j
            f_p = math.exp(-cfg.d_bar) * cfg.d_bar**d / math.factorial(d) if d >= 0 else 0.0
            if d > 0 and (window is None or d <= window):
                t = w * f_p + cfg.epsilon_m
            elif d == 0:
                t = w * cfg.stay_weight * f_p + cfg.epsilon_m
            else:
                t = cfg.epsilon_m
            total += t * belief[j]
        post[q] = math.exp(loglik[q - 1] - top) * total
    return post / post.sum()


def one_chain(n: int, rng: np.random.Generator, m: int = 32) -> Chain:
    obs = corridor_readings(n, m, rng)
    behaviors = (np.arange(n) // 9 % 3).astype(np.int32)
    return Chain(7, obs, behaviors)


@pytest.mark.parametrize("stay", [0.0, 1.0])
def test_full_equals_naive_loop(rng: np.random.Generator, stay: float) -> None:
    cfg = MatchingConfig(transitions="full", epsilon_m=1e-3, kappa_m=0.4, stay_weight=stay)
    sigma = np.full(32, 0.5)
    chain = one_chain(30, rng)
    matcher = EventMatcher(cfg, sigma)
    matcher.track([chain])
    belief = matcher.belief(0)
    for tau in range(8):
        o = chain.observations[min(tau * 2, 29)] + rng.normal(0, 0.05, 32)
        b = int(chain.behaviors[min(tau * 2, 29)])
        matcher.update(o, b)
        belief = naive_update(belief, chain.observations, chain.behaviors, o, b, sigma, cfg)
        np.testing.assert_allclose(matcher.belief(0), belief, rtol=1e-12, atol=1e-12)


def test_limited_equals_naive_band(rng: np.random.Generator) -> None:
    cfg = MatchingConfig(transitions="limited", epsilon_m=1e-3)
    sensor = LikelihoodConfig(aggregation="mean", temperature=0.1)
    sigma = np.full(32, 0.5)
    chain = one_chain(25, rng)
    matcher = EventMatcher(cfg, sigma, sensor=sensor)
    matcher.track([chain])
    belief = matcher.belief(0)
    for tau in range(6):
        o = chain.observations[tau * 3] + rng.normal(0, 0.05, 32)
        matcher.update(o, 1)
        belief = naive_update(belief, chain.observations, chain.behaviors, o, 1, sigma, cfg, window=cfg.window,
                              sensor=sensor)
        np.testing.assert_allclose(matcher.belief(0), belief, rtol=1e-12, atol=1e-12)


def test_limited_close_to_full_on_200_events(rng: np.random.Generator) -> None:
    """The band drops Poisson(d >= 6) ~ 6e-4 of the mass; measured on a 200-event drive.

    These synthetic readings alias heavily (doors every 7 and 11 events, flat walls between). One
    update from the same prior differs by at most 0.99e-3 to 1.03e-3 depending on the noise seed;
    over a whole drive the differences compound through the aliased stretches (up to ~3e-3). The
    bounds below are those measurements with margin. On simulator readings (two demonstrations of
    Room 8 -> Room 2, ~250 events each, the paper config) the two modes differ by up to 0.06: when
    the second run's events fall out of step with the first, the sharp sensor model prefers an event
    6+ ahead, which only the full mode's Poisson tail reaches (see the issue note).
    """
    sigma = np.full(32, 0.5)
    chain = one_chain(200, rng)
    lim = EventMatcher(MatchingConfig(transitions="limited"), sigma)
    full = EventMatcher(MatchingConfig(transitions="full"), sigma)
    lim.track([chain])
    full.track([chain])
    one_step, drift = 0.0, 0.0
    for tau in range(130):  # the robot drives the route again with fresh sonar noise
        q = min(tau, 199)
        o = np.clip(chain.observations[q] + rng.normal(0, 0.05, 32), 0, 5)
        b = int(chain.behaviors[q])
        shared = EventMatcher(MatchingConfig(transitions="limited"), sigma)
        shared.track([chain])
        shared.set_belief(0, full.belief(0))
        shared.update(o, b)
        lim.update(o, b)
        full.update(o, b)
        one_step = max(one_step, float(np.max(np.abs(shared.belief(0) - full.belief(0)))))
        drift = max(drift, float(np.max(np.abs(lim.belief(0) - full.belief(0)))))
    assert one_step < 1.5e-3
    assert drift < 5e-3


def test_batched_episodes_equal_separate_filters(rng: np.random.Generator) -> None:
    sigma = np.full(32, 0.5)
    cfg = MatchingConfig()
    chains = [Chain(i, corridor_readings(n, 32, rng), rng.integers(0, 3, n).astype(np.int32))
              for i, n in enumerate([1, 3, 17, 40])]
    together = EventMatcher(cfg, sigma)
    together.track(chains)
    alone = []
    for c in chains:
        mt = EventMatcher(cfg, sigma)
        mt.track([c])
        alone.append(mt)
    for _ in range(10):
        o = rng.uniform(0, 5, 32)
        together.update(o, 2)
        for mt in alone:
            mt.update(o, 2)
    for i, mt in enumerate(alone):
        np.testing.assert_allclose(together.belief(i), mt.belief(0), rtol=1e-12, atol=1e-15)


def test_beliefs_carry_across_recall_changes(rng: np.random.Generator) -> None:
    sigma = np.full(32, 0.5)
    a, b = one_chain(20, rng), Chain(9, corridor_readings(15, 32, rng), np.zeros(15, np.int32))
    mt = EventMatcher(MatchingConfig(), sigma)
    mt.track([a])
    for q in range(4):
        mt.update(a.observations[q], int(a.behaviors[q]))
    before = mt.belief(0)
    mt.track([b, a])  # a newer episode was stored and is recalled first
    np.testing.assert_array_equal(mt.belief(1), before)
    assert mt.belief(0)[0] == 1.0  # the new one starts on its virtual event


def test_motion_model_against_scipy_poisson() -> None:
    d = np.arange(0, 40)
    np.testing.assert_allclose(poisson_pmf(d, 1.0), scipy.stats.poisson.pmf(d, 1.0), rtol=1e-12)
    np.testing.assert_allclose(poisson_pmf(d, 2.5), scipy.stats.poisson.pmf(d, 2.5), rtol=1e-12)
    cfg = MatchingConfig(epsilon_m=0.01, kappa_m=0.3)
    t = MotionModel(cfg).matrix(np.array([0, 1, 0, 0, 1, 1], np.int32), executed=0)
    for j in range(7):
        for q in range(1, 7):
            w = 1.0 if [0, 1, 0, 0, 1, 1][q - 1] == 0 else 0.3
            expect = (w * scipy.stats.poisson.pmf(q - j, 1.0) if q > j else 0.0) + 0.01  # Eq 13
            assert math.isclose(t[j, q], expect, rel_tol=1e-12)
    assert np.all(t[:, 0] == 0.0)


def test_entropy_bounds_and_novelty() -> None:
    assert normalised_entropy(np.full(64, 1 / 64)) == pytest.approx(1.0)
    assert normalised_entropy(np.eye(1, 64, 5)[0]) == 0.0
    # Every event looks the same: the belief is the prediction. By hand: from the virtual event,
    # pred_q = Poisson(q; 1) for q = 1..5 (the band) plus epsilon_m; its normalised entropy is ~0.37.
    q = np.arange(1, 51)
    pred = np.where(q <= 5, scipy.stats.poisson.pmf(q, 1.0), 0.0) + MatchingConfig().epsilon_m
    p = pred / pred.sum()
    h = float(-(p * np.log2(p)).sum() / np.log2(50))
    for theta, matched in ((0.3, False), (0.5, True)):  # theta_H on either side of h (Eq 16)
        mt = EventMatcher(MatchingConfig(theta_h=theta), np.ones(2))
        mt.track([Chain(1, np.zeros((50, 2)), np.zeros(50, np.int32))])
        (match,) = mt.update(np.zeros(2), 0)
        assert match.entropy == pytest.approx(h, rel=1e-9) and 0.3 < h < 0.5
        assert match.matched is matched and match.event == (0 if matched else -1) and match.argmax == 0
    # Distinct events and the reading of e_1: the belief is sharp, the event is matched.
    obs = np.repeat(np.arange(50.0)[:, None], 2, axis=1)
    sharp = EventMatcher(MatchingConfig(theta_h=0.5, epsilon_m=0.0), np.full(2, 0.1),
                         sensor=LikelihoodConfig(aggregation="sum"))
    sharp.track([Chain(2, obs, np.zeros(50, np.int32))])
    (hit,) = sharp.update(obs[0], 0)
    assert hit.matched and hit.event == 0 and hit.entropy < 0.5 and hit.peak > 0.99


def test_no_forward_mass_relocalises() -> None:
    cfg = MatchingConfig(epsilon_m=0.0)
    obs = np.arange(5, dtype=float)[:, None]
    mt = EventMatcher(cfg, np.ones(1))
    mt.track([Chain(0, obs, np.zeros(5, np.int32))])
    for q in range(8):  # runs past the end of the chain
        mt.update(obs[min(q, 4)], 0)
        bel = mt.belief(0)
        assert np.all(np.isfinite(bel)) and bel.sum() == pytest.approx(1.0)
    assert mt.relocalisations > 0


readings = st.one_of(st.just(0.0), st.just(5.0), st.floats(0.0, 5.0))


@settings(max_examples=40, deadline=None)
@given(
    st.integers(1, 60),
    st.integers(0, 2**31),
    st.sampled_from(["limited", "full"]),
    st.sampled_from([0.0, 1e-3]),
    st.sampled_from(["sum", "mean"]),
    arrays(np.float64, (5, 32), elements=readings),
)
def test_belief_invariants(n: int, seed: int, mode: str, eps: float, agg: str, observations: np.ndarray) -> None:
    rng = np.random.default_rng(seed)
    obs = rng.choice([0.0, 0.2, 5.0], size=(n, 32)) + rng.uniform(0, 0.01, (n, 32))
    cfg = MatchingConfig(transitions=mode, epsilon_m=eps)  # type: ignore[arg-type]
    sensor = LikelihoodConfig(aggregation=agg)  # type: ignore[arg-type]
    mt = EventMatcher(cfg, np.full(32, 0.05), sensor=sensor)  # sharp: likelihoods of -10^5 nats
    mt.track([Chain(0, obs, rng.integers(0, 3, n).astype(np.int32))])
    for o in observations:
        (match,) = mt.update(o, int(rng.integers(0, 3)))
        bel = mt.belief(0)[1:]
        assert np.all(np.isfinite(bel)) and np.all(bel >= 0.0)
        assert bel.sum() == pytest.approx(1.0, abs=1e-12)
        h = -np.sum(bel[bel > 0] * np.log2(bel[bel > 0]))
        assert -1e-12 <= h <= math.log2(n) + 1e-9 if n > 1 else h == pytest.approx(0.0, abs=1e-12)
        assert 0.0 <= match.entropy <= 1.0


def _flat_run(matching: MatchingConfig, steps: int) -> np.ndarray:
    """The belief after ``steps`` updates on an 80-event episode whose readings are all alike (the sensor
    model says nothing), started on event 8, the robot running behavior 0 throughout; the episode
    stores behavior 0 up to event 12 and behavior 1 after it (a demonstration's switch)."""
    n = 80
    behaviors = np.where(np.arange(1, n + 1) <= 12, 0, 1).astype(np.int32)
    matcher = EventMatcher(matching, np.ones(4))
    matcher.track([Chain(0, np.ones((n, 4)), behaviors)])
    start = np.zeros(n + 1)
    start[8] = 1.0
    matcher.set_belief(0, start)
    for _ in range(steps):
        matcher.update(np.ones(4), 0)
    return matcher.belief(0)


def test_the_default_does_not_hold_the_belief_at_its_own_behavior() -> None:
    # Eq 13 with kappa_m = 1 and readings that say nothing is the motion model alone: the belief's mean
    # moves by the mean of the band d = 0..5 (stay weight 2) per update, past the episode's switch to
    # another behavior as before it; with kappa_m = 0.5 the behavior that ran holds it short of the switch
    matching = default_config().matching
    pmf = poisson_pmf(np.arange(6), matching.d_bar)
    pmf[0] *= matching.stay_weight
    advance = float(np.dot(np.arange(6), pmf) / pmf.sum())
    steps = 8
    bel = _flat_run(matching, steps)
    assert float(np.dot(np.arange(bel.shape[0]), bel)) == pytest.approx(8 + steps * advance, abs=1e-9)
    held = _flat_run(dataclasses.replace(matching, kappa_m=0.5), steps)
    assert held[13:].sum() < 0.5 * bel[13:].sum()
    assert float(np.dot(np.arange(held.shape[0]), held)) < 12.5 < float(np.dot(np.arange(bel.shape[0]), bel))
