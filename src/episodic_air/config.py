"""Every constant of the paper in one typed, documented place.

Each field names its unit and the equation of Endo & Arkin (ICRA 2008) it feeds. The
configuration is a tree of frozen dataclasses; :func:`load_config` / :func:`save_config` read and
write TOML, rejecting unknown keys and out-of-range values with an error that names the key.

Two named presets exist: ``paper`` (the text as written) and ``default`` (our departures where
the text is fragile; each departure is a field whose docstring says what it changes).

A field that depends on the robot (``sampling.sensor_max``, ``selection.fallback_behavior``) is
*unset* by default (an empty list, or absent from the TOML): the agent derives it from the robot and
its behavior library (:func:`episodic_air.agent.air_config_for_pioneer`), and refuses a value that
does not fit the robot with a :class:`ConfigError`. A value the user sets is used as it is.
"""

from __future__ import annotations

import math
import tomllib
import types
from dataclasses import asdict, dataclass, field, fields, is_dataclass, replace
from pathlib import Path
from typing import Any, Literal, Union, get_args, get_origin, get_type_hints

import tomli_w

__all__ = [
    "AIRConfig",
    "ConfigError",
    "GoalConfig",
    "LikelihoodConfig",
    "MatchingConfig",
    "RecollectionConfig",
    "RewardConfig",
    "SamplingConfig",
    "SelectionConfig",
    "PRESETS",
    "UNSET_FALLBACK_BEHAVIOR",
    "UNSET_SENSOR_MAX",
    "config_from_dict",
    "config_to_dict",
    "default_config",
    "load_config",
    "paper_config",
    "salient_events_config",
    "save_config",
]

TransitionsMode = Literal["limited", "full"]
HistoryMode = Literal["capped", "full"]
RecallKey = Literal["similarity", "name"]
Aggregation = Literal["sum", "mean"]
DurationStay = Literal["survival", "lognormal"]
Detector = Literal["eq8", "robust_peak", "cusum"]
RelocaliseMode = Literal[
    "none", "uniform_start", "uniform_when_novel", "uniform_when_surprised", "uniform_start_and_when_surprised",
    "uniform_start_and_local_first_when_surprised",
]


class ConfigError(ValueError):
    """A configuration value or key is wrong; the message names the key."""


def _check(key: str, ok: bool, expected: str, got: object) -> None:
    if not ok:
        raise ConfigError(f"config key '{key}': expected {expected}, got {got!r}")


UNSET_SENSOR_MAX = 5.0
"""Full scale of every reading when ``sampling.sensor_max`` is unset and there is no robot to derive it
from (the library on its own; the value the field had before it could be unset)."""

UNSET_FALLBACK_BEHAVIOR = 0
"""The fallback behavior id when ``selection.fallback_behavior`` is unset and there is no behavior
library to derive it from (the library on its own)."""


