"""Every constant of the paper in one typed, documented place.

Each field names its unit and the equation of Endo & Arkin (ICRA 2008) it feeds. The
configuration is a tree of frozen dataclasses; :func:`load_config` / :func:`save_config` read and
write TOML, rejecting unknown keys and out-of-range values with an error that names the key.

Three named presets exist (:data:`PRESETS`): ``paper`` (the text as written), ``default`` (our
departures where the text is fragile; each departure is a field whose docstring says what it
changes) and ``salient`` (below). Plug-ins that
were measured and not adopted have their own section, :class:`ExperimentalConfig` (code in
:mod:`episodic_air.experimental`, verdicts in ``docs/experimental.md``), off in both presets; the
``salient`` preset turns one on. Keys of departures that were retired are refused with an error
that says so, keys that moved with one that names the new key.

A field that depends on the robot (``sampling.sensor_max``, ``selection.fallback_behavior``) is
*unset* by default (an empty list, or absent from the TOML): the agent derives it from the robot and
its behavior library (:func:`episodic_air.agent_config.air_config_for_pioneer`), and refuses a value that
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

from episodic_air.errors import EpisodicAirError

__all__ = [
    "AIRConfig",
    "ConfigError",
    "ExperimentalConfig",
    "GoalConfig",
    "LikelihoodConfig",
    "MOVED_KEYS",
    "MatchingConfig",
    "RecollectionConfig",
    "RecoveryConfig",
    "RewardConfig",
    "SamplingConfig",
    "SelectionConfig",
    "PRESETS",
    "RETIRED_KEYS",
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
SelectionRule = Literal["eq20", "belief"]
EventTest = Literal["eq8", "robust_peak"]


class ConfigError(EpisodicAirError):
    """A configuration value or key is wrong; the message names the key."""


def _check(key: str, ok: bool, expected: str, got: object) -> None:
    if not ok:
        raise ConfigError(f"config key '{key}': expected {expected}, got {got!r}")


UNSET_SENSOR_MAX = 5.0
"""Full scale of every reading when ``sampling.sensor_max`` is unset and there is no robot to derive it
from (the library on its own: the range of the Pioneer's sonar)."""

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
    heartbeat_ticks: int = 0
    """Departure: force an event after this many ticks without one (0 = off, as the paper)."""
    min_gap_ticks: int = 0
    """Departure: a peak closer than this many ticks to the previous event samples nothing
    (0 = off, as the paper); keeps episodes at the paper's 20-200 events on a noisy sonar."""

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
        _check(f"{prefix}.heartbeat_ticks", self.heartbeat_ticks >= 0, "an integer >= 0", self.heartbeat_ticks)
        _check(f"{prefix}.min_gap_ticks", self.min_gap_ticks >= 0, "an integer >= 0", self.min_gap_ticks)


@dataclass(frozen=True)
class LikelihoodConfig:
    """The Gaussian likelihood f_L of Eq 9, 12 and 22, and the whole sensor model of Eq 12."""

    sigma: tuple[float, ...] = (0.5,)
    """Per-sensor standard deviation of f_L (units of the reading, e.g. m for sonar). One value is
    broadcast to all m sensors; otherwise the length must equal m."""
    aggregation: Aggregation = "sum"
    """The sensor model of Eq 12, log f_L over sensors: ``sum`` (the paper's product of Gaussians) or
    ``mean`` (departure: a per-sensor mean, so that 32 sensors do not make the filter overconfident)."""
    temperature: float = 1.0
    """Departure: the sensor model's log-likelihood (Eq 12) is divided by this (1 = the paper)."""
    outlier: float = 0.0
    """Departure: w of a Gaussian-outlier mixture per sensor in Eq 12, in [0, 0.5). Each sensor's
    log f_L is truncated at -ln((1 - w) / w), so one that disagrees (a sonar an unseen box blocks, or
    a swerve turns into a side opening) costs at most that much (0 = the paper's Gaussian)."""

    def validate(self, prefix: str = "likelihood") -> None:
        _check(
            f"{prefix}.sigma",
            len(self.sigma) >= 1 and all(v > 0 and math.isfinite(v) for v in self.sigma),
            "a non-empty list of positive numbers",
            self.sigma,
        )
        _check(
            f"{prefix}.aggregation", self.aggregation in get_args(Aggregation), "'sum' or 'mean'", self.aggregation
        )
        _check(f"{prefix}.temperature", 0.0 < self.temperature <= 1e3, "a number in (0, 1000]", self.temperature)
        _check(f"{prefix}.outlier", 0.0 <= self.outlier < 0.5, "a number in [0, 0.5)", self.outlier)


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
    def validate(self, prefix: str = "recollection") -> None:
        _check(f"{prefix}.theta_rho", 0.0 <= self.theta_rho <= 1.0, "a number in [0, 1]", self.theta_rho)
        _check(f"{prefix}.k", self.k >= 1, "an integer >= 1", self.k)
        _check(f"{prefix}.history", self.history in get_args(HistoryMode), "'capped' or 'full'", self.history)
        _check(f"{prefix}.key", self.key in get_args(RecallKey), "'similarity' or 'name'", self.key)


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
    theta_h: float = 0.9
    """Novelty threshold theta_H of Eq 16 on the *normalised* entropy H / log2(n), in [0, 1]."""
    done_weight: float = 1.0
    """Departure: when a manoeuvre reports done, the belief on events that are not where that
    manoeuvre ended in the episode (the end of one of its runs, +-1 event) is multiplied by this
    (1 = off, as the paper, which has no manoeuvres): the trigger that ended it is evidence of place."""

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
        _check(f"{prefix}.theta_h", 0.0 <= self.theta_h <= 1.0, "a number in [0, 1]", self.theta_h)
        _check(f"{prefix}.done_weight", 0.0 < self.done_weight <= 1.0, "a number in (0, 1]", self.done_weight)


@dataclass(frozen=True)
class SelectionConfig:
    """Behavior selection (Eq 18-20)."""

    utility_window: int = 0
    """Forward events summed by the Bellman backup of Eq 18 (0 = all, as Eq 18 reads)."""
    fallback_behavior: int | None = None
    """Behavior id executed when Gamma+(b) is empty for every b (a novel state); recorded as usual.
    None (absent from the TOML) = unset: the agent derives it from its behavior library (``wander``);
    without one (a bare ``EpisodicSubsystem``) it is :data:`UNSET_FALLBACK_BEHAVIOR` (:attr:`fallback`)."""
    rule: SelectionRule = "eq20"
    """How the episodes' utilities are combined. ``eq20`` (the paper): the mean over Gamma+(b) of
    the expected utility at each episode's matched event, so one episode whose belief is an event
    ahead (nearer the reward) outvotes the rest. ``belief`` (departure): every matched episode casts
    one vote, spread over the behaviors that follow its believed events by belief
    (:func:`~episodic_air.episodic.selection.select_by_belief`)."""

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
        _check(f"{prefix}.rule", self.rule in get_args(SelectionRule), "'eq20' or 'belief'", self.rule)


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
class RecoveryConfig:
    """When the beliefs of Eq 11 are spread over every event again (global re-localisation).

    The paper starts each belief on the episode's first event and never spreads it, so a robot that
    starts elsewhere, or whose belief has run off the end of every episode, stays lost
    (:mod:`episodic_air.episodic.recovery`). Both rules are departures; both off in the paper."""

    spread_unknown_start: bool = False
    """Spread the first belief of a run uniformly over every event when the start is unknown: after
    a leg that did not arrive (the caller says so), or when the first reading fits no recalled
    episode's first events (``start_misfit_nats``)."""
    start_misfit_nats: float = 3.0
    """The first reading fits the recalled episodes' first ``start_events`` events this much worse
    (Eq 12 log-likelihood, nats, after aggregation and temperature) than their best event anywhere,
    in most of them: the robot does not stand where the demonstrations started."""
    start_events: int = 5
    """How many first events of an episode count as its start."""
    relocalise_when_lost: bool = False
    """Spread every belief over all events and match the event again when, on ``lost_events`` events
    in a row, every recalled belief sits on its episode's last events (no next behavior to take)
    or no episode is matched (Eq 16: all novel)."""
    lost_events: int = 3
    """Events in a row the lost condition must hold; also the least number of events between two spreads."""
    relocalise_on_misfit: bool = False
    """Spread every belief over all events when the readings keep fitting the believed place much worse
    than the best place anywhere in the recalled episodes: Page's CUSUM over each event's misfit (the
    median over the recalled episodes of max_q log p(o | e_q) - log sum_q pred(e_q) p(o | e_q), nats),
    ``S <- max(0, S + misfit - misfit_drift_nats)``, alarmed at ``S > misfit_alarm_nats``."""
    misfit_drift_nats: float = 1.5
    """The misfit an event may show without adding to the CUSUM (nats; above the median misfit of
    runs that stay on the route)."""
    misfit_alarm_nats: float = 6.0
    """The CUSUM at which the beliefs are spread (nats)."""
    misfit_spread_weight: float = 1.0
    """How much of each belief the misfit alarm moves to the uniform spread, ``bel <- (1 - w) bel + w
    U(e_1..e_n)``, in (0, 1]: 1 forgets the believed place; below 1 the next readings choose between it
    and every other event, so a false alarm on the route costs little."""

    def validate(self, prefix: str = "recovery") -> None:
        _check(f"{prefix}.start_misfit_nats", self.start_misfit_nats > 0.0 and math.isfinite(self.start_misfit_nats),
               "a number > 0", self.start_misfit_nats)
        _check(f"{prefix}.start_events", self.start_events >= 1, "an integer >= 1", self.start_events)
        _check(f"{prefix}.lost_events", self.lost_events >= 1, "an integer >= 1", self.lost_events)
        for key in ("misfit_drift_nats", "misfit_alarm_nats"):
            value = getattr(self, key)
            _check(f"{prefix}.{key}", value > 0.0 and math.isfinite(value), "a number > 0", value)
        _check(f"{prefix}.misfit_spread_weight", 0.0 < self.misfit_spread_weight <= 1.0, "a number in (0, 1]",
               self.misfit_spread_weight)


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
class ExperimentalConfig:
    """Plug-ins measured and not adopted (:mod:`episodic_air.experimental`; verdicts in
    ``docs/experimental.md``), each off in the ``paper`` and ``default`` configurations."""

    event_test: EventTest = "eq8"
    """Which test on the RMS error of Eq 8 samples an event: ``eq8`` (the paper: every local maximum)
    or ``robust_peak`` (an Eq 8 peak whose robust score against the recent errors exceeds
    ``threshold``: :class:`episodic_air.experimental.RobustPeak`)."""
    spread_window: int = 50
    """``robust_peak``: ticks of past RMS errors whose median and MAD score the current one."""
    spread_floor: float = 0.002
    """``robust_peak``: lower bound on the error's spread (scaled units), so that a noise-free,
    near-constant error does not turn rounding into events."""
    threshold: float = 8.0
    """``robust_peak``: the score (robust standard deviations above the median) a peak must exceed."""
    open_event: bool = False
    """A run's first reading is an event whatever the event test says (its episode opens with one), so
    that a run is matched and its first behavior chosen at once; with the clock of the ``default`` an
    event comes on the first ticks anyway, with events at places only at the first place."""
    expect_events: bool = False
    """After each matching cycle an event is also due where the matched episodes had their next one
    (:mod:`episodic_air.experimental.expectation`), if no event comes first."""
    twin_sensors: tuple[int, ...] = ()
    """Pairs of sensors that look the same way (a flat list ``a1, b1, a2, b2, ...``; the Pioneer's side
    sonars: :data:`episodic_air.robot.TWIN_SONARS`): the event test reads the nearer of each pair, so a
    dropout on one (no echo: full range) is no jump while its twin still hears the wall, and an opening
    passed counts once both see it. The stored observations are the readings themselves."""

    def validate(self, prefix: str = "experimental") -> None:
        _check(f"{prefix}.event_test", self.event_test in get_args(EventTest), "'eq8' or 'robust_peak'",
               self.event_test)
        _check(f"{prefix}.spread_window", self.spread_window >= 10, "an integer >= 10", self.spread_window)
        _check(f"{prefix}.spread_floor", self.spread_floor > 0.0, "a number > 0", self.spread_floor)
        _check(f"{prefix}.threshold", self.threshold > 0.0 and math.isfinite(self.threshold), "a number > 0",
               self.threshold)
        _check(f"{prefix}.twin_sensors",
               len(self.twin_sensors) % 2 == 0 and all(i >= 0 for i in self.twin_sensors)
               and len(set(self.twin_sensors)) == len(self.twin_sensors),
               "pairs of distinct non-negative sensor indices", self.twin_sensors)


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
    recovery: RecoveryConfig = field(default_factory=RecoveryConfig)
    experimental: ExperimentalConfig = field(default_factory=ExperimentalConfig)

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
    """Our default: the paper plus the departures where the text is fragile.

    * events on the four side sonars (+-90 deg), a running median of 3, a refractory gap of 5 ticks
      and a heartbeat after 5 ticks without an event (Eq 8), so that an episode keeps the paper's
      20-200 events and no stretch of route goes unsampled;
    * epsilon_m = 0 and a d = 0 stay term of weight 2 (Eq 13): no teleporting between look-alike
      doors, and the belief can wait when the robot is slower than the demonstrations; a manoeuvre
      that reports done weighs the belief toward where its runs end in each episode (weight 0.02
      elsewhere, chosen on tuning seeds, never on reported ones: ``docs/tuning/done_weight_seeds100-119.json``);
    * kappa_m = 1 (Eq 13): the behavior that ran is AIR's own choice, made from the belief, so it is not
      weighed as evidence of where the robot is (with kappa_m < 1 a belief behind the demonstrations'
      switch holds there, the behavior it chose agreeing with it; chosen on tuning buildings 0-39 and
      office tuning seeds 100-119: ``docs/tuning/kappa_m/``);
    * the sensor model as the mean per-sensor log-likelihood at temperature 0.1 (Eq 12), each sensor's
      term truncated as by a Gaussian-outlier mixture with w = 0.18 (``likelihood.outlier``), so that a
      few sonars an unseen box blocks, or a swerve turns, cannot outvote the rest (w chosen on
      tuning seeds: ``docs/tuning/outlier.json``);
    * one vote per recalled episode in Eq 20, spread over the next behaviors by belief
      (``selection.rule = "belief"``), so that one episode an event ahead does not decide alone;
    * episodes recalled by their goal's name, not its look (Eq 10), so that look-alike rooms stay
      distinct goals in one memory;
    * the beliefs spread over every event when the start is unknown, the robot is lost, or the
      readings keep fitting another place than the believed one (``recovery``: the start's misfit
      at 2 nats, the misfit CUSUM at drift 1.5 and alarm 6 nats, chosen on tuning buildings 0-39 and
      checked on 40-63: ``docs/tuning/misfit_recovery/``).
    """
    return AIRConfig().with_(
        sampling__sensors=(0, 7, 8, 15),
        sampling__median_window=3,
        sampling__heartbeat_ticks=5,
        sampling__min_gap_ticks=5,
        matching__epsilon_m=0.0,
        matching__stay_weight=2.0,
        matching__kappa_m=1.0,
        matching__done_weight=0.02,
        likelihood__aggregation="mean",
        likelihood__temperature=0.1,
        likelihood__outlier=0.18,
        recollection__key="name",
        selection__rule="belief",
        recovery__spread_unknown_start=True,
        recovery__start_misfit_nats=2.0,
        recovery__relocalise_when_lost=True,
        recovery__relocalise_on_misfit=True,
    )


def salient_events_config() -> AIRConfig:
    """The default with events only where the world changes (experimental plug-ins, not adopted).

    The noise-adaptive ``robust_peak`` event test (an Eq 8 peak more than 3 robust standard
    deviations above the median of the last 50 errors, :class:`episodic_air.experimental.RobustPeak`),
    no heartbeat, a run's first reading an event (``experimental.open_event``) and an event due where
    the matched episodes had their next one (``experimental.expect_events``,
    :mod:`episodic_air.experimental.expectation`). Its measured verdict is in ``docs/experimental.md``.
    """
    return default_config().with_(experimental__event_test="robust_peak", experimental__threshold=3.0,
                                  experimental__open_event=True, experimental__expect_events=True,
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


MOVED_KEYS = {
    "matching.aggregation": "likelihood.aggregation",
    "matching.temperature": "likelihood.temperature",
    "matching.outlier": "likelihood.outlier",
    "sampling.detector": "experimental.event_test",
    "sampling.spread_window": "experimental.spread_window",
    "sampling.spread_floor": "experimental.spread_floor",
    "sampling.threshold": "experimental.threshold",
}
"""Keys that now live elsewhere: a file that uses the old one is refused with an error naming the new one."""

RETIRED_KEYS = frozenset({
    "sampling.rms_floor", "sampling.cusum_drift", "sampling.anticipate", "sampling.predict_ticks",
    "recollection.reached_only", "matching.duration_sigma", "matching.duration_offset", "matching.duration_floor",
    "matching.duration_stay", "matching.elapsed_sigma", "matching.elapsed_floor",
    "matching.relocalise", "matching.relocalise_nats", "matching.relocalise_patience", "selection.combine",
    "recovery.redraw_share",
})
"""Keys of departures that were measured, not adopted and removed (docs/experimental.md)."""


def _build(cls: Any, data: Any, prefix: str) -> Any:
    _check(prefix or "<root>", isinstance(data, dict), "a table", data)
    hints = get_type_hints(cls)
    names = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - names)
    for name in unknown:
        full = f"{prefix}.{name}" if prefix else str(name)
        if full in MOVED_KEYS:
            raise ConfigError(f"config key '{full}': moved, write it as '{MOVED_KEYS[full]}'")
        if full in RETIRED_KEYS:
            raise ConfigError(f"config key '{full}': removed (measured, not adopted; see docs/experimental.md)")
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


def _overlaid(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``base`` (tuples read as TOML lists) with ``over``'s keys written over it, table by table."""
    out: dict[str, Any] = {k: _overlaid(v, {}) if isinstance(v, dict) else list(v) if isinstance(v, tuple) else v
                           for k, v in base.items()}
    for k, v in over.items():
        old = out.get(k)
        out[k] = _overlaid(old, v) if isinstance(v, dict) and isinstance(old, dict) else v
    return out


def config_from_dict(data: dict[str, Any]) -> AIRConfig:
    """Build a validated :class:`AIRConfig` from nested dicts: missing keys take the paper's values, or
    those of the preset a top-level ``preset`` key names (``preset = "default"``: the default plus the
    file's keys)."""
    if "preset" in data:
        name = data["preset"]
        _check("preset", isinstance(name, str) and name in PRESETS, " or ".join(repr(k) for k in PRESETS), name)
        data = _overlaid(config_to_dict(PRESETS[name]()), {k: v for k, v in data.items() if k != "preset"})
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
