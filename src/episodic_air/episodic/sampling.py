"""Event sampling (Eq 6-8): a streaming TD(lambda) predictor per sensor and the RMS-peak rule.

Each reading is predicted from the previous one, ``z'_t = w_t z_{t-1}`` (Eq 6); the weight follows
TD(lambda) (Eq 7) with the eligibility trace ``e_t = lambda e_{t-1} + z_{t-1}`` (the gradient of
Eq 6 is ``z_{t-1}``, footnote of Eq 7), so ``w_{t+1} = w_t + alpha (z_t - z'_t) e_t``. Readings are
divided by their full scale so that TD(lambda) runs on [0, 1].

Eq 8 samples an event at t when the RMS prediction error at t is a peak: ``>=`` the one before and
``>`` the one after. The error after t is known only when o_{t+1} arrives, so :meth:`update` at
tick t reports a peak at t - 1 and returns the observation *of t - 1*; the caller stores
``(o_{t-1}, b_{t-1}, r_{t-1})``.

The peak test is one extension point: an :class:`EventTest` handed to the sampler replaces Eq 8's
(the experimental ``robust_peak``, :mod:`episodic_air.experimental`). The two departures that count
ticks, not errors -- a refractory gap after each event and a heartbeat event after a stretch without
one -- are the :class:`EventClock`, applied to any test. With the gap equal to the heartbeat (the
default: 5 ticks) the clock alone decides: an event every n ticks, Eq 6-8 labelling its reason.

Choices where the paper is silent: the weights start at 1 (predict "no change"), the trace at 0,
and the first tick has zero error (nothing to predict from).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from episodic_air.config import SamplingConfig

__all__ = ["EventClock", "EventSampler", "EventTest", "SampledObservation", "eq8_peak"]

FloatArray = NDArray[np.float64]


def eq8_peak(tick: int, f_before: float, f_peak: float, f_after: float) -> bool:
    """Eq 8 for tick t - 1, known at tick t: f(t-1) >= f(t-2) and f(t-1) > f(t) (from t = 2 on)."""
    return tick >= 2 and f_peak >= f_before and f_peak > f_after


class EventTest(Protocol):
    """A test on the RMS error that says whether tick t - 1 is an event (Eq 8 by default)."""

    def reset(self) -> None:
        """Forget the stream (a new run)."""

    def __call__(self, tick: int, f_before: float, f_peak: float, f_after: float) -> bool:
        """At tick t: f(t-2), f(t-1), f(t); True if t - 1 is an event."""


@dataclass(frozen=True)
class SampledObservation:
    """An event sampled by Eq 8: the tick it belongs to and its raw observation."""

    tick: int
    observation: FloatArray
    rms: float
    reason: str  # "peak" (Eq 8), "heartbeat", "forced" or "expected" (departures)


class EventClock:
    """The tick-counting rules of event sampling (departures): no event within ``min_gap_ticks`` of the
    last one (a refractory gap), and a heartbeat event once ``heartbeat_ticks`` have passed without one
    (no stretch of route goes unsampled); 0 turns either off."""

    def __init__(self, min_gap_ticks: int, heartbeat_ticks: int) -> None:
        self.min_gap_ticks = min_gap_ticks
        self.heartbeat_ticks = heartbeat_ticks
        self.last_event_tick = -1

    @property
    def is_clock(self) -> bool:
        """Do the two rules alone place every event (the gap equals the heartbeat): one every n ticks?"""
        return self.heartbeat_ticks > 0 and self.min_gap_ticks == self.heartbeat_ticks

    def reset(self) -> None:
        """A new run: no event yet."""
        self.last_event_tick = -1

    def gate(self, tick: int, peak: bool) -> tuple[bool, str]:
        """Is ``tick`` an event, given the peak test's verdict on it; and why ("peak" or "heartbeat")."""
        since = tick - self.last_event_tick
        if peak and self.last_event_tick >= 0 and since < self.min_gap_ticks:
            peak = False  # the refractory gap
        if not peak and self.heartbeat_ticks and since >= self.heartbeat_ticks:
            return True, "heartbeat"
        return peak, "peak"


