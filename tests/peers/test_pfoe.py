"""PFoE: the motion step against hand counts, the weight against a naive loop of the formula, the vote."""

from __future__ import annotations

import math

import numpy as np
import pytest

from episodic_air.peers.pfoe import (
    PFoE,
    PFoESettings,
    log_likelihood,
    motion_step,
    pfoe_features,
    systematic_resample,
    vote,
)
from tests.peers.conftest import ramp_demonstration

N = 60_000


def _tolerance(p: float, n: int = N) -> float:
    return 5.0 * math.sqrt(p * (1 - p) / n)  # 5 sigma of a binomial share


def test_motion_stay_plus1_plus2_equal_shares() -> None:
    last = np.full(10_000, 9_999, dtype=np.int64)  # one long episode: nothing falls off
    s = PFoESettings(redraw_prob=0.0)
    moved = motion_step(np.full(N, 100, dtype=np.int64), last, s, np.random.default_rng(1))
    shares = np.bincount(moved - 100, minlength=3) / N
    assert set(np.unique(moved - 100)) == {0, 1, 2}
    np.testing.assert_allclose(shares, [1 / 3, 1 / 3, 1 / 3], atol=_tolerance(1 / 3))


def test_motion_replay_node_shares() -> None:
    last = np.full(10_000, 9_999, dtype=np.int64)
    s = PFoESettings(redraw_prob=0.0, advance_probs=(0.5, 0.25, 0.25))
    moved = motion_step(np.full(N, 100, dtype=np.int64), last, s, np.random.default_rng(2))
    np.testing.assert_allclose(np.bincount(moved - 100, minlength=3) / N, [0.5, 0.25, 0.25], atol=_tolerance(0.5))


