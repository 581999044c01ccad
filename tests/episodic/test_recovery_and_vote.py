"""Belief-weighted selection (selection.rule = "belief") and recovery (an unknown start, a lost belief,
a wrong place held)."""

from __future__ import annotations

import numpy as np
import pytest

from episodic_air.config import AIRConfig, ConfigError, MatchingConfig, SelectionConfig, default_config
from episodic_air.episodic.likelihood import sigma_vector
from episodic_air.episodic.matching import Chain, EventMatcher, Match
from episodic_air.episodic.motion import MotionModel
from episodic_air.episodic.recovery import Recovery, belief_misfit, spread_beliefs, start_misfit
from episodic_air.episodic.selection import UtilityCache, select_behavior, select_by_belief


def _chain(eid: int, rewards: list[float], m: int = 2) -> Chain:
    n = len(rewards)
    return Chain(eid, np.zeros((n, m)), np.array([0, 0, 1, 1], dtype=np.int32)[:n], np.array(rewards))


def test_one_vote_per_episode_by_hand_and_the_paper_form_against_it() -> None:
    cfg = default_config()
    cache = UtilityCache(cfg.matching)
    a, b, c = _chain(1, [0, 0, 0, 1]), _chain(2, [0, 0, 0, 1]), _chain(3, [0, 0, 0, 0])
    episodes = {1: a, 2: b, 3: c}
    # A is half on e_1 (next: behavior 0) and half on e_2 (next: behavior 1); B is on e_1; C never
    # reached its goal (every Q = 0): pi_A = {0: .5, 1: .5}, pi_B = {0: 1}, C no vote -> {0: .75, 1: .25}
    beliefs = {1: np.array([0, .5, .5, 0, 0]), 2: np.array([0, 1.0, 0, 0, 0]), 3: np.array([0, 0, 1.0, 0, 0])}
    matches = [Match(1, 1, 1, 0.1, 0.5), Match(2, 0, 0, 0.1, 1.0), Match(3, 1, 1, 0.1, 1.0)]
    sel = select_by_belief(matches, beliefs, episodes, cache, cfg.selection)
    assert sel.behavior == 0 and not sel.fallback
    assert sel.scores == pytest.approx({0: 0.75, 1: 0.25})
    assert sorted(sel.support[0]) == [1, 2] and sel.support[1] == [1]
    # Eq 20 as printed: A's matched event e_2 (one event nearer the reward) alone backs behavior 1 and wins
    paper = select_behavior(matches[:2], episodes, cache, SelectionConfig())
    assert paper.behavior == 1
    # nothing votes (only the failed episode matched): the fallback, as with an empty Gamma+(b)
    only_c = select_by_belief([matches[2]], beliefs, episodes, cache, SelectionConfig(fallback_behavior=7))
    assert only_c.fallback and only_c.behavior == 7


def test_start_misfit_closed_form() -> None:
    assert start_misfit(np.array([-5.0, -4.0, -1.0, -0.5]), 2) == pytest.approx(3.5)
    assert start_misfit(np.array([-0.1, -4.0, -1.0]), 2) == 0.0
    # the last 2 events (the arrival) are left out: a start that looks like the goal room is no misfit
    assert start_misfit(np.array([-3.0, -4.0, -2.5, -2.0, -5.0, -0.2, -0.1]), 2) == pytest.approx(1.0)
    assert start_misfit(np.array([-3.0, -4.0, -2.5, -2.0, -5.0, -0.2, -0.1]), 1) == pytest.approx(2.8)


def _matcher(cfg: AIRConfig) -> tuple[EventMatcher, dict[int, Chain], np.ndarray]:
    sigma = sigma_vector(cfg.likelihood.sigma, 2)
    # two episodes along one line of readings 0.0, 0.5, ..., 4.5 (distinct places)
    obs = np.stack([np.linspace(0, 4.5, 10), np.linspace(0, 4.5, 10)], axis=1)
    chains = {eid: Chain(eid, obs, np.zeros(10, dtype=np.int32), np.zeros(10)) for eid in (1, 2)}
    m = EventMatcher.from_config(cfg, sigma, backend="numpy")
    m.track(list(chains.values()))
    return m, chains, sigma


