"""A manoeuvre's end as an observation: ``condition_on_end`` beside the matcher, against hand-computed cases."""

from __future__ import annotations

import numpy as np
import pytest

from episodic_air.config import MatchingConfig
from episodic_air.episodic.conditioning import condition_on_end, run_ends
from episodic_air.episodic.matching import Chain, EventMatcher


def naive_run_ends(behaviors: list[int], behavior: int) -> list[bool]:
    """Each event: is it the last of a run of ``behavior``, or one event before or after such a last?"""
    n = len(behaviors)
    last = [behaviors[q] == behavior and (q == n - 1 or behaviors[q + 1] != behavior) for q in range(n)]
    return [any(0 <= q + d < n and last[q + d] for d in (-1, 0, 1)) for q in range(n)]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_run_ends_matches_a_naive_loop(seed: int) -> None:
    b = np.random.default_rng(seed).integers(0, 3, 40)
    for behavior in range(4):
        assert run_ends(b, behavior).tolist() == naive_run_ends(b.tolist(), behavior)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_a_done_manoeuvre_weighs_the_belief_toward_where_its_runs_end(backend: str) -> None:
    rng = np.random.default_rng(3)
    behaviors = np.array([0, 0, 1, 1, 1, 2, 2, 1, 1, 0])  # behavior 1 ends at events 4 and 8
    other = np.array([0, 0, 0, 2, 2, 2, 2, 2, 0, 0])  # behavior 1 never ends here
    chains = [Chain(1, rng.uniform(0.5, 5.0, (10, 4)), behaviors), Chain(2, rng.uniform(0.5, 5.0, (10, 4)), other)]
    m = EventMatcher(MatchingConfig(), np.full(4, 0.5), backend)
    m.track(chains)
    belief = np.array([0.0, 0.05, 0.05, 0.1, 0.2, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1])  # virtual event 0 first
    for i in range(2):
        m.set_belief(i, belief)
    matches = condition_on_end(m, 1, 0.1)
    # hand-computed: events 3-5 and 7-9 (each end +-1) keep their mass, the others are weighed by 0.1
    near = np.array([0, 0, 0, 1, 1, 1, 0, 1, 1, 1], dtype=bool)
    expected = belief.copy()
    expected[1:] *= np.where(near, 1.0, 0.1)
    np.testing.assert_allclose(m.belief(0), expected / expected.sum())
    np.testing.assert_allclose(m.belief(1), belief)  # no run of behavior 1 ends in episode 2
    assert matches[0].argmax == 3  # the most belief was there, beside the first end, and it stays
    assert condition_on_end(m, 5, 0.1)[0].argmax == 3  # a behavior no episode has: nothing changes
    with pytest.raises(ValueError, match="weight"):
        condition_on_end(m, 1, 0.0)
