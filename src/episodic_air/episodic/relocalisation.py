"""Global re-localisation: when the beliefs of Eq 11 are spread over whole episodes again.

With ``matching.epsilon_m = 0`` (our default, Eq 13) the belief over an episode moves forward by at
most ``window`` events per cycle, so a robot put down in the middle of a route it was taught -- or
carried there -- is never found: the belief counts doors from the episode's start. The paper's
floor (``epsilon_m = 1e-3`` on every transition) can jump, but it jumps between look-alike doors
all the time. :class:`Relocaliser` spreads the belief (:meth:`EventMatcher.relocalise
<episodic_air.episodic.matching.EventMatcher.relocalise>`) only at the moments
``matching.relocalise`` names, and leaves the filter of Eq 11-17 unchanged otherwise:

* ``none`` -- never (the paper);
* ``uniform_start`` -- the initial belief is uniform over e_1..e_n instead of the virtual event 0
  (a multi-hypothesis start: the first update is the sensor model of Eq 12 over every event);
* ``uniform_when_novel`` -- when no recalled episode passes the novelty test of Eq 15-16 (M^_rel of
  Eq 17 is empty), the beliefs are reset to uniform and the same event is matched again; at most
  once per ``relocalise_patience`` events, so that a reset is followed by filtering, not by resets;
* ``uniform_when_surprised`` -- the same reset, triggered by the sensor model instead of the
  entropy (DESIGN.md: the entropy test never rejects a match). Per episode the *surprise* is

      g_E = max_q log p(o | e_q) - log sum_q bel(e_q) p(o | e_q)        (Eq 12, in nats)

  -- how much better the episode's best event anywhere explains the reading than the belief does.
  A look-alike door explains a door as well as the true one (g ~ 0), so look-alikes never trigger
  it; a belief in Room 8 while the robot sees the hallway does (g >> 1). The reset fires when
  ``min_E g_E > relocalise_nats`` on ``relocalise_patience`` events in a row;
* ``uniform_start_and_when_surprised`` -- both: a uniform start, and the surprise reset after it;
* ``uniform_start_and_local_first_when_surprised`` -- a uniform start; a surprise first spreads each
  belief over +-:data:`LOCAL_SPREAD_EVENTS` events around itself (a belief that lags or leads the
  robot, e.g. at another speed, is found without losing its count of doors: a door is ~24 events
  away), and only a surprise within ``3 * relocalise_patience`` events of that spreads it globally.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.special import logsumexp

from episodic_air.config import MatchingConfig
from episodic_air.episodic.likelihood import SensorModel
from episodic_air.episodic.matching import EventMatcher, Match

__all__ = ["LOCAL_SPREAD_EVENTS", "Relocaliser", "local_spread", "surprise"]

LOCAL_SPREAD_EVENTS = 10
"""Half-width (events) of the local spread: less than half the ~24 events between two doors."""

FloatArray = NDArray[np.float64]


def surprise(belief: FloatArray, log_likelihood: FloatArray) -> float:
    """g = max_q ll_q - log sum_q bel_q exp(ll_q) >= 0 (nats): the belief's shortfall on one reading."""
    keep = belief > 0.0
    if not keep.any():
        return float("inf")
    evidence = float(logsumexp(log_likelihood[keep], b=belief[keep]))
    return max(float(log_likelihood.max()) - evidence, 0.0)


def local_spread(belief: FloatArray, radius: int) -> FloatArray:
    """The belief over (virtual 0, e_1..e_n) box-filtered over +-radius events, normalised (mass stays near)."""
    events = belief[1:] + 0.0
    events[0] += belief[0]  # mass still on the virtual event starts at e_1
    spread = np.convolve(events, np.ones(2 * radius + 1), mode="same")
    out = np.concatenate(([0.0], spread))
    return out / out.sum()


class Relocaliser:
    """The ``matching.relocalise`` policy around one :class:`EventMatcher` update."""

    def __init__(self, config: MatchingConfig, sigma: FloatArray) -> None:
        self.config = config
        self.sigma = sigma
        self.resets = 0  # global re-localisations since construction (all runs)
        self.last_surprise = 0.0  # min over the recalled episodes of g_E at the last event
        self._models: dict[int, SensorModel] = {}
        self._streak = 0  # events in a row the trigger held
        self._since_reset = config.relocalise_patience  # events since the last reset
        self._last_local = False  # the last reset was a local spread

    def reset(self) -> None:
        """A new run: no streak, no reset yet (the cached sensor models stay valid)."""
        self.last_surprise = 0.0
        self._streak = 0
        self._since_reset = self.config.relocalise_patience
        self._last_local = False

    def match(
        self,
        matcher: EventMatcher,
        observation: FloatArray,
        executed: int,
        episodes: Mapping[int, Sequence[NDArray[Any]]],
        elapsed: float | None = None,
        episode_tick: float | None = None,
    ) -> list[Match]:
        """``matcher.update`` (Eq 11-17) with the re-localisation rule of ``matching.relocalise``.

        ``elapsed`` and ``episode_tick`` are passed on to the update (the duration and elapsed-time
        factors); a re-match after a reset has
        none (where the robot was, and so since when, is forgotten). ``episodes`` maps each tracked
        episode id to a sequence whose first item is its (n, m) stored readings (the subsystem's
        (observations, rewards, behaviors) views; the surprise rule's sensor model over all events).
        """
        mode = self.config.relocalise
        ids = matcher.episode_ids
        if mode.startswith("uniform_start"):
            fresh = [i for i in range(len(ids)) if matcher.belief(i)[0] > 0.0]  # still on virtual event 0
            if fresh:
                matcher.relocalise(1.0, fresh)
        matches = matcher.update(observation, executed, elapsed, episode_tick)
        if mode in ("none", "uniform_start") or not ids:
            return matches
        self._since_reset += 1
        if mode == "uniform_when_novel":
            triggered = not any(m.matched for m in matches)  # M^_rel of Eq 17 is empty
        else:
            triggered = self._surprised(matcher, observation, ids, episodes)
        self._streak = self._streak + 1 if triggered else 0
        patience = self.config.relocalise_patience
        if self._streak >= patience and self._since_reset >= patience:
            local = mode == "uniform_start_and_local_first_when_surprised" and not (
                self._last_local and self._since_reset <= 3 * patience
            )
            if local:
                for i in range(len(ids)):
                    matcher.set_belief(i, local_spread(matcher.belief(i), LOCAL_SPREAD_EVENTS))
            else:
                matcher.relocalise(1.0)
                self.resets += 1
            matches = matcher.update(observation, executed)  # the same event, matched again (no elapsed)
            self._last_local = local
            self._streak = 0
            self._since_reset = 0
        return matches

    def _surprised(
        self, matcher: EventMatcher, observation: FloatArray, ids: Sequence[int],
        episodes: Mapping[int, Sequence[NDArray[Any]]],
    ) -> bool:
        if set(self._models) != set(ids):
            cfg = self.config
            self._models = {
                eid: self._models[eid] if eid in self._models
                else SensorModel(episodes[eid][0], self.sigma, cfg.aggregation, cfg.temperature, cfg.outlier)
                for eid in ids
            }
        gaps = [
            surprise(matcher.belief(i)[1:], self._models[eid].log_likelihood(observation)) for i, eid in enumerate(ids)
        ]
        self.last_surprise = min(gaps)
        return self.last_surprise > self.config.relocalise_nats
