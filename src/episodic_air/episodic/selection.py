"""Behavior selection (Eq 18-20): utilities along the chain, Gamma+(b), and the argmax.

Eq 18 as printed reads ``U(e_i) = r_i - sum ...``; the minus is a typesetting slip (the Bellman
equation adds the expected utility of the successors). We compute

    U(e_i) = r_i + sum_{d >= 1} Poisson(d; d_bar) w_{i,d} U(e_{i+d}),
    w_{i,d} = 1 if b_{i+d} = b_{i+1} else kappa_m,

the transition of Eq 13 (:class:`~episodic_air.episodic.motion.MotionModel`) with the behavior
b_{i+1} stored in the next event and epsilon_m = 0 (footnote of Eq 19). The chain is
unidirectional, so one backward pass from the last event gives every utility without value
iteration; the Poisson mass over d >= 1 is 1 - e^-d_bar < 1, so the recursion contracts with no
discount factor.

"All successors" (``utility_window = 0``) is truncated where Poisson(d; d_bar) drops below
1e-18 of its peak -- terms that cannot change a float64 sum -- so the pass is O(n) even for
10^6 events; the test checks it against a direct linear solve of the full system.

:func:`select_by_belief` is the departure of ``selection.rule = "belief"``: one vote per episode.

Gamma+(b) (Eq 19) is the set of matched episodes whose event after the matched one stores b;
Eq 20 averages the expected utility ``sum_{e'} p(e' | b, e^_[E]) U(e')`` over Gamma+(b) and takes
the argmax. With no matched episode at all the configured fallback behavior is returned.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from episodic_air.config import MatchingConfig, SelectionConfig
from episodic_air.episodic.kernels import utilities_backward
from episodic_air.episodic.matching import Chain, Match
from episodic_air.episodic.motion import motion_model

__all__ = ["Selection", "UtilityCache", "expected_utility", "select_behavior", "select_by_belief", "utilities"]

FloatArray = NDArray[np.float64]


def utilities(
    rewards: FloatArray,
    behaviors: NDArray[np.int32],
    matching: MatchingConfig,
    window: int = 0,
    backend: str = "numba",
) -> FloatArray:
    """U(e_i) for every event of one episode (Eq 18), one backward pass.

    ``backend="numba"`` runs :func:`~episodic_air.episodic.kernels.utilities_backward`;
    ``"numpy"`` is the reference loop below (the same sums in the same order).
    """
    n = rewards.shape[0]
    motion = motion_model(matching)
    horizon = motion.horizon(window, cap=max(n - 1, 1))
    pmf = motion.pmf(np.arange(horizon + 1))
    if backend == "numba":
        out: FloatArray = utilities_backward(
            np.ascontiguousarray(rewards, dtype=np.float64),
            np.ascontiguousarray(behaviors, dtype=np.int64),
            pmf,
            horizon,
            motion.kappa_m,
        )
        return out
    u = np.zeros(n)
    for i in range(n - 1, -1, -1):
        hi = min(n, i + 1 + horizon)
        if i + 1 < hi:
            succ = behaviors[i + 1 : hi]
            w = motion.weight(succ, int(behaviors[i + 1]))
            u[i] = rewards[i] + float(np.dot(pmf[1 : hi - i] * w, u[i + 1 : hi]))
        else:
            u[i] = rewards[i]
    return u


def expected_utility(
    u: FloatArray, behaviors: NDArray[np.int32], event: int, behavior: int, matching: MatchingConfig, window: int = 0
) -> float:
    """sum_{e'} p(e' | b, e^_[E]) U(e') of Eq 20 from the matched event ``event``, epsilon_m = 0."""
    n = u.shape[0]
    motion = motion_model(matching)
    horizon = motion.horizon(window, cap=max(n - 1, 1))
    hi = min(n, event + 1 + horizon)
    if event + 1 >= hi:
        return 0.0
    pmf = motion.pmf_table(horizon)[1 : hi - event]
    w = motion.weight(behaviors[event + 1 : hi], behavior)
    return float(np.dot(pmf * w, u[event + 1 : hi]))


class UtilityCache:
    """Utilities per episode id, computed once (episodes are immutable once stored).

    Alongside U it keeps the per-event expected utility of Eq 20 for the behavior stored in the
    next event, ``Q_i = sum_{e'} p(e' | b_{i+1}, e_i) U(e') = U_i - r_i``: Eq 18 with b = b_{i+1} is
    exactly the Eq 20 term, so selection reads Q at the matched event in O(1) (the test checks
    Q against :func:`expected_utility`).
    """

    def __init__(self, matching: MatchingConfig, window: int = 0) -> None:
        self.matching = matching
        self.window = window
        self._cache: dict[int, FloatArray] = {}
        self._q: dict[int, list[float]] = {}

    def get(self, episode_id: int, rewards: FloatArray, behaviors: NDArray[np.int32]) -> FloatArray:
        u = self._cache.get(episode_id)
        if u is None or u.shape[0] != rewards.shape[0]:
            u = utilities(rewards, behaviors, self.matching, self.window)
            self._cache[episode_id] = u
            self._q[episode_id] = (u - rewards).tolist()
        return u

    def q(self, episode_id: int, rewards: FloatArray, behaviors: NDArray[np.int32]) -> list[float]:
        """Q_i = U_i - r_i for every event of the episode (the Eq 20 term for b = b_{i+1})."""
        self.get(episode_id, rewards, behaviors)
        return self._q[episode_id]

    def __len__(self) -> int:
        return len(self._cache)


@dataclass(frozen=True)
class Selection:
    """The result of Eq 19-20."""

    behavior: int
    scores: dict[int, float] = field(default_factory=dict)  # b -> mean expected utility over Gamma+(b)
    support: dict[int, list[int]] = field(default_factory=dict)  # Gamma+(b) as episode ids
    fallback: bool = False  # True when Gamma+(b) was empty for every b


def select_behavior(
    matches: Sequence[Match],
    episodes: Mapping[int, Chain],
    cache: UtilityCache,
    config: SelectionConfig,
) -> Selection:
    """b* = argmax_b mean_{E in Gamma+(b)} sum_{e'} p(e' | b, e^_[E]) U(e')  (Eq 19-20).

    ``episodes`` maps episode id -> the recalled episode (with its rewards) for every matched episode.
    Ties go to the behavior with more supporting episodes, then the smaller id.
    """
    values: dict[int, list[float]] = {}
    support: dict[int, list[int]] = {}
    for m in matches:
        if not m.matched:
            continue
        chain = episodes[m.episode_id]
        rewards, behaviors = chain.rewards, chain.behaviors
        if rewards is None:
            raise ValueError(f"select_behavior: episode {m.episode_id} was recalled without its rewards")
        if m.event + 1 >= behaviors.shape[0]:
            continue  # the matched event is the last one: no e_{i+1}, not in any Gamma+(b)
        b = int(behaviors[m.event + 1])  # Eq 19: the behavior stored in the next event
        values.setdefault(b, []).append(cache.q(m.episode_id, rewards, behaviors)[m.event])  # Eq 20 term
        support.setdefault(b, []).append(m.episode_id)
    if not values:
        return Selection(config.fallback, fallback=True)
    scores = {b: sum(v) / len(v) for b, v in values.items()}  # Eq 20: mean over Gamma+(b)
    best = max(scores, key=lambda b: (scores[b], len(support[b]), -b))
    return Selection(best, scores, support)


def select_by_belief(
    matches: Sequence[Match],
    beliefs: Mapping[int, FloatArray],
    episodes: Mapping[int, Chain],
    cache: UtilityCache,
    config: SelectionConfig,
) -> Selection:
    """Eq 19-20 with one vote per matched episode, spread by belief (departure: ``selection.rule = "belief"``).

    Each matched episode E casts one vote, shared among the behaviors stored in the events that
    follow its believed events, in proportion to the belief on the events from which the reward
    is still expected (Eq 20's expected utility Q_i > 0, Q_i = U_i - r_i of Eq 18):

        pi_E(b) = sum_i bel_E(e_i) [b_{i+1} = b] [Q_i > 0] / sum_i bel_E(e_i) [Q_i > 0]

    (the virtual event 0 is followed by e_1), and b* = argmax_b mean_E pi_E(b): what most of the
    belief agrees on. Utility gates but does not weigh, because it grows geometrically toward the
    reward (by about 1 / (1 - e^-1) per event): weighed by it, one episode -- or one mode of a belief
    split over look-alike doors -- an event nearer the reward outvotes all the rest. An episode that
    never reached its goal (every Q_i = 0) casts no vote; with no vote at all the fallback runs, as
    with an empty Gamma+(b). ``beliefs`` maps episode id -> belief over
    (virtual 0, e_1..e_n), as :meth:`~episodic_air.episodic.matching.EventMatcher.belief` gives it.
    """
    scores: dict[int, float] = {}
    support: dict[int, list[int]] = {}
    voters = 0
    for m in matches:
        if not m.matched:
            continue
        chain = episodes[m.episode_id]
        if chain.rewards is None:
            raise ValueError(f"select_by_belief: episode {m.episode_id} was recalled without its rewards")
        behaviors = chain.behaviors
        n = behaviors.shape[0]
        if n < 2:
            continue
        u = cache.get(m.episode_id, chain.rewards, behaviors)
        q = np.asarray(cache.q(m.episode_id, chain.rewards, behaviors))
        bel = beliefs[m.episode_id]
        # successor value of each believed position: the virtual event (followed by e_1, worth U_1)
        # and e_1..e_{n-1} (followed by e_{i+1}, worth Q_i); e_n has no successor
        weight = np.concatenate(([bel[0] * (u[0] > 0.0)], bel[1:n] * (q[: n - 1] > 0.0)))
        nxt = behaviors  # the behavior stored in the next event of each position
        total = float(weight.sum())
        if not total > 0.0:
            continue
        voters += 1
        for b in np.unique(nxt):
            share = float(weight[nxt == b].sum()) / total
            if share > 0.0:
                scores[int(b)] = scores.get(int(b), 0.0) + share
                support.setdefault(int(b), []).append(m.episode_id)
    if not voters:
        return Selection(config.fallback, fallback=True)
    scores = {b: v / voters for b, v in scores.items()}
    best = max(scores, key=lambda b: (scores[b], len(support[b]), -b))
    return Selection(best, scores, support)