def test_an_unknown_start_is_spread_and_a_known_one_is_not() -> None:
    cfg = default_config()
    m, chains, sigma = _matcher(cfg)
    rec = Recovery(cfg.recovery, cfg.likelihood, sigma)
    middle = np.array([3.0, 3.0])  # the place of e_7: far from the first 5 events' readings
    assert rec.before_update(m, chains, middle, 0)
    assert m.update(middle, 0)[0].argmax == 6  # spread, then the sensor model finds e_7 at once
    assert not rec.before_update(m, chains, middle, 0)  # only a run's first cycle is a start
    m, chains, _ = _matcher(cfg)
    rec = Recovery(cfg.recovery, cfg.likelihood, sigma)
    assert not rec.before_update(m, chains, np.array([0.0, 0.0]), 0)  # the episodes' own start: kept
    assert m.belief(0)[0] == 1.0  # still on the virtual event 0
    m, chains, _ = _matcher(cfg)
    rec.reset()
    rec.forget_start()  # the caller says the start is unknown: spread whatever the reading
    assert rec.before_update(m, chains, np.array([0.0, 0.0]), 0) and m.belief(0)[0] == 0.0
    off = Recovery(AIRConfig().recovery, cfg.likelihood, sigma)  # the paper: never
    m, chains, _ = _matcher(cfg)
    assert not off.before_update(m, chains, middle, 0)


def test_a_start_the_caller_knows_is_not_spread_by_the_misfit_test_once() -> None:
    cfg = default_config()
    m, chains, sigma = _matcher(cfg)
    rec = Recovery(cfg.recovery, cfg.likelihood, sigma)
    middle = np.array([3.0, 3.0])  # a misfit to the starts: spread, unless the caller knows the start
    rec.know_start()
    assert not rec.before_update(m, chains, middle, 0) and m.belief(0)[0] == 1.0
    m, chains, _ = _matcher(cfg)
    rec.reset()  # the next run: known no longer, the misfit test is back
    assert rec.before_update(m, chains, middle, 0)
    m, chains, _ = _matcher(cfg)
    rec.reset()
    rec.know_start()
    rec.forget_start()  # the later word wins: unknown
    assert rec.before_update(m, chains, np.array([0.0, 0.0]), 0)


def test_a_belief_at_every_episodes_end_is_spread_after_lost_events() -> None:
    cfg = default_config()
    m, chains, sigma = _matcher(cfg)
    rec = Recovery(cfg.recovery, cfg.likelihood, sigma)
    end = np.array([4.5, 4.5])
    fired = []
    for _ in range(6):
        matches = m.update(end, 0)
        fired.append(rec.lost(m, matches))
        if fired[-1]:
            belief = m.belief(0)
            assert np.all(belief[1:] == pytest.approx(0.1)) and belief[0] == 0.0  # uniform over e_1..e_10
    assert fired.index(True) >= cfg.recovery.lost_events - 1  # not before lost_events events in a row
    assert fired.count(True) >= 1
    assert fired[fired.index(True) + 1] is False  # and not again on the next event


def test_spread_beliefs_by_hand() -> None:
    rng = np.random.default_rng(4)
    chains = [Chain(1, rng.uniform(0.5, 5.0, (4, 3)), np.zeros(4, np.int32)),
              Chain(2, rng.uniform(0.5, 5.0, (2, 3)), np.zeros(2, np.int32))]
    m = EventMatcher(MatchingConfig(), np.full(3, 0.5))
    m.track(chains)
    m.set_belief(0, np.array([0.0, 0.5, 0.5, 0.0, 0.0]))
    m.set_belief(1, np.array([0.0, 1.0, 0.0]))
    spread_beliefs(m, 0.4, episodes=[0])  # 0.6 of the old belief + 0.4 / 4 on each event
    np.testing.assert_allclose(m.belief(0), [0.0, 0.4, 0.4, 0.1, 0.1])
    np.testing.assert_allclose(m.belief(1), [0.0, 1.0, 0.0])  # not among the episodes: kept
    spread_beliefs(m)
    np.testing.assert_allclose(m.belief(0), [0.0, 0.25, 0.25, 0.25, 0.25])
    np.testing.assert_allclose(m.belief(1), [0.0, 0.5, 0.5])
    with pytest.raises(ValueError, match="weight"):
        spread_beliefs(m, 1.5)


def test_belief_misfit_by_hand() -> None:
    # the default's motion: stay 2 f_p(0), f_p(d; 1) = e^-1 / d!; a belief on e_1 predicts e_1, e_2, e_3 as
    # 2 : 1 : 1/2 (= 4/7, 2/7, 1/7); the reading fits e_3 best (log-likelihood 0, the others -5)
    motion = MotionModel(default_config().matching)
    ll = np.array([-5.0, -5.0, 0.0])
    misfit = belief_misfit(ll, np.array([0.0, 1.0, 0.0, 0.0]), motion, np.zeros(3, np.int32), 0)
    assert misfit == pytest.approx(-np.log(4 / 7 * np.exp(-5) + 2 / 7 * np.exp(-5) + 1 / 7))
    # the belief already predicts the best event: no misfit
    assert belief_misfit(ll, np.array([0.0, 0.0, 0.0, 1.0]), motion, np.zeros(3, np.int32), 0) == pytest.approx(0.0)


@pytest.mark.parametrize("cfg", [default_config().matching,
                                 MatchingConfig(epsilon_m=0.01, kappa_m=0.3, stay_weight=0.5)])
