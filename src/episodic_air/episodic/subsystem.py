"""The episodic subsystem: one cycle of Figure 1, read top to bottom in :meth:`EpisodicSubsystem.step`.

    goal (Eq 21) -> event sampling (Eq 6-8) -> [no event: keep the current behavior]
    -> reward (Eq 22-23) and the event appended to the open episode
    -> episode recollection (Eq 9-10) -> event matching (Eq 11-17) -> behavior selection (Eq 18-20)

Episodes (Eq 1): one opens when the robot starts pursuing a goal; it closes when the goal changes,
is reached (``goal_reached=True``, or the goal similarity passes ``goals.theta_goal``), or the
caller gives up (:meth:`close_episode`). A closed episode is appended to the memory atomically.
The open episode is never recalled; only closed ones are. A recalled episode has one shape, a
:class:`~episodic_air.episodic.matching.Chain` (views of its readings, behaviors and rewards in the
memory), read by matching and selection alike.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from episodic_air.config import AIRConfig
from episodic_air.episodic.conditioning import condition_on_end
from episodic_air.episodic.goals import Goal, GoalRegistry, Motivation, RewardFunction, choose_goal, drive_motivation
from episodic_air.episodic.likelihood import sigma_vector, similarity
from episodic_air.episodic.matching import Chain, EventMatcher, Match
from episodic_air.episodic.recollection import Recollector
from episodic_air.episodic.recovery import Recovery
from episodic_air.episodic.sampling import EventSampler, EventTest, SampledObservation
from episodic_air.episodic.selection import Selection, UtilityCache, select_behavior, select_by_belief
from episodic_air.errors import EpisodicAirError
from episodic_air.memory import Episode, EpisodicMemory

__all__ = ["Choice", "Decision", "EpisodicSubsystem", "ObservationError"]

FloatArray = NDArray[np.float64]

Expectation = Callable[[list[Match], dict[int, NDArray[np.int64] | None], int], int | None]
"""After a matching cycle: (its matches, each recalled episode's event ticks, the event's tick) -> the tick
the next event is due, or None (:func:`~episodic_air.experimental.expectation.next_event_tick`)."""

Choice = Callable[[Selection, bool], int]
"""A caller's rule for the behavior to run after a matching cycle: (Eq 19-20's selection, were the
beliefs spread this cycle) -> the behavior id (:class:`~episodic_air.policy.AIRPolicy` has one)."""


def expectation_for(config: AIRConfig) -> Expectation | None:
    """The experimental expected-event rule if ``experimental.expect_events`` (imported only then), else None."""
    if not config.experimental.expect_events:
        return None
    from episodic_air.experimental import expectation

    return expectation(config.experimental)


def event_test_for(config: AIRConfig) -> EventTest | None:
    """The event test the configuration names: None for Eq 8's own (``experimental.event_test = "eq8"``);
    an experimental plug-in otherwise, imported only then (:mod:`episodic_air.experimental` stays off the
    core's imports)."""
    if config.experimental.event_test == "eq8":
        return None
    from episodic_air.experimental import event_test

    return event_test(config.experimental)


class ObservationError(EpisodicAirError):
    """An observation handed to the subsystem is malformed; the message says how."""


@dataclass(frozen=True)
class Decision:
    """What one call of :meth:`EpisodicSubsystem.step` decided."""

    behavior: int
    goal: str
    event: SampledObservation | None = None
    reward: float = 0.0
    recalled: list[int] = field(default_factory=list)
    matches: list[Match] = field(default_factory=list)
    selection: Selection | None = None
    closed_episode: int | None = None  # id of the episode stored by this step, if any
    relocalised: bool = False  # the beliefs were spread this step (recovery: lost, or an unknown start)


@dataclass
class _OpenEpisode:
    goal: Goal
    observations: list[FloatArray] = field(default_factory=list)
    behaviors: list[int] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    ticks: list[int] = field(default_factory=list)  # each event's tick since the episode opened


class EpisodicSubsystem:
    """AIR's deliberative layer over an :class:`EpisodicMemory` (Figure 1).

    Parameters
    ----------
    config: the constants of Eq 6-23.
    memory: where closed episodes go and where recollection looks.
    goals: the goal set G; ``mu`` (the internal state of Eq 21) picks among them.
    innate: the innate rewarding states Omega of Eq 22 (one per ``reward.kappa_omega``).
    """

    def __init__(
        self,
        config: AIRConfig,
        memory: EpisodicMemory,
        goals: GoalRegistry,
        *,
        mu: dict[str, float] | None = None,
        motivation: Motivation = drive_motivation,
        innate: tuple[ArrayLike, ...] = (),
    ) -> None:
        if goals.m != memory.m:
            raise ValueError(f"goals have m={goals.m} readings but the memory stores m={memory.m}")
        self.config = config
        self.memory = memory
        self.goals = goals
        self.m = memory.m
        self.mu: dict[str, float] = dict(mu or {})
        self.motivation = motivation
        self.sigma = sigma_vector(config.likelihood.sigma, self.m)
        self._inv_sigma = 1.0 / self.sigma
        # The event test is Eq 8's unless an experimental plug-in replaces it (experimental.event_test).
        self.sampler = EventSampler(config.sampling, self.m, event_test_for(config),
                                    open_event=config.experimental.open_event,
                                    twins=config.experimental.twin_sensors)
        self.expectation = expectation_for(config)  # None unless experimental.expect_events
        self.matcher = EventMatcher.from_config(config, self.sigma)
        self.recovery = Recovery(config.recovery, config.likelihood, self.sigma)  # off in the paper
        self.utilities = UtilityCache(config.matching, config.selection.utility_window)
        self.reward_fn = RewardFunction(config.reward, self.sigma, innate)
        # Eq 22's terms with a weight of 0 add exactly 0: with every weight 0, neither the reward nor
        # Eq 23's predictions are computed.
        self._rewarded = self.reward_fn.weighted
        self._predicts = bool(config.reward.kappa_o)
        self.behavior = config.selection.fallback  # the behavior currently selected
        self._open: _OpenEpisode | None = None
        self._prev_behavior: int | None = None  # b_{t-1}, stored with the sampled o_{t-1}
        self._predicted: list[FloatArray] = []  # o''_[E] for E in Gamma+(b') (Eq 23)
        # Recalled episode id -> its views in the memory, made once per recall (episodes are
        # immutable) instead of once per cycle.
        self.recalled_episodes: dict[int, Chain] = {}
        self._recalled_ticks: dict[int, NDArray[np.int64] | None] = {}  # each recalled episode's event ticks
        self.recollector = Recollector(config.recollection, self._inv_sigma)
        self._recalled_key: tuple[int, bytes] | None = None
        self._recalled: list[int] = []

    # ------------------------------------------------------------ the cycle (Figure 1)

    def step(
        self,
        observation: ArrayLike,
        executed_behavior: int,
        *,
        goal_reached: bool = False,
        force_event: bool = False,
        done_behavior: int | None = None,
        select: bool = True,
        choose: Choice | None = None,
    ) -> Decision:
        """One control cycle. ``executed_behavior`` is the behavior that ran during this tick.

        ``select=False`` records without matching (a demonstration: the operator decides).
        ``force_event`` samples the previous observation whatever Eq 8 says (e.g. at an
        operator's switch). ``done_behavior``: the manoeuvre that has just reported done (its
        trigger fired), evidence of where the robot is (``matching.done_weight``,
        :func:`~episodic_air.episodic.conditioning.condition_on_end`). ``choose``: the caller's rule
        from the selection to the behavior run from here (default: Eq 20's argmax). ``goal_reached``
        closes the episode with this observation as its last, rewarded event.
        """
        o = self._validated(observation)
        b_exec = self._validated_behavior(executed_behavior)

        goal = self._goal(o)  # Eq 21 (may close the episode of a goal given up)
        closed: int | None = None
        sampled = self.sampler.update(o, force=force_event)  # Eq 6-8
        event_behavior = self._prev_behavior if self._prev_behavior is not None else b_exec
        self._prev_behavior = b_exec
        theta_goal = self.config.goals.theta_goal
        # A similarity never exceeds 1: with theta_goal > 1 only the caller can say "reached".
        reached = goal_reached or (theta_goal <= 1.0 and float(similarity(goal.vector, o, self.sigma)) >= theta_goal)
        if sampled is None and not reached:
            return Decision(self.behavior, goal.name)  # no new event: keep executing

        reward = 0.0
        if sampled is not None:
            reward = self._reward(goal, sampled.observation)  # Eq 22-23
            self._append(sampled.observation, event_behavior, reward, sampled.tick)
        if reached:
            # The arrival is the last event, rewarded (the paper's reward "upon arriving").
            reward = self._reward(goal, o) + self.config.goals.goal_reward
            self._append(o, b_exec, reward, self.sampler.tick)
            closed = self.close_episode(reached=True)
            return Decision(self.behavior, goal.name, sampled, reward, closed_episode=closed)
        if not select:
            return Decision(self.behavior, goal.name, sampled, reward)

        assert sampled is not None  # every other path has returned above
        recalled = self._recollect(goal)  # Eq 9-10
        executed = event_behavior  # b_tau: what ran up to this event
        spread = self.recovery.before_update(self.matcher, self.recalled_episodes, sampled.observation, executed)
        matches = self.matcher.update(sampled.observation, executed)  # Eq 11-17
        if self.recovery.lost(self.matcher, matches):  # every belief at its episode's end: spread, match again
            matches = self.matcher.update(sampled.observation, executed)
            spread = True
        weight = self.config.matching.done_weight
        if done_behavior is not None and weight < 1.0:  # departure: where the manoeuvre's trigger fired
            matches = condition_on_end(self.matcher, done_behavior, weight)
        selection = self._select(matches)  # Eq 18-20
        self.behavior = selection.behavior if choose is None else choose(selection, spread)
        if self.expectation is not None:  # experimental: an event due where the matched episodes had their next
            self.sampler.expect(self.expectation(matches, self._recalled_ticks, sampled.tick))
        return Decision(self.behavior, goal.name, sampled, reward, recalled, matches, selection, relocalised=spread)

    def record(
        self,
        observations: ArrayLike,
        behaviors: ArrayLike,
        *,
        reached: bool,
        switched: ArrayLike | None = None,
        on_step: Callable[[Decision], None] | None = None,
    ) -> int | None:
        """Record a whole demonstration, tick by tick, as :meth:`step` with ``select=False`` would live.

        Row t is the reading of tick t and the behavior executed from it; ``switched[t]`` (an
        operator's switch) forces an event there. With ``reached`` the last row is the arrival: the
        episode's last, rewarded event; otherwise the episode is closed as given up. ``on_step``
        sees every :class:`Decision`. Returns the stored episode's id. The one home of "replaying a
        demonstration into memory": :meth:`AIRAgent.remember` and the log importer use it.
        """
        obs = np.asarray(observations, dtype=np.float64)
        beh = np.asarray(behaviors)
        sw = np.zeros(beh.shape[0], dtype=bool) if switched is None else np.asarray(switched, dtype=bool)
        if obs.ndim != 2 or beh.shape != (obs.shape[0],) or sw.shape != beh.shape:
            raise ObservationError(f"record: expected (T, m) readings, (T,) behaviors and (T,) switches, got "
                                   f"{obs.shape}, {beh.shape} and {sw.shape}")
        closed: int | None = None
        for t in range(obs.shape[0]):
            arrival = reached and t == obs.shape[0] - 1
            d = self.step(obs[t], int(beh[t]), goal_reached=arrival, force_event=bool(sw[t]), select=False)
            closed = d.closed_episode if d.closed_episode is not None else closed
            if on_step is not None:
                on_step(d)
        if not reached:
            closed = self.close_episode(reached=False)
        return closed

    # ------------------------------------------------------------ legs

    def begin_leg(self, goal: str, behavior: int | None = None) -> None:
        """A leg toward ``goal``: its drive becomes the only one in mu (Eq 21; the others are satisfied),
        and ``behavior`` (default: the fallback) the one held until the first choice."""
        if goal not in self.goals:
            raise ValueError(f"goal '{goal}' is not one of the goals ({', '.join(self.goals.names())})")
        self.mu = {goal: 1.0}
        self.behavior = self.config.selection.fallback if behavior is None else self._validated_behavior(behavior)

    def arrive(self, observation: ArrayLike, executed_behavior: int) -> Decision:
        """The goal is reached at ``observation``: the episode's last, rewarded event closes it; the next
        leg sets out from here, where its episodes set out from (recovery: its start is known)."""
        d = self.step(observation, executed_behavior, goal_reached=True)
        self.recovery.know_start()
        return d

    def give_up(self) -> int | None:
        """The leg ends short of its goal: the episode is closed unreached (its id, if stored), and the
        next leg starts wherever this one stopped (recovery: its start is unknown)."""
        closed = self.close_episode(reached=False)
        self.recovery.forget_start()
        return closed

    @property
    def spreads(self) -> int:
        """How often the beliefs were spread (recovery: lost, or an unknown start) since construction."""
        return self.recovery.spreads

    @property
    def matching_s(self) -> float:
        """Seconds the last matching cycle took (sensor and motion model)."""
        return self.matcher.last_sensor_s + self.matcher.last_motion_s

    def beliefs(self) -> dict[int, FloatArray]:
        """Each recalled episode's belief over (virtual event 0, e_1..e_n), by episode id (copies)."""
        m = self.matcher
        return {eid: m.belief(i) for i, eid in enumerate(m.episode_ids)}

    # ------------------------------------------------------------ steps

    def _reward(self, goal: Goal, observation: FloatArray) -> float:
        """r of Eq 22 at ``observation`` (0 without computing anything when every weight is 0)."""
        return self.reward_fn(goal, observation, self._predicted) if self._rewarded else 0.0

    def _goal(self, o: FloatArray) -> Goal:
        goal = choose_goal(self.goals, o, self.mu, self.motivation)
        if self._open is not None and self._open.goal.name != goal.name:
            self.close_episode(reached=False)  # a new goal: the old episode ends
        if self._open is None:
            self._open = _OpenEpisode(goal)
            self.sampler.reset()
            self.matcher.reset()
            self.recovery.reset()
            self._predicted = []
        return goal

    def _recollect(self, goal: Goal) -> list[int]:
        mem = self.memory
        positions = self.recollector(goal.vector, mem.goals, goal.name, mem.goal_names_since)
        key = (mem.version, positions.tobytes())
        if key == self._recalled_key:  # same memory, same M_rel: the matcher already tracks it
            return self._recalled
        chains = []
        observations, rewards, behaviors = mem.observations, mem.rewards, mem.behaviors
        for p in positions:
            sl = mem.episode_slice(int(p))
            chains.append(Chain(int(mem.episode_ids[p]), observations[sl], behaviors[sl], rewards[sl]))
        if self.expectation is not None:  # only the expected-event rule reads the events' ticks
            self._recalled_ticks = {int(mem.episode_ids[p]): mem.episode(int(p)).ticks for p in positions}
        self.recalled_episodes = {c.episode_id: c for c in chains}
        self.matcher.track(chains)
        self._recalled_key, self._recalled = key, [c.episode_id for c in chains]
        return self._recalled

    def _select(self, matches: list[Match]) -> Selection:
        episodes = self.recalled_episodes
        if self.config.selection.rule == "belief":  # departure: one vote per matched episode, spread by belief
            selection = select_by_belief(matches, self.beliefs(), episodes, self.utilities, self.config.selection)
        else:
            selection = select_behavior(matches, episodes, self.utilities, self.config.selection)  # Eq 18-20
        if not self._predicts:  # kappa_o = 0: Eq 23's predictions weigh nothing
            return selection
        # Eq 23: remember o''_[E] for the episodes that back the chosen behavior.
        event = {m.episode_id: m.event for m in matches}
        support = selection.support.get(selection.behavior, [])
        self._predicted = [episodes[eid].observations[event[eid] + 1] for eid in support
                           if event[eid] + 1 < episodes[eid].behaviors.shape[0]]
        return selection

    # ------------------------------------------------------------ episodes

    def _append(self, o: FloatArray, b: int, r: float, tick: int) -> None:
        """Add the event {o, b, r} (Eq 2) of control tick ``tick`` (counted from the episode's start:
        the sampler is reset when an episode opens) to the open episode."""
        assert self._open is not None
        self._open.observations.append(np.array(o, dtype=np.float64))
        self._open.behaviors.append(int(b))
        self._open.rewards.append(float(r))
        self._open.ticks.append(int(tick))

    @property
    def open_events(self) -> int:
        """Events recorded so far in the open episode."""
        return 0 if self._open is None else len(self._open.behaviors)

    def close_episode(self, *, reached: bool = False, store: bool = True) -> int | None:
        """End the open episode; store it (atomically) if it has events. Returns its id."""
        ep, self._open = self._open, None
        self._prev_behavior = None
        self.sampler.reset()
        self.matcher.reset()
        self.recovery.reset()
        if ep is None or not ep.behaviors or not store:
            return None
        episode = Episode(
            observations=np.stack(ep.observations),
            behaviors=np.asarray(ep.behaviors, dtype=np.int32),
            rewards=np.asarray(ep.rewards, dtype=np.float64),
            goal=ep.goal.vector,
            goal_name=ep.goal.name,
            reached=reached,
            ticks=np.asarray(ep.ticks, dtype=np.int64),
        )
        return self.memory.append_episode(episode)

    # ------------------------------------------------------------ validation

    def _validated(self, observation: ArrayLike) -> FloatArray:
        o = np.asarray(observation, dtype=np.float64)
        if o.shape != (self.m,):
            raise ObservationError(f"observation: expected {self.m} readings, got shape {o.shape}")
        bad = np.flatnonzero(~np.isfinite(o))
        if bad.size:
            raise ObservationError(f"observation: reading {int(bad[0])} is {o[bad[0]]}, expected a finite number")
        return o

    @staticmethod
    def _validated_behavior(b: int) -> int:
        if isinstance(b, bool) or not isinstance(b, int | np.integer) or b < 0:
            raise ObservationError(f"executed_behavior: expected a behavior id >= 0, got {b!r}")
        return int(b)