@dataclass(frozen=True)
class SamplingConfig:
    """Event sampling (Eq 6-8): TD(lambda) prediction of each reading, RMS-error peaks."""

    alpha: float = 0.3
    """TD(lambda) learning rate alpha of Eq 7 (dimensionless, readings scaled to [0, 1])."""
    lam: float = 0.5
    """Eligibility-trace factor lambda of Eq 7, in [0, 1)."""
    sensor_max: tuple[float, ...] = ()
    """Full-scale reading per sensor (units of the reading, e.g. m); readings are divided by it so
    that TD(lambda) runs on [0, 1]. One value is broadcast to all m sensors. Empty = unset: the agent
    derives it from the robot (the Pioneer: 5 m per sonar, 1 per bumper); without a robot (a bare
    ``EpisodicSubsystem``) it is :data:`UNSET_SENSOR_MAX` for every sensor (:attr:`full_scale`)."""
    sensors: tuple[int, ...] = ()
    """Departure: indices of the sensors whose prediction error drives Eq 8 (empty = all, as the
    paper). The default uses the side sonars, so that events mark places, not the robot's weaving."""
    median_window: int = 1
    """Departure: odd window of a running median on each reading before TD(lambda) (1 = off)."""
    rms_floor: float = 0.0
    """Departure: an RMS peak below this value (scaled units) samples no event (0 = paper)."""
    heartbeat_ticks: int = 0
    """Departure: force an event after this many ticks without one (0 = off, as the paper)."""
    min_gap_ticks: int = 0
    """Departure: a peak closer than this many ticks to the previous event samples nothing
    (0 = off, as the paper); keeps episodes at the paper's 20-200 events on a noisy sonar."""
    detector: Detector = "eq8"
    """Which test on the RMS error samples an event: ``eq8`` (the paper: every local maximum),
    or the departures of :mod:`episodic_air.episodic.detectors`: ``robust_peak`` (an Eq 8 peak
    whose robust score against the recent errors exceeds ``threshold``) or ``cusum`` (a one-sided
    CUSUM of the robust scores crossing ``threshold``)."""
    spread_window: int = 50
    """Ticks of past RMS errors whose median and MAD score the current one (``robust_peak``, ``cusum``)."""
    spread_floor: float = 0.002
    """Lower bound on the error's spread (scaled units) so that a noise-free, near-constant error
    does not turn rounding into events (``robust_peak``, ``cusum``)."""
    threshold: float = 8.0
    """``robust_peak``: the score (robust standard deviations above the median) a peak must exceed;
    ``cusum``: the alarm level of the CUSUM statistic."""
    cusum_drift: float = 3.0
    """``cusum``: the score subtracted per tick (scores below it drain the statistic)."""
    anticipate: bool = False
    """Departure: also sample an event when the recalled episodes expect one -- when the ticks since
    the last event reach the stored gap after the matched events (the median over the matched
    episodes; :mod:`episodic_air.episodic.anticipation`). With no expectation (nothing matched, or
    episodes without ticks) the heartbeat, if any, keeps the clock. False = the paper."""
    predict_ticks: int = 0
    """Departure: every this many ticks since the last event, a predictive cycle -- behavior
    selection on where the motion model (with its duration factor) says the robot is by now, from
    the beliefs of the last event; no event is stored and the beliefs are not changed
    (:meth:`~episodic_air.episodic.matching.EventMatcher.predict`). It replaces the heartbeat's role
    of re-deciding between salient events without storing clock events. 0 = off (the paper)."""

    @property
    def full_scale(self) -> tuple[float, ...]:
        """``sensor_max``, or (:data:`UNSET_SENSOR_MAX`,) if it is unset and no robot filled it in."""
        return self.sensor_max or (UNSET_SENSOR_MAX,)

    def validate(self, prefix: str = "sampling") -> None:
        _check(f"{prefix}.alpha", 0.0 < self.alpha <= 1.0, "a number in (0, 1]", self.alpha)
        _check(f"{prefix}.lam", 0.0 <= self.lam < 1.0, "a number in [0, 1)", self.lam)
        _check(
            f"{prefix}.sensor_max",
            all(v > 0 and math.isfinite(v) for v in self.sensor_max),
            "a list of positive numbers (empty: derived from the robot)",
            self.sensor_max,
        )
        _check(f"{prefix}.sensors", all(i >= 0 for i in self.sensors), "non-negative indices", self.sensors)
        _check(
            f"{prefix}.median_window",
            self.median_window >= 1 and self.median_window % 2 == 1,
            "an odd integer >= 1",
            self.median_window,
        )
        _check(f"{prefix}.rms_floor", self.rms_floor >= 0.0, "a number >= 0", self.rms_floor)
        _check(f"{prefix}.heartbeat_ticks", self.heartbeat_ticks >= 0, "an integer >= 0", self.heartbeat_ticks)
        _check(f"{prefix}.min_gap_ticks", self.min_gap_ticks >= 0, "an integer >= 0", self.min_gap_ticks)
        _check(f"{prefix}.detector", self.detector in get_args(Detector), "'eq8', 'robust_peak' or 'cusum'",
               self.detector)
        _check(f"{prefix}.spread_window", self.spread_window >= 10, "an integer >= 10", self.spread_window)
        _check(f"{prefix}.spread_floor", self.spread_floor > 0.0, "a number > 0", self.spread_floor)
        _check(f"{prefix}.threshold", self.threshold > 0.0 and math.isfinite(self.threshold), "a number > 0",
               self.threshold)
        _check(f"{prefix}.cusum_drift", self.cusum_drift >= 0.0, "a number >= 0", self.cusum_drift)
        _check(f"{prefix}.anticipate", isinstance(self.anticipate, bool), "true or false", self.anticipate)
        _check(f"{prefix}.predict_ticks", self.predict_ticks >= 0, "an integer >= 0 (0 = off)", self.predict_ticks)


