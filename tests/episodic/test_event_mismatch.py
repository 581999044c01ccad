"""Matching survives a missed or an extra event (issue: events at places sample slightly different
sets on two runs of one route): replaying an episode with one of its events dropped, or with an
event inserted between two of its own, the belief's peak is back on the true event within two
events and never more than one event off."""

from __future__ import annotations

import numpy as np
import pytest

from episodic_air.config import MatchingConfig
from episodic_air.episodic.matching import Chain, EventMatcher

N = 40
SIGMA = np.full(32, 0.5)


def _replay(stored: np.ndarray, behaviors: np.ndarray, queries: list[tuple[np.ndarray, int, int]],
            config: MatchingConfig | None = None) -> list[int]:
    """The peak (stored event index, 0-based) after each query (reading, executed behavior, true index)."""
    mt = EventMatcher(MatchingConfig() if config is None else config, SIGMA)
    mt.track([Chain(1, stored, behaviors)])
    peaks = []
    for o, executed, _ in queries:
        mt.update(o, executed)
        belief = mt.belief(0)
        assert np.all(np.isfinite(belief)) and belief.min() >= 0 and belief.sum() > 0
        peaks.append(int(np.argmax(belief[1:])))
    return peaks


def _episode(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An episode of places that differ (the sonars 0.3-5 m at random, bumpers silent) and the same
    route driven again: each reading moved by 0.1 m of noise."""
    rng = np.random.default_rng(seed)
    stored = np.zeros((N, 32))
    stored[:, :16] = rng.uniform(0.3, 5.0, (N, 16))
    again = stored.copy()
    again[:, :16] = np.clip(again[:, :16] + rng.normal(0.0, 0.1, (N, 16)), 0.0, 5.0)
    behaviors = (np.arange(N) // 9 % 3).astype(np.int32)
    return stored, again, behaviors


def _inserted(again: np.ndarray, behaviors: np.ndarray, k: int) -> list[tuple[np.ndarray, int, int]]:
    """The route driven again with one more event between k and k + 1: a reading halfway, the robot
    has not reached k + 1 yet (its true index is still k)."""
    queries = [(again[i], int(behaviors[i]), i) for i in range(k + 1)]
    queries.append(((again[k] + again[k + 1]) / 2.0, int(behaviors[k]), k))
    return queries + [(again[i], int(behaviors[i]), i) for i in range(k + 1, N)]


def _assert_made_up(peaks: list[int], queries: list[tuple[np.ndarray, int, int]], k: int) -> None:
    """Never more than one event off, and on the true event from two events past k on."""
    truth = [q[2] for q in queries]
    errors = [abs(p - t) for p, t in zip(peaks, truth, strict=True)]
    assert max(errors) <= 1, errors
    assert all(e == 0 for t, e in zip(truth, errors, strict=True) if t >= k + 2), errors


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("k", [8, 19, 30])
def test_a_dropped_event_costs_at_most_one_event_and_is_made_up(seed: int, k: int) -> None:
    stored, again, behaviors = _episode(seed)
    queries = [(again[i], int(behaviors[i]), i) for i in range(N) if i != k]
    _assert_made_up(_replay(stored, behaviors, queries), queries, k)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("k", [8, 19, 30])
def test_an_inserted_event_costs_at_most_one_event_and_is_made_up(seed: int, k: int) -> None:
    stored, again, behaviors = _episode(seed)
    queries = _inserted(again, behaviors, k)
    _assert_made_up(_replay(stored, behaviors, queries), queries, k)


def test_the_filter_without_the_stay_and_far_moves_falls_behind() -> None:
    """The check can fail: with no stay term and a motion model that moves one event a step only,
    an inserted event pushes the belief one event ahead for good."""
    stored, again, behaviors = _episode(0)
    queries = _inserted(again, behaviors, 19)
    peaks = _replay(stored, behaviors, queries, MatchingConfig(d_bar=0.01, stay_weight=0.0, epsilon_m=0.0))
    assert max(abs(p - q[2]) for p, q in zip(peaks, queries, strict=True)) >= 1
