"""The motion model of event matching and selection (Eq 13-14), in one place.

For a recalled episode, the probability of moving from event e_j to event e_q while executing b_tau is

    p(e_q | b_tau, e_j) = f_p(d; d_bar) w(b_q, b_tau) + epsilon_m,     d = q - j > 0     (Eq 13)
    w(b_q, b_tau) = 1 if the behavior stored in e_q is b_tau, else kappa_m
    f_p(d; d_bar) = e^-d_bar d_bar^d / d!                                             (Eq 14)

Departures, each a :class:`~episodic_air.config.MatchingConfig` field: ``stay_weight`` adds a d = 0
"stay" term of weight ``stay_weight * f_p(0)``, so that the belief can wait when the robot is slower
than one event per cycle; the ``limited`` mode sums d = 1..``window`` only (the paper's band of 5,
O(n)) and adds the epsilon_m floor as ``epsilon_m * sum(belief)``.

Who uses it: :class:`~episodic_air.episodic.matching.EventMatcher` (the numba kernel, through
:meth:`MotionModel.arrays`), its references in :mod:`~episodic_air.episodic.reference_filter` (the
numpy band, :meth:`MotionModel.predict_banded`; the full O(n^2) matrix, :meth:`MotionModel.matrix`)
and :mod:`~episodic_air.episodic.selection` (Eq 18 and 20 use the same transition with epsilon_m = 0,
footnote of Eq 19: :meth:`MotionModel.weight`, :meth:`MotionModel.pmf_table`, :meth:`MotionModel.horizon`).
The compiled twin of the kappa_m weight is ``kernels._behavior_weight``; the tests hold the kernels to
this module's numpy forms.
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy.special import gammaln

from episodic_air.config import MatchingConfig

__all__ = ["MotionArrays", "MotionModel", "motion_model", "poisson_pmf"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def poisson_pmf(d: NDArray[np.int64] | NDArray[np.float64] | int, d_bar: float) -> FloatArray:
    """f_p of Eq 14: exp(-d_bar) d_bar^d / d!, evaluated in log space (valid for large d)."""
    dd = np.asarray(d, dtype=np.float64)
    out: FloatArray = np.exp(-d_bar + dd * np.log(d_bar) - gammaln(dd + 1.0))
    return out


class MotionArrays(NamedTuple):
    """What the numba kernels read of the motion model (a plain tuple of them is passed).

    ``band[d]`` = f_p(d; d_bar) for d = 0..window, zero-padded to the kernel's fixed band length;
    ``stay`` = stay_weight * f_p(0) (0: no stay term); ``kappa`` = kappa_m; ``epsilon`` = epsilon_m.
    """

    band: FloatArray
    stay: float
    kappa: float
    epsilon: float


@lru_cache(maxsize=64)
def _negligible_after(d_bar: float) -> int:
    """The last d >= 1 with Poisson(d; d_bar) >= 1e-18 of the peak (memoised: it runs every cycle)."""
    d = np.arange(1, 200)
    pmf = poisson_pmf(d, d_bar)
    keep = np.flatnonzero(pmf >= 1e-18 * pmf.max())
    return int(d[keep[-1]])


@lru_cache(maxsize=64)
def _pmf_table(d_bar: float, horizon: int) -> FloatArray:
    """Poisson(d; d_bar) for d = 0..horizon, read-only (memoised)."""
    pmf = poisson_pmf(np.arange(horizon + 1), d_bar)
    pmf.flags.writeable = False
    return pmf


class MotionModel:
    """Eq 13-14 for one :class:`~episodic_air.config.MatchingConfig` (immutable)."""

    def __init__(self, config: MatchingConfig) -> None:
        self.config = config
        self.d_bar = float(config.d_bar)
        self.window = int(config.window)
        self.kappa_m = float(config.kappa_m)
        self.epsilon_m = float(config.epsilon_m)
        self.stay_weight = float(config.stay_weight)
        band = poisson_pmf(np.arange(self.window + 1), self.d_bar)
        band.flags.writeable = False
        self.band: FloatArray = band
        """f_p(d; d_bar) for d = 0..window; d = 0 is the (departure) stay term's base."""
        self.stay = self.stay_weight * float(band[0])
        """The d = 0 weight, stay_weight * f_p(0) (0 = the paper: no transition stays)."""

    def pmf(self, d: NDArray[np.int64] | NDArray[np.float64] | int) -> FloatArray:
        """f_p(d; d_bar) of Eq 14."""
        return poisson_pmf(d, self.d_bar)

    def weight(self, stored: NDArray[np.integer], executed: int) -> FloatArray:
        """The kappa_m factor of Eq 13: 1 where the stored behavior is ``executed``, else kappa_m."""
        out: FloatArray = np.where(stored == executed, 1.0, self.kappa_m)
        return out

    def predict_banded(
        self, belief: FloatArray, behaviors: NDArray[np.int32], executed: int, starts: IntArray,
        episode_of: IntArray, is_event: NDArray[np.bool_],
    ) -> FloatArray:
        """sum_j p(e_q | b_tau, e_j) bel(e_j) with d = 1..window (Eq 13, limited) over a flat layout.

        ``belief`` and ``behaviors`` hold every episode at once, each block of ``starts`` being
        ``window`` zero pads, the virtual event 0 and the events; ``episode_of`` maps a position to its
        block and ``is_event`` marks the events (no transition ends on a pad or on the virtual event).
        """
        b = belief
        pred = np.zeros_like(b)
        for d in range(1, self.window + 1):
            pred[d:] += self.band[d] * b[:-d]
        if self.stay_weight > 0.0:
            # Departure: a d = 0 "stay" term, so the belief can wait while events repeat.
            pred += self.stay * b
        pred *= self.weight(behaviors, executed)
        if self.epsilon_m > 0.0:
            mass = np.add.reduceat(b, starts) if b.size else b
            pred += self.epsilon_m * mass[episode_of]
        pred *= is_event
        return pred

    def matrix(self, behaviors: NDArray[np.int32], executed: int) -> FloatArray:
        """The (n+1) x (n+1) matrix of Eq 13-14 over (virtual event 0, e_1..e_n), built in full (O(n^2)).

        Row j, column q: p(e_q | b_tau, e_j); the virtual event is a source only (column 0 is 0).
        """
        n = behaviors.shape[0]
        idx = np.arange(n + 1)
        d = idx[None, :] - idx[:, None]  # d = q - j, rows j (incl. virtual 0), columns q
        pois = self.pmf(np.maximum(d, 0))
        weight = np.ones(n + 1)
        weight[1:] = self.weight(behaviors, executed)
        forward = np.where(d > 0, pois, 0.0)
        if self.stay_weight > 0.0:
            forward = forward + np.where(d == 0, self.stay_weight * pois, 0.0)
        t: FloatArray = forward * weight[None, :] + self.epsilon_m
        t[:, 0] = 0.0
        return t

    def arrays(self, band_length: int) -> MotionArrays:
        """The kernels' view: the band zero-padded to ``band_length`` + 1 entries (>= window + 1)."""
        if band_length < self.window:
            raise ValueError(f"MotionModel.arrays: band_length: expected >= window={self.window}, got {band_length}")
        band = np.zeros(band_length + 1)
        band[: self.window + 1] = self.band
        return MotionArrays(band, self.stay, self.kappa_m, self.epsilon_m)

    def horizon(self, window: int = 0, cap: int = 1 << 30) -> int:
        """Forward events a sum over successors needs (Eq 18): ``window``, or where f_p is negligible.

        "All successors" (``window = 0``) stops where f_p(d; d_bar) drops below 1e-18 of its peak --
        terms that cannot change a float64 sum.
        """
        if window > 0:
            return min(window, cap)
        return min(_negligible_after(self.d_bar), cap)

    def pmf_table(self, horizon: int) -> FloatArray:
        """f_p(d; d_bar) for d = 0..horizon, read-only (memoised)."""
        return _pmf_table(self.d_bar, horizon)


@lru_cache(maxsize=64)
def motion_model(config: MatchingConfig) -> MotionModel:
    """The (memoised) motion model of a matching configuration."""
    return MotionModel(config)