@dataclass(frozen=True)
class LikelihoodConfig:
    """The Gaussian likelihood f_L used by Eq 9, 12 and 22."""

    sigma: tuple[float, ...] = (0.5,)
    """Per-sensor standard deviation of f_L (units of the reading, e.g. m for sonar). One value is
    broadcast to all m sensors; otherwise the length must equal m."""

    def validate(self, prefix: str = "likelihood") -> None:
        _check(
            f"{prefix}.sigma",
            len(self.sigma) >= 1 and all(v > 0 and math.isfinite(v) for v in self.sigma),
            "a non-empty list of positive numbers",
            self.sigma,
        )


@dataclass(frozen=True)
class RecollectionConfig:
    """Episode recollection (Eq 9-10)."""

    theta_rho: float = 0.5
    """Similarity threshold theta_rho of Eq 10, in [0, 1] (rho is the per-sensor mean form of f_L)."""
    k: int = 5
    """Cap K on the number of recalled episodes (Eq 10), the K latest relevant ones."""
    history: HistoryMode = "capped"
    """``capped``: the K latest relevant episodes; ``full``: every relevant episode (Section IV.C)."""
    key: RecallKey = "similarity"
    """What makes a stored episode relevant to the current goal (Eq 10). ``similarity`` (the paper):
    rho_E = f_L(g_cur, g_[E]) >= theta_rho, so two goals that look alike (the office's Rooms 1-8)
    recall each other's episodes. ``name`` (departure): the episode's goal has the current goal's
    name -- two rooms that look alike stay two goals."""
    reached_only: bool = False
    """Departure: recall only episodes that ended with their goal reached. A run given up carries no
    goal reward, so in Eq 18-20 it backs no behavior and only takes a place among the K latest; K
    failed runs in a row fill the cap and nothing recalled backs any behavior again. False = the
    paper (every episode of the goal)."""

    def validate(self, prefix: str = "recollection") -> None:
        _check(f"{prefix}.theta_rho", 0.0 <= self.theta_rho <= 1.0, "a number in [0, 1]", self.theta_rho)
        _check(f"{prefix}.k", self.k >= 1, "an integer >= 1", self.k)
        _check(f"{prefix}.history", self.history in get_args(HistoryMode), "'capped' or 'full'", self.history)
        _check(f"{prefix}.key", self.key in get_args(RecallKey), "'similarity' or 'name'", self.key)
        _check(f"{prefix}.reached_only", isinstance(self.reached_only, bool), "true or false", self.reached_only)