def test_motion_redraw_fraction() -> None:
    n_events = 1_000
    last = np.full(n_events, n_events - 1, dtype=np.int64)
    s = PFoESettings(redraw_prob=0.1, advance_probs=(1.0, 0.0, 0.0))  # stay: only a redraw moves a particle
    moved = motion_step(np.full(N, 500, dtype=np.int64), last, s, np.random.default_rng(3))
    expected = 0.1 * (1 - 1 / n_events)  # a redraw may land on 500 again
    assert abs(np.mean(moved != 500) - expected) < _tolerance(expected)
    # the redrawn ones are uniform over the events: each tenth of the range holds ~1/10 of them
    redrawn = moved[moved != 500]
    np.testing.assert_allclose(np.bincount(redrawn // 100, minlength=10) / redrawn.size, 0.1, atol=0.02)


def test_motion_off_the_end_is_redrawn_and_never_crosses_episodes() -> None:
    # two episodes of 50 events each: 0..49 and 50..99
    last = np.concatenate([np.full(50, 49), np.full(50, 99)]).astype(np.int64)
    s = PFoESettings(redraw_prob=0.0, advance_probs=(0.0, 1.0, 0.0))
    at_end = motion_step(np.full(N, 49, dtype=np.int64), last, s, np.random.default_rng(4))
    # every particle fell off episode 0's end: uniform over all 100 events, not all at 50
    assert np.mean(at_end == 50) < 0.05
    np.testing.assert_allclose(np.mean(at_end < 50), 0.5, atol=_tolerance(0.5))
    inside = motion_step(np.full(N, 10, dtype=np.int64), last, s, np.random.default_rng(4))
    assert np.all(inside == 11)


def test_motion_another_seed_another_draw() -> None:
    last = np.full(1_000, 999, dtype=np.int64)
    idx = np.full(500, 10, dtype=np.int64)
    a = motion_step(idx, last, PFoESettings(), np.random.default_rng(5))
    b = motion_step(idx, last, PFoESettings(), np.random.default_rng(5))
    c = motion_step(idx, last, PFoESettings(), np.random.default_rng(6))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_weight_against_a_naive_loop_of_the_formula() -> None:
    rng = np.random.default_rng(7)
    stored = np.hstack([rng.uniform(0.0, 5.0, (40, 16)), rng.integers(0, 2, (40, 16))])
    stored[3, 2] = 0.0  # a zero reading: floored before the log
    z = np.hstack([rng.uniform(0.0, 5.0, 16), rng.integers(0, 2, 16)])
    floor = 0.05
    ranges = np.arange(32) < 16
    got = log_likelihood(pfoe_features(z, floor, ranges), pfoe_features(stored, floor, ranges))
    for row in range(stored.shape[0]):
        w = 1.0
        for s in range(32):
            if s < 16:
                d = math.log10(max(z[s], floor)) - math.log10(max(stored[row, s], floor))
            else:
                d = z[s] - stored[row, s]
            w *= 1.0 / (1.0 + abs(d))
        assert got[row] == pytest.approx(math.log(w), rel=1e-12, abs=1e-12)


def test_vote_is_the_weighted_majority() -> None:
    codes = np.array([0, 1, 1, 2])
    w = np.array([0.4, 0.25, 0.25, 0.1])  # behavior 1: 0.5 > 0.4 > 0.1
    assert vote(codes, np.log(w), 3) == 1
    assert vote(codes, np.log(w) - 1e4, 3) == 1  # unnormalised, far below exp's range: same answer
    assert vote(codes, np.log(np.array([0.6, 0.15, 0.15, 0.1])), 3) == 0


def test_systematic_resample_keeps_floor_or_ceil_copies() -> None:
    w = np.array([0.05, 0.5, 0.2, 0.25])
    keep = systematic_resample(np.log(w) + 3.0, np.random.default_rng(8))
    counts = np.bincount(keep, minlength=4)
    assert counts.sum() == 4
    assert np.all((counts == np.floor(4 * w)) | (counts == np.ceil(4 * w)))


def test_replays_a_demonstration_it_was_taught() -> None:
    demos = [ramp_demonstration(noise=0.05, seed=k) for k in range(3)]
    peer = PFoE(demos, seed=9, settings=PFoESettings(particles=500))
    probe = ramp_demonstration(noise=0.05, seed=42)
    peer.begin("room2")
    acts = np.array([peer.act(o) for o in probe.observations])
    assert np.mean(acts == probe.behaviors) > 0.9
    w = np.exp(peer.log_weights)
    assert np.all(np.isfinite(peer.log_weights)) and w.sum() == pytest.approx(1.0)


def test_far_readings_keep_a_proper_belief() -> None:
    peer = PFoE([ramp_demonstration()], seed=10, settings=PFoESettings(particles=200))
    peer.begin("room2")
    far = np.concatenate([np.zeros(16), np.ones(16)])  # nothing like the taught readings
    for _ in range(5):
        assert peer.act(far) in (3, 7)
    assert np.all(np.isfinite(peer.log_weights)) and np.exp(peer.log_weights).sum() == pytest.approx(1.0)


def test_seed_reproduces_and_another_seed_differs() -> None:
    demos = [ramp_demonstration(noise=0.1, seed=k) for k in range(2)]
    probe = ramp_demonstration(noise=0.1, seed=11).observations

    def run(seed: int) -> tuple[list[int], np.ndarray]:
        peer = PFoE(demos, seed=seed, settings=PFoESettings(particles=100))
        peer.begin("room2")
        acts = [peer.act(o) for o in probe[:30]]
        return acts, peer.index.copy()

    a, ia = run(12)
    b, ib = run(12)
    _, ic = run(13)
    assert a == b
    np.testing.assert_array_equal(ia, ib)
    assert not np.array_equal(ia, ic)


def test_bad_settings_and_readings() -> None:
    with pytest.raises(ValueError, match="pfoe settings"):
        PFoESettings(advance_probs=(0.5, 0.5, 0.5))
    peer = PFoE([ramp_demonstration()], seed=0)
    with pytest.raises(ValueError, match="before begin"):
        peer.act(np.zeros(32))
    peer.begin("room2")
    with pytest.raises(ValueError, match="expected 32 finite readings"):
        peer.act(np.full(32, np.nan))
