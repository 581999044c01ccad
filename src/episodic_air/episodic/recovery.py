"""Recovery: spreading the beliefs of Eq 11 over every event when the robot's place is unknown.

With epsilon_m = 0 (the default's Eq 13) a belief only moves forward by a few events per cycle, so
two situations never resolve by filtering alone:

* **an unknown start** -- the paper's belief starts on each episode's first event. A robot put down
  elsewhere on the route (or left wherever a failed leg ended) is believed in the start room.
  :meth:`Recovery.before_update` spreads the first belief of a run uniformly over e_1..e_n (the
  next update then weighs every event by the sensor model of Eq 12) when the caller said the start
  is unknown (:meth:`Recovery.forget_start`) or when the first reading fits the recalled episodes'
  first events much worse than their best event anywhere:

      misfit_E = max_{q <= n - k} log p(o | e_q) - max_{q <= k} log p(o | e_q)     (Eq 12, nats)

  in more than half of the recalled episodes (``recovery.start_misfit_nats``, k = ``start_events``).
  The episode's last k events are left out of the comparison: they are its arrival, standing in
  the goal room facing into it, which is just what a robot that arrived at the last errand sees at
  the start of the next one (in look-alike rooms, often better than the demonstrations' own starts).
  A run whose caller knows where it starts (:meth:`Recovery.know_start`: the last leg arrived, so
  the robot stands in the room this leg's demonstrations set out from) skips the test: entering
  any room looks like standing in one, so the test can spread a start that was known (and a belief
  spread at a look-alike door drives into the wrong room);
* **a lost belief** -- once every recalled belief sits on its episode's last events, no next
  behavior is backed (Eq 19) and the fallback runs until the time limit. :meth:`Recovery.lost`
  says when to spread every belief again and match the same event once more: on
  ``recovery.lost_events`` events in a row every tracked belief has half its mass or more on its
  episode's last two events, or no episode is matched at all (Eq 16 novel everywhere);
* **a wrong place held** -- a belief that sits on a wrong place of its episode (the robot was moved,
  or the filter locked onto a look-alike) is not at the episode's end, and with epsilon_m = 0 no
  reading can pull it elsewhere. Each event's reading is scored against the belief's prediction:

      misfit_E = max_q log p(o | e_q) - log sum_q pred_E(e_q) p(o | e_q)          (Eq 11-14, nats)

  where pred_E is the prediction step of Eq 11 (the motion model of Eq 13-14 applied to the last
  belief, normalised): a log-likelihood ratio of "the robot is at the best event anywhere in E"
  against "it is where the belief predicts" (>= 0). The median over the recalled episodes drives
  Page's CUSUM, ``S <- max(0, S + misfit - drift)``; at ``S > alarm`` every belief is spread
  (:meth:`Recovery.before_update`, ``recovery.relocalise_on_misfit``), in part if
  ``recovery.misfit_spread_weight`` < 1 (a mixture of the held belief and the uniform one, so that the
  next readings choose between the believed place and every other event). A run on its route shows
  misfits below the drift most of the time, so S stays near 0; a kidnapped robot's readings fit
  somewhere else event after event, and S climbs.

Nothing here changes the filter between those moments.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from episodic_air.config import LikelihoodConfig, RecoveryConfig
from episodic_air.episodic.likelihood import SensorModel
from episodic_air.episodic.matching import Chain, EventMatcher, Match
from episodic_air.episodic.motion import MotionModel

__all__ = ["END_EVENTS", "Recovery", "belief_misfit", "spread_beliefs", "start_misfit"]

FloatArray = NDArray[np.float64]
StartKnowledge = Literal["test", "unknown", "known"]
"""What a run's first matching cycle knows of its start: ``test`` it by the misfit test, ``unknown``
(spread the belief: the last leg did not arrive), ``known`` (do not spread: it did)."""

END_EVENTS = 2
"""A belief with half its mass on its episode's last this-many events is at the episode's end."""


def spread_beliefs(matcher: EventMatcher, weight: float = 1.0, episodes: Sequence[int] | None = None) -> None:
    """Spread each belief over its whole episode: ``bel <- (1 - weight) bel + weight U(e_1..e_n)``.

    Global re-localisation (``weight = 1``: where the robot was is forgotten; the next update weighs
    every event by the sensor model alone, through the motion model of a uniform belief).
    ``episodes`` are the matcher's tracked indices (default: all). Each belief stays normalised and >= 0.
    """
    if not 0.0 <= weight <= 1.0:
        raise ValueError(f"spread_beliefs: weight: expected a number in [0, 1], got {weight!r}")
    for i in range(len(matcher.chains)) if episodes is None else episodes:
        mixed = (1.0 - weight) * matcher.belief(i)
        mixed[1:] += weight / (mixed.shape[0] - 1)
        matcher.set_belief(i, mixed)


def start_misfit(log_likelihood: FloatArray, start_events: int) -> float:
    """max over the events but the last ``start_events`` (all of them in an episode too short to
    have a middle) minus max over the first ``start_events`` (nats, >= 0)."""
    n = log_likelihood.shape[0]
    body = log_likelihood[: n - start_events] if n > 2 * start_events else log_likelihood
    return max(0.0, float(body.max() - log_likelihood[:start_events].max()))


def belief_misfit(log_likelihood: FloatArray, belief: FloatArray, motion: MotionModel, behaviors: NDArray[np.int32],
                  executed: int) -> float:
    """``max_q log p(o | e_q) - log sum_q pred(e_q) p(o | e_q)`` (nats, >= 0; see the module doc).

    ``log_likelihood`` (n,) is Eq 12 for each event, ``belief`` (n + 1,) the last belief over (virtual
    event 0, e_1..e_n), ``behaviors`` (n,) the events' behaviors and ``executed`` b_tau. pred is the
    motion model of Eq 13-14 applied to the belief (:meth:`MotionModel.predict_banded`, the filter's own
    limited prediction, on this one episode laid out as the filter lays it: ``window`` zero pads, the
    virtual event, the events), normalised over e_1..e_n. 0 when nothing is predicted anywhere.
    """
    pads = motion.window
    padded = np.concatenate((np.zeros(pads), np.asarray(belief, dtype=np.float64)))
    stored = np.concatenate((np.full(pads + 1, -1, dtype=np.int32), np.asarray(behaviors, dtype=np.int32)))
    positions = np.arange(padded.shape[0])
    events = motion.predict_banded(padded, stored, executed, np.zeros(1, dtype=np.int64), np.zeros_like(positions),
                                   positions > pads)[pads + 1:]
    total = float(events.sum())
    if not total > 0.0:
        return 0.0
    ll = np.asarray(log_likelihood, dtype=np.float64)
    held = events > 0.0
    predicted = float(np.logaddexp.reduce(ll[held] + np.log(events[held] / total)))  # in log space
    return max(0.0, float(ll.max()) - predicted)


class Recovery:
    """The ``recovery`` rules around one :class:`~episodic_air.episodic.matching.EventMatcher` (see the module doc).

    Its owner, :class:`~episodic_air.episodic.subsystem.EpisodicSubsystem`, is its only caller:
    :meth:`~episodic_air.episodic.subsystem.EpisodicSubsystem.arrive` and
    :meth:`~episodic_air.episodic.subsystem.EpisodicSubsystem.give_up` say what the next run knows of its start.
    """

    def __init__(self, config: RecoveryConfig, likelihood: LikelihoodConfig, sigma: FloatArray) -> None:
        self.config = config
        self.likelihood = likelihood
        self.sigma = sigma
        self.spreads = 0  # global re-localisations since construction (all runs)
        self._models: dict[int, SensorModel] = {}
        self._first = True
        self._next_start: StartKnowledge = "test"  # what the next run's first cycle knows of its start
        self._streak = 0
        self._since = config.lost_events
        self._cusum = 0.0  # Page's CUSUM of the misfits since the last spread (nats)

    def reset(self) -> None:
        """A new episode: its first matching cycle is a start again (a forgotten start stays forgotten)."""
        self._first = True
        self._streak = 0
        self._since = self.config.lost_events
        self._cusum = 0.0

    def forget_start(self) -> None:
        """The next run's start is unknown (e.g. the last leg did not arrive): its first belief is spread."""
        self._next_start = "unknown"

    def know_start(self) -> None:
        """The next run starts where its episodes did (e.g. the last leg arrived in the room the next
        leg's demonstrations set out from): its first belief is not spread by the misfit test."""
        self._next_start = "known"

    def _model(self, chain: Chain) -> SensorModel:
        model = self._models.get(chain.episode_id)
        if model is None:
            lk = self.likelihood
            model = SensorModel(chain.observations, self.sigma, lk.aggregation, lk.temperature, lk.outlier)
            self._models[chain.episode_id] = model
        return model

    def before_update(self, matcher: EventMatcher, chains: Mapping[int, Chain], observation: FloatArray,
                      executed: int) -> bool:
        """Before a matching cycle: at a run's first, spread every belief if the start is unknown; at
        the others, if the misfits' CUSUM alarms (see the module doc). True if the beliefs were spread."""
        if not self._first:
            return self._misfit_alarm(matcher, chains, observation, executed)
        self._first = False
        start, self._next_start = self._next_start, "test"
        ids = matcher.episode_ids
        if not self.config.spread_unknown_start or not ids:
            return False
        unknown = start == "unknown"
        if start == "test":
            k = self.config.start_events
            misfits = [start_misfit(self._model(chains[eid]).log_likelihood(observation), k) for eid in ids]
            unknown = sum(g > self.config.start_misfit_nats for g in misfits) * 2 > len(misfits)
        if unknown:
            self._spread(matcher)
        return unknown

    def _spread(self, matcher: EventMatcher, weight: float = 1.0) -> None:
        spread_beliefs(matcher, weight)
        self.spreads += 1
        self._streak, self._since, self._cusum = 0, 0, 0.0

    def _misfit_alarm(self, matcher: EventMatcher, chains: Mapping[int, Chain], observation: FloatArray,
                      executed: int) -> bool:
        """Page's CUSUM of the median misfit over the tracked episodes; at the alarm, spread (True)."""
        cfg = self.config
        ids = matcher.episode_ids
        if not cfg.relocalise_on_misfit or not ids:
            return False
        misfits = [belief_misfit(self._model(chains[eid]).log_likelihood(observation), matcher.belief(i),
                                 matcher.motion, chains[eid].behaviors, executed) for i, eid in enumerate(ids)]
        self._cusum = max(0.0, self._cusum + float(np.median(misfits)) - cfg.misfit_drift_nats)
        if self._cusum <= cfg.misfit_alarm_nats:
            return False
        self._spread(matcher, cfg.misfit_spread_weight)
        return True

    def lost(self, matcher: EventMatcher, matches: Sequence[Match]) -> bool:
        """After an update: True when the beliefs should be spread and the event matched again (and
        they are then spread here); see the module doc."""
        if not self.config.relocalise_when_lost or not matches:
            return False
        self._since += 1
        at_end = not any(m.matched for m in matches) or all(
            float(matcher.belief(i)[-END_EVENTS:].sum()) >= 0.5 for i in range(len(matches)))
        self._streak = self._streak + 1 if at_end else 0
        if self._streak < self.config.lost_events or self._since < self.config.lost_events:
            return False
        self._spread(matcher)
        return True