@dataclass(frozen=True)
class MatchingConfig:
    """Event matching (Eq 11-17): the recursive Bayes filter and the novelty test."""

    d_bar: float = 1.0
    """Mean forward advance d-bar of the Poisson motion model, events per cycle (Eq 14)."""
    window: int = 5
    """Forward events evaluated by the ``limited`` motion model (Section III.B.3: 5)."""
    transitions: TransitionsMode = "limited"
    """``limited``: d = 1..window, O(n); ``full``: all n x n terms, O(n^2) (Section IV.B)."""
    kappa_m: float = 0.5
    """Discount kappa_m of Eq 13 when the behavior stored in e_q differs from the executed one."""
    epsilon_m: float = 1e-3
    """Floor epsilon_m of Eq 13 added to every transition (0 in the utilities, footnote of Eq 19)."""
    stay_weight: float = 0.0
    """Departure: weight of a d = 0 "stay" term (relative to Poisson(0; d_bar)); 0 = the paper."""
    duration_sigma: float = 0.0
    """Departure: s of the duration factor (:mod:`episodic_air.episodic.motion`): each transition is
    also weighed by a log-normal likelihood of the ticks since the last cycle given the stored events'
    ticks, ``exp(-(ln((Delta + c) / (D + c)))^2 / (2 s^2))``. 0 = off (the paper: events are counted,
    not timed)."""
    duration_offset: float = 5.0
    """c of the duration factor, in ticks (> 0): durations much shorter than it look alike."""
    duration_floor: float = 0.0
    """rho of the duration factor, in [0, 1): the weight of its uniform outlier term (a missed or
    spurious event makes the live duration uninformative)."""
    duration_stay: DurationStay = "survival"
    """How the duration factor scores a stay (d = 0): ``survival``, the probability that the stored
    gap to the next event has not run out (a hidden semi-Markov model's stay), or ``lognormal``, a
    move of duration 0 (the previous round's form)."""
    elapsed_sigma: float = 0.0
    """Departure: s of the elapsed-time factor: every event is also weighed by a log-normal
    likelihood of the ticks since the live episode began given its own tick,
    ``rho + (1 - rho) exp(-(ln((T + c) / (t_q + c)))^2 / (2 s^2))`` (c = ``duration_offset``,
    rho = ``elapsed_floor``). 0 = off."""
    elapsed_floor: float = 0.0
    """rho of the elapsed-time factor, in [0, 1) (a robot that starts elsewhere than the
    demonstrations did: its clock is uninformative)."""
    aggregation: Aggregation = "sum"
    """Sensor model log f_L over sensors: ``sum`` (the paper's product of Gaussians) or ``mean``
    (departure: a per-sensor mean, so that 32 sensors do not make the filter overconfident)."""
    temperature: float = 1.0
    """Departure: the sensor log-likelihood is divided by this (1 = the paper)."""
    outlier: float = 0.0
    """Departure: w of a robust sensor model (Eq 12). Each sensor's log f_L is truncated at
    ln(w / (1 - w)): the hard maximum of the mixture ``(1 - w) exp(-d^2 / 2) + w`` of the Gaussian
    and a uniform outlier term -- the beam model of probabilistic robotics (a hit, or a random
    reading) -- so that one sonar that disagrees (a dropout, a reading taken at a door's edge a
    little earlier or later) costs at most ln((1 - w) / w) instead of overruling the other sensors.
    0 = off (the paper's Gaussian); below 1/2."""
    theta_h: float = 0.9
    """Novelty threshold theta_H of Eq 16 on the *normalised* entropy H / log2(n), in [0, 1]."""
    relocalise: RelocaliseMode = "none"
    """Departure: when the beliefs of Eq 11 are spread over whole episodes (global re-localisation,
    :mod:`episodic_air.episodic.relocalisation`). ``none`` (the paper): never; each episode starts on
    its virtual event 0. ``uniform_start``: the first belief of a run is uniform over e_1..e_n
    instead (a start anywhere on the route). ``uniform_when_novel``: reset to uniform and re-match
    the event when every recalled episode fails Eq 16 (all novel, M^_rel of Eq 17 empty).
    ``uniform_when_surprised``: reset when, in every recalled episode, the belief's best event
    explains the reading ``relocalise_nats`` worse (Eq 12 log-likelihood) than the episode's best
    event anywhere, on ``relocalise_patience`` events in a row -- a look-alike door explains it
    as well as the true one, so look-alikes never trigger it. ``uniform_start_and_when_surprised``: both.
    ``uniform_start_and_local_first_when_surprised``: a surprise first spreads the belief over +-10
    events only (a lagging belief, without losing the count of doors); a second one soon after, globally."""
    relocalise_nats: float = 5.0
    """Log-likelihood gap (nats of Eq 12, after aggregation and temperature) of ``uniform_when_surprised``."""
    relocalise_patience: int = 2
    """Events in a row the trigger must hold before a reset; also the events between two resets."""

    def validate(self, prefix: str = "matching") -> None:
        _check(f"{prefix}.d_bar", 0.0 < self.d_bar <= 10.0, "a number in (0, 10]", self.d_bar)
        _check(f"{prefix}.window", 1 <= self.window <= 64, "an integer in [1, 64]", self.window)
        _check(
            f"{prefix}.transitions",
            self.transitions in get_args(TransitionsMode),
            "'limited' or 'full'",
            self.transitions,
        )
        _check(f"{prefix}.kappa_m", 0.0 <= self.kappa_m <= 1.0, "a number in [0, 1]", self.kappa_m)
        _check(f"{prefix}.epsilon_m", 0.0 <= self.epsilon_m < 1.0, "a number in [0, 1)", self.epsilon_m)
        _check(f"{prefix}.stay_weight", 0.0 <= self.stay_weight <= 10.0, "a number in [0, 10]", self.stay_weight)
        _check(f"{prefix}.duration_sigma", 0.0 <= self.duration_sigma < math.inf, "a number >= 0 (0 = off)",
               self.duration_sigma)
        _check(f"{prefix}.duration_offset", 0.0 < self.duration_offset < math.inf, "a number > 0",
               self.duration_offset)
        _check(f"{prefix}.duration_floor", 0.0 <= self.duration_floor < 1.0, "a number in [0, 1)",
               self.duration_floor)
        _check(f"{prefix}.duration_stay", self.duration_stay in get_args(DurationStay), "'survival' or 'lognormal'",
               self.duration_stay)
        _check(f"{prefix}.elapsed_sigma", 0.0 <= self.elapsed_sigma < math.inf, "a number >= 0 (0 = off)",
               self.elapsed_sigma)
        _check(f"{prefix}.elapsed_floor", 0.0 <= self.elapsed_floor < 1.0, "a number in [0, 1)",
               self.elapsed_floor)
        _check(
            f"{prefix}.aggregation", self.aggregation in get_args(Aggregation), "'sum' or 'mean'", self.aggregation
        )
        _check(f"{prefix}.temperature", 0.0 < self.temperature <= 1e3, "a number in (0, 1000]", self.temperature)
        _check(f"{prefix}.outlier", 0.0 <= self.outlier < 0.5, "a number in [0, 0.5) (0 = off)", self.outlier)
        _check(f"{prefix}.theta_h", 0.0 <= self.theta_h <= 1.0, "a number in [0, 1]", self.theta_h)
        _check(
            f"{prefix}.relocalise",
            self.relocalise in get_args(RelocaliseMode),
            " or ".join(repr(a) for a in get_args(RelocaliseMode)),
            self.relocalise,
        )
        _check(f"{prefix}.relocalise_nats", 0.0 < self.relocalise_nats < math.inf, "a number > 0",
               self.relocalise_nats)
        _check(f"{prefix}.relocalise_patience", self.relocalise_patience >= 1, "an integer >= 1",
               self.relocalise_patience)


