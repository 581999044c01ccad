"""The motion model of event matching and selection (Eq 13-14), in one place.

For a recalled episode, the probability of moving from event e_j to event e_q while executing b_tau is

    p(e_q | b_tau, e_j) = f_p(d; d_bar) w(b_q, b_tau) + epsilon_m,     d = q - j > 0     (Eq 13)
    w(b_q, b_tau) = 1 if the behavior stored in e_q is b_tau, else kappa_m
    f_p(d; d_bar) = e^-d_bar d_bar^d / d!                                             (Eq 14)

Departures, each a :class:`~episodic_air.config.MatchingConfig` field: ``stay_weight`` adds a d = 0
"stay" term of weight ``stay_weight * f_p(0)``, so that the belief can wait when the robot is slower
than one event per cycle; the ``limited`` mode sums d = 1..``window`` only (the paper's band of 5,
O(n)) and adds the epsilon_m floor as ``epsilon_m * sum(belief)``.

The duration factor (departure, ``duration_sigma > 0``; issue 16). Eq 13 counts events and knows
nothing of time: with events only at salient places, one spurious or missed event moves the belief
a door. When the stored events carry their ticks t (since their episode began) and the live cycle
knows the ticks Delta since the previous one, every transition j -> q (d = q - j >= 0, the stay
included) is also weighed by how well the stored duration D = t_q - t_j explains Delta:

    tau(D, Delta) = rho + (1 - rho) exp(-(ln(Delta + c) - ln(D + c))^2 / (2 s^2))

(s = duration_sigma, c = duration_offset, rho = duration_floor): a log-normal likelihood of the live
duration (its 1/(Delta + c) factor is common to every q and cancels), mixed with a uniform outlier
term of weight rho -- a detector that misses a door stretches Delta past every stored gap within
the band, and without the floor the belief would leave the true event for any event whose gap
happens to fit. The ratio form tolerates a robot uniformly faster or slower than the demonstrations by
about e^s; the offset c makes the stay (D = 0) likely right after an event and unlikely after a
long silence. The virtual event 0 is at tick 0 (the episode's start). An event of unknown tick
(an episode stored before ticks were kept) gets tau = 1: Eq 13 alone.

The stay (d = 0) is scored by ``duration_stay``. ``survival`` (default): as a hidden semi-Markov
model scores a stay, by the probability that the stored gap G_q = t_{q+1} - t_q to the next event
has not yet run out,

    tau_stay(G_q, Delta) = rho + (1 - rho) (1 - Phi((ln(Delta + c) - ln(G_q + c)) / s))

(Phi the standard normal CDF; the last event of an episode, whose gap is unbounded, gets 1), so
that a spurious event half-way along a long stored gap keeps the belief where it is, and a robot
whose events come on a clock (the heartbeat) waits with odds of about 1 : 2 against advancing one
event instead of 1 : 7. ``lognormal``: the stay is the move of duration D = 0, tau(0, Delta), the
previous round's form (the ``*-lognormal`` rows of docs/events); it makes a held-up robot's belief
run ahead one stored event per heartbeat.

Who uses it: :class:`~episodic_air.episodic.matching.EventMatcher` (the numpy reference of the band,
:meth:`MotionModel.predict_banded`; the full O(n^2) matrix, :meth:`MotionModel.matrix`; the numba
kernel, through :meth:`MotionModel.arrays`) and :mod:`~episodic_air.episodic.selection` (Eq 18 and 20
use the same transition with epsilon_m = 0, footnote of Eq 19: :meth:`MotionModel.weight`,
:meth:`MotionModel.pmf_table`, :meth:`MotionModel.horizon`). The compiled twin of the kappa_m weight is
``kernels._behavior_weight``; the tests hold the kernels to this module's numpy forms.
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy.special import gammaln, ndtr

from episodic_air.config import MatchingConfig

__all__ = ["MotionArrays", "MotionModel", "duration_factor", "log_durations", "log_gap", "log_next_gaps",
           "motion_model", "poisson_pmf", "survival_factor"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def poisson_pmf(d: NDArray[np.int64] | NDArray[np.float64] | int, d_bar: float) -> FloatArray:
    """f_p of Eq 14: exp(-d_bar) d_bar^d / d!, evaluated in log space (valid for large d)."""
    dd = np.asarray(d, dtype=np.float64)
    out: FloatArray = np.exp(-d_bar + dd * np.log(d_bar) - gammaln(dd + 1.0))
    return out


def log_gap(gap: FloatArray, offset: float) -> FloatArray:
    """ln(max(D, 0) + c): the log duration both factors compare (NaN stays NaN: unknown)."""
    with np.errstate(invalid="ignore"):
        out: FloatArray = np.log(np.maximum(np.asarray(gap, dtype=np.float64), 0.0) + offset)
    return out


def log_durations(ticks: FloatArray, columns: int, offset: float) -> FloatArray:
    """ln(D + c) for every flat position q and d = 0..columns-1, D = t_q - t_{q-d} (the duration factor).

    ``ticks`` is the matcher's flat layout (pads and virtual events at 0, NaN where unknown); row q,
    column d is NaN where t_q or t_{q-d} is unknown, and for q < d (no such predecessor).
    """
    t = np.asarray(ticks, dtype=np.float64)
    out = np.full((t.shape[0], columns), np.nan)
    for d in range(columns):
        if d < t.shape[0]:
            out[d:, d] = t[d:] - t[: t.shape[0] - d]
    return log_gap(out, offset)


def log_next_gaps(ticks: FloatArray, last: NDArray[np.bool_]) -> FloatArray:
    """G_q = t_{q+1} - t_q, the stored gap from each flat position to the next (the survival stay).

    ``last`` marks the positions with no next event in their episode (the last event, the end of the
    layout): NaN there, as where either tick is unknown (NaN in ``ticks``).
    """
    t = np.asarray(ticks, dtype=np.float64)
    out = np.full(t.shape[0], np.nan)
    if t.shape[0] > 1:
        out[:-1] = t[1:] - t[:-1]
    out[np.asarray(last, dtype=bool)] = np.nan
    return out


def survival_factor(log_gap_next: FloatArray, elapsed: float, sigma: float, offset: float, floor: float = 0.0,
                    out: FloatArray | None = None) -> FloatArray:
    """tau_stay: rho + (1 - rho) P(T > Delta) with ln(T + c) ~ N(ln(G + c), s^2); 1 where G is unknown."""
    z = (log_gap_next - np.log(float(elapsed) + offset)) / sigma
    res = ndtr(z, out=out)
    if floor > 0.0:
        res *= 1.0 - floor
        res += floor
    res[np.isnan(res)] = 1.0
    return res


def duration_factor(log_dur: FloatArray, elapsed: float, sigma: float, offset: float, floor: float = 0.0,
                    out: FloatArray | None = None) -> FloatArray:
    """tau(D, Delta) of the duration factor from :func:`log_durations`; 1 where a duration is unknown."""
    z = log_dur - np.log(float(elapsed) + offset)
    res = np.exp(-0.5 * (z / sigma) ** 2, out=out)
    if floor > 0.0:
        res *= 1.0 - floor
        res += floor
    res[np.isnan(res)] = 1.0
    return res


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
        self.duration_sigma = float(config.duration_sigma)
        """s of the duration factor (0 = off: the paper's Eq 13 alone)."""
        self.duration_offset = float(config.duration_offset)
        """c of the duration factor, in ticks."""
        self.duration_floor = float(config.duration_floor)
        """rho of the duration factor (the outlier weight)."""
        self.duration_stay = config.duration_stay
        """How the duration factor scores a stay: ``survival`` or ``lognormal`` (module docstring)."""
        self.elapsed_sigma = float(config.elapsed_sigma)
        self.elapsed_floor = float(config.elapsed_floor)

    @property
    def timed(self) -> bool:
        """Is the duration factor or the elapsed-time factor on?"""
        return self.duration_sigma > 0.0 or self.elapsed_sigma > 0.0

    def log_durations(self, ticks: FloatArray, columns: int, last: NDArray[np.bool_]) -> FloatArray:
        """What :meth:`durations` reads: :func:`log_durations`, with column 0 (the stay) ln(G_q + c) if
        the stay is scored by ``survival`` (:func:`log_next_gaps`; ``last`` marks the episodes' ends)."""
        log_dur = log_durations(ticks, columns, self.duration_offset)
        if self.duration_stay == "survival":
            log_dur[:, 0] = log_gap(log_next_gaps(ticks, last), self.duration_offset)
        return log_dur

    def durations(self, log_dur: FloatArray, elapsed: float, out: FloatArray | None = None) -> FloatArray:
        """tau(D, Delta) for this model's s and c from :meth:`log_durations` (:func:`duration_factor`;
        the stay column by :func:`survival_factor` if so configured); 1 if only the elapsed-time factor is on."""
        if self.duration_sigma == 0.0:
            res = np.ones_like(log_dur) if out is None else out
            res.fill(1.0)
            return res
        res = duration_factor(log_dur, elapsed, self.duration_sigma, self.duration_offset, self.duration_floor, out)
        if self.duration_stay == "survival" and res.shape[0]:
            res[:, 0] = survival_factor(log_dur[:, 0], elapsed, self.duration_sigma, self.duration_offset,
                                        self.duration_floor)
        return res

    def elapsed_factor(self, log_ticks: FloatArray, episode_tick: float) -> FloatArray:
        """The elapsed-time factor of each event from ln(t_q + c) (NaN: unknown, factor 1); 1 if off."""
        if self.elapsed_sigma == 0.0:
            return np.ones_like(log_ticks)
        return duration_factor(log_ticks[:, None], episode_tick, self.elapsed_sigma, self.duration_offset,
                               self.elapsed_floor)[:, 0]

    def pmf(self, d: NDArray[np.int64] | NDArray[np.float64] | int) -> FloatArray:
        """f_p(d; d_bar) of Eq 14."""
        return poisson_pmf(d, self.d_bar)

    def weight(self, stored: NDArray[np.integer], executed: int) -> FloatArray:
        """The kappa_m factor of Eq 13: 1 where the stored behavior is ``executed``, else kappa_m."""
        out: FloatArray = np.where(stored == executed, 1.0, self.kappa_m)
        return out

    def predict_banded(
        self, belief: FloatArray, behaviors: NDArray[np.int32], executed: int, starts: IntArray,
        episode_of: IntArray, is_event: NDArray[np.bool_], factor: FloatArray | None = None,
    ) -> FloatArray:
        """sum_j p(e_q | b_tau, e_j) bel(e_j) with d = 1..window (Eq 13, limited) over a flat layout.

        ``belief`` and ``behaviors`` hold every episode at once, each block of ``starts`` being
        ``window`` zero pads, the virtual event 0 and the events; ``episode_of`` maps a position to its
        block and ``is_event`` marks the events (no transition ends on a pad or on the virtual event).
        ``factor[q, d]`` (optional) is the duration factor tau of the move from q - d to q.
        """
        b = belief
        pred = np.zeros_like(b)
        for d in range(1, self.window + 1):
            term = self.band[d] * b[:-d]
            pred[d:] += term if factor is None else term * factor[d:, d]
        if self.stay_weight > 0.0:
            # Departure: a d = 0 "stay" term, so the belief can wait while events repeat.
            pred += self.stay * b if factor is None else self.stay * b * factor[:, 0]
        pred *= self.weight(behaviors, executed)
        if self.epsilon_m > 0.0:
            mass = np.add.reduceat(b, starts) if b.size else b
            pred += self.epsilon_m * mass[episode_of]
        pred *= is_event
        return pred

    def matrix(self, behaviors: NDArray[np.int32], executed: int, ticks: NDArray[np.int64] | None = None,
               elapsed: float | None = None, episode_tick: float | None = None) -> FloatArray:
        """The (n+1) x (n+1) matrix of Eq 13-14 over (virtual event 0, e_1..e_n), built in full (O(n^2)).

        Row j, column q: p(e_q | b_tau, e_j); the virtual event is a source only (column 0 is 0).
        With the duration factor on, ``ticks`` (the events' ticks, -1 = unknown) and ``elapsed``
        (Delta) weigh every forward or stay term by tau(t_q - t_j, Delta); ``episode_tick`` (T) every
        term into e_q by the elapsed-time factor of t_q.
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
        if self.timed and ticks is not None:
            stamps = np.concatenate(([0.0], np.where(np.asarray(ticks) >= 0, ticks, np.nan)))
            if elapsed is not None and self.duration_sigma > 0.0:
                dur = stamps[None, :] - stamps[:, None]
                log_dur = np.where(d >= 0, log_gap(dur, self.duration_offset), np.nan)
                factor = duration_factor(log_dur, elapsed, self.duration_sigma, self.duration_offset,
                                         self.duration_floor)
                if self.duration_stay == "survival":
                    last = np.zeros(n + 1, dtype=bool)
                    last[-1] = True
                    stay = survival_factor(log_gap(log_next_gaps(stamps, last), self.duration_offset), elapsed,
                                           self.duration_sigma, self.duration_offset, self.duration_floor)
                    factor[idx, idx] = stay
                forward = forward * factor
            if episode_tick is not None:
                forward = forward * self.elapsed_factor(log_gap(stamps, self.duration_offset), episode_tick)[None, :]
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
