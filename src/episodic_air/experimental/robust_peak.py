"""The ``robust_peak`` event test: an Eq 8 peak that stands out of the error's own noise.

Eq 8 samples an event at every local maximum of the RMS prediction error f. On a noisy sonar the
error is a noise floor with a local maximum every few ticks, so Eq 8 fires everywhere. The salient
places -- a door opening, the junction -- make the side sonars jump by metres, so their error is
many times the noise floor. This test scores each error against a running robust estimate of the
error's level and spread,

    s_t = (f_t - median(F_t)) / max(1.4826 MAD(F_t), floor),

``F_t`` the last ``spread_window`` errors before t (1.4826 MAD estimates a Gaussian standard
deviation; median and MAD ignore the spikes themselves as long as they are fewer than half of the
window), and keeps an Eq 8 peak only if ``s_t > threshold``.

Chosen by ``experimental.event_test = "robust_peak"`` (the ``salient`` preset); its measured verdict
is in ``docs/experimental.md``.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from episodic_air.config import ExperimentalConfig
from episodic_air.episodic.sampling import eq8_peak

__all__ = ["MAD_TO_SIGMA", "MIN_HISTORY", "RobustPeak", "RobustScore"]

MAD_TO_SIGMA = 1.4826
"""1 / Phi^-1(3/4): the MAD of a Gaussian times this is its standard deviation."""
MIN_HISTORY = 10
"""Errors needed in the window before any score is given (before: score 0, no event)."""


class RobustScore:
    """Running median/MAD of the last ``window`` values; :meth:`score` a value against them, then keep it."""

    def __init__(self, window: int, floor: float) -> None:
        self.window = window
        self.floor = floor
        self._history: deque[float] = deque(maxlen=window)

    def reset(self) -> None:
        """Forget the history (a new run)."""
        self._history.clear()

    def score(self, value: float) -> float:
        """``(value - median) / max(1.4826 MAD, floor)`` over the values pushed before; then push ``value``."""
        s = 0.0
        if len(self._history) >= MIN_HISTORY:
            h = np.fromiter(self._history, dtype=np.float64, count=len(self._history))
            med = float(np.median(h))
            spread = max(MAD_TO_SIGMA * float(np.median(np.abs(h - med))), self.floor)
            s = (value - med) / spread
        self._history.append(value)
        return s


class RobustPeak:
    """The event test of :class:`~episodic_air.episodic.sampling.EventSampler` that keeps the Eq 8
    peaks whose robust score exceeds ``threshold`` (module docstring)."""

    def __init__(self, config: ExperimentalConfig) -> None:
        self.threshold = config.threshold
        self._score = RobustScore(config.spread_window, config.spread_floor)
        self.last_score = 0.0
        """The robust score of f at t - 1 after the last call."""

    def reset(self) -> None:
        """A new run: no error history."""
        self._score.reset()
        self.last_score = 0.0

    def __call__(self, tick: int, f_before: float, f_peak: float, f_after: float) -> bool:
        """Is tick - 1 an event? f(t-2), f(t-1), f(t) are ``f_before``, ``f_peak``, ``f_after``."""
        if tick < 1:
            return False  # no f(t-1) yet
        self.last_score = self._score.score(f_peak)
        return eq8_peak(tick, f_before, f_peak, f_after) and self.last_score > self.threshold