@dataclass(frozen=True)
class SelectionConfig:
    """Behavior selection (Eq 18-20)."""

    utility_window: int = 0
    """Forward events summed by the Bellman backup of Eq 18 (0 = all, as Eq 18 reads)."""
    fallback_behavior: int | None = None
    """Behavior id executed when Gamma+(b) is empty for every b (a novel state); recorded as usual.
    None (absent from the TOML) = unset: the agent derives it from its behavior library (``wander``);
    without one (a bare ``EpisodicSubsystem``) it is :data:`UNSET_FALLBACK_BEHAVIOR` (:attr:`fallback`)."""
    combine: Literal["gamma", "matched"] = "gamma"
    """How Eq 20 combines episodes: ``gamma`` divides by |Gamma+(b)| (the paper); ``matched``
    (departure) divides by the number of matched episodes, so a behavior backed by one
    demonstration does not outvote one backed by four with a slightly lower utility."""

    @property
    def fallback(self) -> int:
        """``fallback_behavior``, or :data:`UNSET_FALLBACK_BEHAVIOR` if it is unset and nothing filled it in."""
        return UNSET_FALLBACK_BEHAVIOR if self.fallback_behavior is None else self.fallback_behavior

    def validate(self, prefix: str = "selection") -> None:
        _check(f"{prefix}.utility_window", self.utility_window >= 0, "an integer >= 0", self.utility_window)
        _check(
            f"{prefix}.fallback_behavior",
            self.fallback_behavior is None or self.fallback_behavior >= 0,
            "an integer >= 0 (or unset: derived from the behavior library)",
            self.fallback_behavior,
        )
        _check(f"{prefix}.combine", self.combine in ("gamma", "matched"), "'gamma' or 'matched'", self.combine)


@dataclass(frozen=True)
class RewardConfig:
    """The reward signal (Eq 22)."""

    kappa_g: float = 0.0
    """Weight kappa_g of the goal similarity f_L(g_cur, o)."""
    kappa_o: float = 0.0
    """Weight kappa_o of the prediction similarity max f_L(o'', o) (Eq 23)."""
    kappa_omega: tuple[float, ...] = ()
    """Weights kappa_omega of the innate rewarding states Omega, one per state (may be negative)."""

    def validate(self, prefix: str = "reward") -> None:
        for name in ("kappa_g", "kappa_o"):
            v = getattr(self, name)
            _check(f"{prefix}.{name}", math.isfinite(v), "a finite number", v)
        _check(
            f"{prefix}.kappa_omega",
            all(math.isfinite(v) for v in self.kappa_omega),
            "a list of finite numbers",
            self.kappa_omega,
        )