class EventSampler:
    """Streaming TD(lambda) over m sensors; :meth:`update` once per control tick (Eq 6-8).

    ``test`` replaces the peak test of Eq 8 (:class:`EventTest`; None: Eq 8 itself); ``clock`` is the
    gap and heartbeat of ``config`` (:class:`EventClock`); ``open_event`` samples a run's first reading
    (``experimental.open_event``); :meth:`expect` makes an event due at a tick (``experimental.expect_events``);
    ``twins`` (``experimental.twin_sensors``) pairs sensors whose nearer reading both carry.
    """

    def __init__(self, config: SamplingConfig, m: int, test: EventTest | None = None, *,
                 open_event: bool = False, twins: tuple[int, ...] = ()) -> None:
        self.config = config
        self.test = test
        self.open_event = open_event
        self.m = m
        if len(twins) % 2 or any(not 0 <= i < m for i in twins):
            raise ValueError(f"experimental.twin_sensors: expected pairs of indices below m={m}, got {list(twins)}")
        self._twin: NDArray[np.int64] | None = None  # each sensor's twin (itself when it has none)
        if twins:
            self._twin = np.arange(m)
            self._twin[list(twins[0::2])], self._twin[list(twins[1::2])] = twins[1::2], twins[0::2]
        scale = np.asarray(config.full_scale, dtype=np.float64)
        if scale.size not in (1, m):
            raise ValueError(f"sampling.sensor_max: expected 1 or m={m} values, got {scale.size}")
        self._inv_scale = 1.0 / np.broadcast_to(scale, (m,))
        sensors = np.asarray(config.sensors, dtype=np.int64)
        if sensors.size and (sensors.max() >= m):
            raise ValueError(f"sampling.sensors: index {int(sensors.max())} out of range for m={m}")
        self._sensors = sensors if sensors.size else np.arange(m)
        self.clock = EventClock(config.min_gap_ticks, config.heartbeat_ticks)
        self.reset()

    def reset(self) -> None:
        """Forget the stream (a new run): weights back to 1, trace and errors to 0."""
        self.w: FloatArray = np.ones(self.m)
        self.trace: FloatArray = np.zeros(self.m)
        self._prev_z: FloatArray | None = None
        self._prev_raw: FloatArray | None = None
        self._rms_prev2 = 0.0  # f_rms at t-2
        self._rms_prev = 0.0  # f_rms at t-1
        self._window: deque[FloatArray] = deque(maxlen=self.config.median_window)
        self.tick = -1
        self.clock.reset()
        self.last_rms = 0.0
        self._expected: int | None = None
        if self.test is not None:
            self.test.reset()

    def _filtered(self, z: FloatArray) -> FloatArray:
        if self.config.median_window == 1:
            return z
        # Departure: a running median rejects single-tick sonar spikes and dropouts.
        self._window.append(z)
        if len(self._window) == 3:  # the default window: the middle value, exactly what np.median gives
            a, b, c = self._window
            out: FloatArray = np.maximum(np.minimum(a, b), np.minimum(np.maximum(a, b), c))
            return out
        return np.asarray(np.median(np.stack(self._window), axis=0))

    def expect(self, tick: int | None) -> None:
        """Sample an event at ``tick`` (a tick of this run) if none comes before it (None: no expectation);
        the next event, whatever its reason, clears it (``experimental.expect_events``)."""
        self._expected = tick

    def predict(self) -> FloatArray:
        """z'_t = w_t z_{t-1} (Eq 6), in scaled units; zeros before the first reading."""
        if self._prev_z is None:
            return np.zeros(self.m)
        out: FloatArray = self.w * self._prev_z
        return out

    def update(self, observation: FloatArray, *, force: bool = False) -> SampledObservation | None:
        """Feed o_t; return the observation of t-1 if Eq 8 finds a peak there (or one is forced).

        ``force=True`` samples o_{t-1} regardless (e.g. an operator's behavior switch).
        """
        self.tick += 1
        z = self._filtered(observation * self._inv_scale)
        if self._twin is not None:
            z = np.minimum(z, z[self._twin])  # experimental.twin_sensors: the nearer of each pair
        if self._prev_z is None:
            rms = 0.0
        else:
            delta = z - self.w * self._prev_z  # z_t - z'_t (Eq 6)
            sel = delta[self._sensors]
            rms = math.sqrt(float(np.add.reduce(sel * sel)) / sel.size)  # f_rms of Eq 8 (np.mean's sum)
            self.trace = self.config.lam * self.trace + self._prev_z  # eligibility, gradient z_{t-1}
            self.w = self.w + self.config.alpha * delta * self.trace  # Eq 7
        if self.test is None:
            peak = eq8_peak(self.tick, self._rms_prev2, self._rms_prev, rms)
        else:
            peak = self.test(self.tick, self._rms_prev2, self._rms_prev, rms)
        peak, reason = self.clock.gate(self.tick - 1, peak)  # departures: the gap and the heartbeat
        if self.open_event and self.clock.last_event_tick < 0:
            force = True  # experimental.open_event: the run's first reading opens its episode
        if force and self._prev_raw is not None:
            peak, reason = True, "forced"
        elif not peak and self._expected is not None and self.tick - 1 >= self._expected:
            peak, reason = True, "expected"  # experimental.expect_events: where the matched episodes had their next
        result = None
        if peak and self._prev_raw is not None:
            result = SampledObservation(self.tick - 1, self._prev_raw, self._rms_prev, reason)
            self.clock.last_event_tick = self.tick - 1
            self._expected = None
        self._rms_prev2, self._rms_prev = self._rms_prev, rms
        self.last_rms = rms
        self._prev_z = z
        self._prev_raw = np.array(observation, dtype=np.float64)
        return result