def test_belief_misfit_against_the_full_motion_matrix(cfg: MatchingConfig) -> None:
    # the independent reference: Eq 13-14 built in full (MotionModel.matrix, cut to the window as the
    # limited transitions are), the prediction b T, and the log of the predicted likelihood summed naively
    motion = MotionModel(cfg)
    rng = np.random.default_rng(11)
    for _ in range(20):
        n = int(rng.integers(2, 30))
        behaviors = rng.integers(0, 3, n).astype(np.int32)
        executed = int(rng.integers(0, 3))
        belief = rng.dirichlet(np.ones(n + 1)) * (rng.uniform(size=n + 1) < 0.4)
        belief[1 + int(rng.integers(n))] += 0.1
        belief /= belief.sum()
        ll = rng.normal(-3.0, 2.0, n)
        full = motion.matrix(behaviors, executed)
        idx = np.arange(n + 1)
        full[idx[None, :] - idx[:, None] > cfg.window] = cfg.epsilon_m  # the limited transitions: d <= window
        full[:, 0] = 0.0
        pred = belief @ full
        w = pred[1:] / pred[1:].sum()
        want = ll.max() - np.log(np.sum(w * np.exp(ll)))
        got = belief_misfit(ll, belief, motion, behaviors, executed)
        assert got == pytest.approx(want, rel=1e-9, abs=1e-9) and got >= 0.0


def test_a_wrong_place_held_is_spread_when_the_misfits_cusum_alarms() -> None:
    # an alarm high enough that one event's misfit does not reach it: the sum over events does
    cfg = default_config().with_(recovery__misfit_alarm_nats=40.0)
    m, chains, sigma = _matcher(cfg)
    rec = Recovery(cfg.recovery, cfg.likelihood, sigma)
    start = np.array([0.0, 0.0])
    assert not rec.before_update(m, chains, start, 0)  # the first cycle: the start fits, kept
    m.update(start, 0)
    far = np.array([4.5, 4.5])  # the robot now reads e_10's place; the belief is near e_1
    drift, alarm = cfg.recovery.misfit_drift_nats, cfg.recovery.misfit_alarm_nats
    cusum, fired_at = 0.0, None
    for k in range(1, 30):
        misfits = [belief_misfit(rec._model(chains[eid]).log_likelihood(far), m.belief(i), m.motion,
                                 chains[eid].behaviors, 0) for i, eid in enumerate(m.episode_ids)]
        cusum = max(0.0, cusum + float(np.median(misfits)) - drift)  # Page's CUSUM, by hand
        spread = rec.before_update(m, chains, far, 0)
        assert spread == (cusum > alarm)
        if spread:
            fired_at = k
            assert np.all(m.belief(0)[1:] == pytest.approx(0.1))  # uniform over e_1..e_10
            break
        m.predict(0)  # the belief moves on but no reading pulls it (stays near the start)
    assert fired_at is not None and fired_at >= 2
    m.update(far, 0)
    assert m.matches()[0].argmax == 9  # spread, the sensor model finds e_10
    # the paper's recovery, and the default's with the rule off: never
    for off in (AIRConfig().recovery, default_config().with_(recovery__relocalise_on_misfit=False).recovery):
        m, chains, _ = _matcher(cfg)
        rec = Recovery(off, cfg.likelihood, sigma)
        rec.know_start()
        assert not any(rec.before_update(m, chains, far, 0) for _ in range(30))


@pytest.mark.parametrize("weight", [0.3, 0.7])
def test_a_soft_misfit_spread_keeps_the_rest_of_the_held_belief(weight: float) -> None:
    cfg = default_config().with_(recovery__misfit_alarm_nats=40.0, recovery__misfit_spread_weight=weight)
    m, chains, sigma = _matcher(cfg)
    rec = Recovery(cfg.recovery, cfg.likelihood, sigma)
    start = np.array([0.0, 0.0])
    rec.before_update(m, chains, start, 0)
    m.update(start, 0)
    far = np.array([4.5, 4.5])
    held = None
    for _ in range(30):
        before = [m.belief(i).copy() for i in range(len(m.episode_ids))]
        if rec.before_update(m, chains, far, 0):
            held = before
            break
        m.predict(0)
    assert held is not None
    for i, old in enumerate(held):  # (1 - w) of the held belief + w / n on each of e_1..e_n, by hand
        want = (1.0 - weight) * old
        want[1:] += weight / (old.shape[0] - 1)
        np.testing.assert_allclose(m.belief(i), want, rtol=1e-12, atol=1e-15)
        assert m.belief(i).sum() == pytest.approx(1.0) and np.all(m.belief(i) >= 0.0)
    assert rec.spreads == 1
    with pytest.raises(ConfigError, match="misfit_spread_weight"):
        default_config().with_(recovery__misfit_spread_weight=0.0)