@dataclass(frozen=True)
class GoalConfig:
    """Goals (Eq 21) and when an episode ends."""

    theta_goal: float = 1.01
    """An episode closes as *reached* when the goal similarity f_L(g_cur, o) >= theta_goal
    (> 1 = never by perception; the caller then says when the goal is reached)."""
    goal_reward: float = 1.0
    """Reward stored in the last event when the goal is reached (the paper's "reward upon arriving")."""

    def validate(self, prefix: str = "goals") -> None:
        _check(f"{prefix}.theta_goal", 0.0 <= self.theta_goal, "a number >= 0", self.theta_goal)
        _check(f"{prefix}.goal_reward", math.isfinite(self.goal_reward), "a finite number", self.goal_reward)


@dataclass(frozen=True)
class AIRConfig:
    """The whole episodic subsystem's configuration."""

    sampling: SamplingConfig = field(default_factory=SamplingConfig)
    likelihood: LikelihoodConfig = field(default_factory=LikelihoodConfig)
    recollection: RecollectionConfig = field(default_factory=RecollectionConfig)
    matching: MatchingConfig = field(default_factory=MatchingConfig)
    selection: SelectionConfig = field(default_factory=SelectionConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    goals: GoalConfig = field(default_factory=GoalConfig)

    def __post_init__(self) -> None:
        for f in fields(self):
            getattr(self, f.name).validate(f.name)

    def with_(self, **sections: Any) -> AIRConfig:
        """A copy with whole sections or ``section__field=value`` entries replaced."""
        updates: dict[str, Any] = {}
        for key, value in sections.items():
            if "__" in key:
                sec, fld = key.split("__", 1)
                base = updates.get(sec, getattr(self, sec))
                updates[sec] = replace(base, **{fld: value})
            else:
                updates[key] = value
        return replace(self, **updates)


def paper_config() -> AIRConfig:
    """The configuration that follows the text of the paper (no departures)."""
    return AIRConfig()


def default_config() -> AIRConfig:
    """Our default: the paper plus the departures measured in DESIGN.md and the issue notes.

    * events on the four side sonars (+-90 deg), median of 3, a refractory gap of 5 ticks and a
      heartbeat after 5 ticks without an event (Eq 8): ~180 events per Room 8 -> Room 2
      demonstration, inside the paper's 20-200. Most of them (69-92 %) are heartbeats, so the
      default in effect samples by the clock, every 0.5 s (measured in the Fig 2 report). That
      clock lets the belief count look-alike doors: the noise-adaptive ``robust_peak`` events of
      :func:`salient_events_config` fall at doors but drive worse, even with the event-time
      departures (duration and elapsed-time factors, anticipated cycles; issue 16, README);
    * epsilon_m = 0 and a d = 0 stay term of weight 2 (Eq 13): no teleporting between look-alike
      doors, and the belief can wait when the robot is slower than the demonstrations (60 trials,
      seeds 2000-2059: perturbed 83 % with weight 1, 90 % with weight 2, nominal 93 % both);
    * the sensor model as the mean per-sensor log-likelihood at temperature 0.1 (Eq 12);
    * episodes recalled by their goal's name, not its look (Eq 10), so that look-alike rooms stay
      distinct goals in one memory.

    The duration factor of the motion model (``matching.duration_sigma``, issue 16) is measured but
    not on: ``configs/default_timed.toml`` gains in ``evaluate``'s conditions (docs/events/) but the
    capped-history drives of Fig 8-10 cascade once AIR's own failed runs fill the K = 5 cap (README).
    """
    return AIRConfig().with_(
        sampling__sensors=(0, 7, 8, 15),
        sampling__median_window=3,
        sampling__heartbeat_ticks=5,
        sampling__min_gap_ticks=5,
        matching__epsilon_m=0.0,
        matching__stay_weight=2.0,
        matching__aggregation="mean",
        matching__temperature=0.1,
        recollection__key="name",
    )


def salient_events_config() -> AIRConfig:
    """The default with events only where the world changes (issue 16; measured, not adopted).

    The noise-adaptive ``robust_peak`` test (an Eq 8 peak more than 6 robust standard deviations
    above the median of the last 50 errors) and no heartbeat: events cluster at doors and the
    junction under sonar noise (Fig 2) with ~35 events per demonstration, but AIR drives worse
    (docs/events/): without the heartbeat's clock the belief must count look-alike doors.
    """
    return default_config().with_(sampling__detector="robust_peak", sampling__threshold=6.0,
                                  sampling__heartbeat_ticks=0)


PRESETS = {"paper": paper_config, "default": default_config, "salient": salient_events_config}


# ---------------------------------------------------------------- TOML I/O


def _coerce(key: str, tp: Any, value: Any) -> Any:
    origin = get_origin(tp)
    if origin in (Union, types.UnionType):  # ``X | None``: TOML has no null, a present key is an X
        (inner,) = [a for a in get_args(tp) if a is not type(None)]
        return _coerce(key, inner, value)
    if origin is Literal:
        _check(key, value in get_args(tp), " or ".join(repr(a) for a in get_args(tp)), value)
        return value
    if origin is tuple:
        inner = get_args(tp)[0]
        if isinstance(value, int | float) and not isinstance(value, bool):
            value = [value]
        _check(key, isinstance(value, list), "a list", value)
        return tuple(_coerce(f"{key}[{i}]", inner, v) for i, v in enumerate(value))
    if tp is bool:
        _check(key, isinstance(value, bool), "true or false", value)
        return value
    if tp is float:
        _check(key, isinstance(value, int | float) and not isinstance(value, bool), "a number", value)
        return float(value)
    if tp is int:
        _check(key, isinstance(value, int) and not isinstance(value, bool), "an integer", value)
        return int(value)
    if tp is str:
        _check(key, isinstance(value, str), "a string", value)
        return value
    raise ConfigError(f"config key '{key}': unsupported type {tp}")  # pragma: no cover


def _build(cls: Any, data: Any, prefix: str) -> Any:
    _check(prefix or "<root>", isinstance(data, dict), "a table", data)
    hints = get_type_hints(cls)
    names = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - names)
    if unknown:
        where = f"{prefix}." if prefix else ""
        shown = unknown[0] if unknown[0].isprintable() else repr(unknown[0])[1:-1]  # the message stays one line
        raise ConfigError(f"config key '{where}{shown}': unknown key (known: {', '.join(sorted(names))})")
    kwargs: dict[str, Any] = {}
    for name, value in data.items():
        key = f"{prefix}.{name}" if prefix else name
        tp = hints[name]
        if is_dataclass(tp):
            kwargs[name] = _build(tp, value, key)
        else:
            kwargs[name] = _coerce(key, tp, value)
    if prefix:
        obj = cls(**kwargs)
        obj.validate(prefix)
        return obj
    return cls(**kwargs)


