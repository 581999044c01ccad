"""AIR: the episodic subsystem over the behavior subsystem, as a controller of the Pioneer.

:class:`AIRAgent` holds one memory and one goal per room of the map (Eq 5: the noise-free
readings at the room's centre, named ``room<N>``). It is a :class:`~episodic_air.controller.Controller`:
``begin(goal)`` moves the internal state mu of Eq 21 to that goal (one drive per goal; reaching a
goal satisfies its drive), ``act(readings)`` runs one cycle of Figure 1, ``end(...)`` closes the
leg's episode. It sees only the readings; the leg runner (:mod:`episodic_air.episodes`) reads ground
truth and says when the goal is reached. :meth:`AIRAgent.remember` feeds it a demonstration recorded while
the demonstrator (the paper's operator) switches the behaviors. Every run, demonstration or AIR's
own, becomes an episode in memory.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from episodic_air.agent_config import air_config_for_pioneer, behavior_table, with_fallback_behavior
from episodic_air.behavior.status import Status
from episodic_air.behavior.subsystem import BehaviorLibrary, BehaviorSubsystem, default_library
from episodic_air.config import AIRConfig
from episodic_air.controller import Demonstration
from episodic_air.demonstration import demonstrate_leg
from episodic_air.episodes import LegLog, RunRecord, run_leg
from episodic_air.episodic.goals import Goal, GoalRegistry
from episodic_air.episodic.subsystem import Decision, EpisodicSubsystem
from episodic_air.leg_world import Simulation
from episodic_air.memory import EpisodicMemory
from episodic_air.policy import AIRPolicy, NextChoice, choose_next
from episodic_air.robot import OBS_DIM
from episodic_air.routes import Route
from episodic_air.task import DEFAULT_TIME_LIMIT_S, Task, room_goal_name
from episodic_air.world.maps import OfficeMap
from episodic_air.world.simulation import OfficeSimulation

__all__ = ["AIRAgent", "NextChoice", "RunRecord", "Simulation", "choose_next", "goal_for_room", "room_goals"]

FloatArray = NDArray[np.float64]


def room_goals(office_map: OfficeMap, rooms: list[int] | None = None) -> list[Goal]:
    """The perceptual goal state of each room (Eq 5; default: all): noise-free readings at its centre."""
    sim = OfficeSimulation(office_map, seed=0)
    chosen = sorted(office_map.rooms) if rooms is None else rooms
    return [Goal(room_goal_name(n), sim.reset((office_map.rooms[n].center[0], office_map.rooms[n].center[1], 0.0)))
            for n in chosen]


def goal_for_room(office_map: OfficeMap, room: int) -> Goal:
    """The perceptual goal state of one room (Eq 5)."""
    return room_goals(office_map, [room])[0]


class AIRAgent:
    """AIR over one memory: a controller for every leg (see the module doc)."""

    def __init__(
        self,
        memory: EpisodicMemory,
        office_map: OfficeMap,
        goal_room: int | None = None,
        config: AIRConfig | None = None,
        library: BehaviorLibrary | None = None,
        fallback: str = "wander",
    ) -> None:
        if memory.m != OBS_DIM:
            raise ValueError(f"memory stores m={memory.m} readings; the Pioneer gives {OBS_DIM}")
        if goal_room is not None and goal_room not in office_map.rooms:
            known = ", ".join(str(n) for n in sorted(office_map.rooms))
            raise ValueError(f"goal room {goal_room} is not on map '{office_map.name}' (rooms: {known})")
        cfg = air_config_for_pioneer(config)  # before anything is registered in the memory
        self.library = library or default_library()
        self.ids, self.by_id = behavior_table(memory, self.library)
        cfg = with_fallback_behavior(cfg, self.ids, fallback)
        assert cfg.selection.fallback_behavior is not None
        self.fallback_id: int = cfg.selection.fallback_behavior
        self.goals = GoalRegistry(OBS_DIM, room_goals(office_map))
        first = room_goal_name(goal_room if goal_room is not None else min(office_map.rooms))
        self.episodic = EpisodicSubsystem(cfg, memory, self.goals, mu={first: 1.0})
        self.policy = AIRPolicy(self.episodic, self.by_id, self.fallback_id)
        self.behavior = BehaviorSubsystem()
        self.map = office_map
        self.goal_room = goal_room
        self.log = LegLog(relocalisations=0)
        self._tick = 0
        self._spreads_at_begin = 0

    @property
    def goal(self) -> Goal:
        """The goal the internal state mu currently favours (Eq 21)."""
        return self.goals[max(self.episodic.mu, key=lambda g: self.episodic.mu[g])]

    # ------------------------------------------------------------ the Controller protocol

    def begin(self, goal: str) -> None:
        """A leg toward ``goal``: its drive becomes the strongest in mu (Eq 21); the others are satisfied."""
        if goal not in self.goals:
            raise ValueError(f"goal '{goal}' is not one of the map's rooms ({', '.join(self.goals.names())})")
        self.policy.begin(goal)  # the last leg's choice does not carry into this one
        self.log = LegLog(relocalisations=0)
        self._spreads_at_begin = self.episodic.spreads
        self._tick = 0

    def act(self, observation: FloatArray, status: Status = Status.RUNNING) -> int:
        """One cycle of Figure 1 on this tick's readings (:meth:`AIRPolicy.step <episodic_air.policy.AIRPolicy.step>`);
        the behavior to run until the next.

        ``status`` is the reactive layer's report on the behavior that ran up to this reading. A
        manoeuvre that is still running is not cut short at an ordinary event: the beliefs are
        updated (Eq 11-17) but the manoeuvre goes on, unless the cycle is surprised (no recalled
        episode backs any behavior, Eq 15-17, or the beliefs were spread: recovery). When a
        manoeuvre ends (done or failed) an event is sampled there, as the operator's switch at the
        same trigger forced one in the demonstrations, and the next behavior is chosen; a manoeuvre
        just done is not chosen again, there nor at the next matching cycle.
        """
        self.log.executed.append(self.policy.behavior)
        d = self.policy.step(observation, status)
        if d.matches:
            self.log.matching_s.append(self.episodic.matching_s)
        self._note(d)
        return d.behavior

    def end(self, reached: bool, observation: FloatArray | None = None) -> None:
        """Close the leg's episode; on arrival ``observation`` is its last, rewarded event."""
        if reached and observation is not None:
            self.log.executed.append(self.policy.behavior)
            self._note(self.policy.arrive(observation))
        else:
            self.log.episode_id = self.policy.give_up()

    def _note(self, d: Decision) -> None:
        self.log.relocalisations = self.episodic.spreads - self._spreads_at_begin
        if d.event is not None or d.closed_episode is not None:
            self.log.decisions.append((self._tick, d))
            self.log.beliefs.append(self.episodic.beliefs() if d.matches else {})
        if d.event is not None:
            self.log.events += 1
            self.log.event_ticks.append(self._tick)
        if d.closed_episode is not None:
            self.log.events += 1  # the arrival itself is the episode's last, rewarded event
            self.log.episode_id = d.closed_episode
        self._tick += 1

    # ------------------------------------------------------------ learning from a demonstration

    def remember(self, demonstration: Demonstration) -> LegLog:
        """Feed a recorded demonstration to the episodic subsystem tick by tick (``select=False``).

        The same calls, in the same order, as if AIR had recorded it live: each tick's readings
        with the operator's behavior (an operator's switch forces an event), the arrival tick as
        the episode's last, rewarded event. Returns the leg's log (events, the stored episode).
        """
        self.begin(demonstration.goal)
        self.log.executed = [int(b) for b in demonstration.behaviors]
        closed = self.episodic.record(demonstration.observations, demonstration.behaviors,
                                      reached=demonstration.reached, switched=demonstration.switched,
                                      on_step=self._note)
        self.log.episode_id = closed
        return self.log

    # ------------------------------------------------------------ whole runs

    def demonstrate(self, sim: Simulation, route: Route, pose: tuple[float, float, float] | None,
                    time_limit_s: float = DEFAULT_TIME_LIMIT_S) -> RunRecord:
        """One training run along ``route`` from ``pose`` (``None``: from where the robot is)."""
        # the operator's run through a behavior subsystem of its own, then remembered as recorded
        rec = demonstrate_leg(sim, route, self.map, pose, self.ids, self.by_id, time_limit_s)
        assert rec.demonstration is not None
        rec.log = self.remember(rec.demonstration)
        return rec

    def drive(self, sim: Simulation, pose: tuple[float, float, float] | None,
              time_limit_s: float = DEFAULT_TIME_LIMIT_S, goal_room: int | None = None) -> RunRecord:
        """AIR drives on its own to ``goal_room`` (default: the agent's) from the readings alone."""
        room = goal_room if goal_room is not None else self.goal_room
        if room is None:
            raise ValueError("drive: no goal room given")
        return run_leg(sim, Task(self.map, room, pose, None, time_limit_s), self, self.behavior, self.by_id)