def config_from_dict(data: dict[str, Any]) -> AIRConfig:
    """Build a validated :class:`AIRConfig` from nested dicts (missing keys take defaults)."""
    cfg: AIRConfig = _build(AIRConfig, data, "")
    return cfg


def load_config(path: str | Path) -> AIRConfig:
    """Read a TOML file; errors name the file and the key."""
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{p}: config file not found") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{p}: not valid TOML ({exc})") from None
    except OSError as exc:  # a directory, no permission, ...
        raise ConfigError(f"{p}: cannot read the config file ({exc.strerror or exc})") from None
    try:
        return config_from_dict(data)
    except ConfigError as exc:
        raise ConfigError(f"{p}: {exc}") from None


def _without_none(data: dict[str, Any]) -> dict[str, Any]:
    """The nested dict without its None values (unset fields): TOML has no null, an absent key reads as unset."""
    return {k: _without_none(v) if isinstance(v, dict) else v for k, v in data.items() if v is not None}


def config_to_dict(config: AIRConfig) -> dict[str, Any]:
    """The nested dict :func:`save_config` writes (unset fields left out); :func:`config_from_dict` inverts it."""
    return _without_none(asdict(config))


def save_config(config: AIRConfig, path: str | Path) -> None:
    """Write a TOML file that :func:`load_config` reads back to an equal config (unset fields stay unset)."""
    Path(path).write_text(tomli_w.dumps(config_to_dict(config)), encoding="utf-8")


def load_air_config(choice: str | None) -> AIRConfig:
    """The ``--config`` of a command: a preset name (a key of :data:`PRESETS`: ``paper``, ``default``,
    ``salient``), a TOML path (:func:`load_config`), or ``None`` for the ``default`` preset."""
    if choice is None:
        return PRESETS["default"]()
    if choice in PRESETS:
        return PRESETS[choice]()
    return load_config(choice)


__all__ += ["load_air_config"]
