"""The task of one leg (dm_control's Task/Environment split): where it starts, where it ends, when.

A :class:`Task` is the one home of "arrived": the robot's centre is inside the goal room at least
``goal_depth`` m from its walls (1 m by default: the whole hull past the door and well inside). The
Gymnasium environment, the leg runner (:mod:`episodic_air.episodes`), the demonstrator and every
controller of ``evaluate`` ask the task, never their own rule. Only the environment side reads
ground truth; a controller is told when its leg ends.

A task is built from a route (its start and goal rooms), from a pose (``run --start``, a kidnapped
start) or as one leg of an errand (starting wherever the last leg ended: ``start=None``).
"""

from __future__ import annotations

from dataclasses import dataclass

from episodic_air.errors import EpisodicAirError
from episodic_air.robot import ticks_in
from episodic_air.world.office_map import OfficeMap, Room
from episodic_air.world.simulation import GroundTruth, Pose

__all__ = ["DEFAULT_GOAL_DEPTH_M", "DEFAULT_TIME_LIMIT_S", "Task", "TaskError", "room_goal_name"]

DEFAULT_GOAL_DEPTH_M = 1.0
"""How far inside the goal room's walls the robot's centre must be to have arrived (m)."""
DEFAULT_TIME_LIMIT_S = 300.0
"""Simulated seconds a leg may take before it is given up."""


class TaskError(EpisodicAirError):
    """A task names a room the map does not have, or a bad limit; the message says which."""


@dataclass(frozen=True)
class Task:
    """One leg: from ``start`` (a pose; ``None`` = wherever the robot is) to ``goal_room``."""

    office_map: OfficeMap
    goal_room: int
    start: Pose | None
    start_room: int | None = None
    time_limit_s: float = DEFAULT_TIME_LIMIT_S
    goal_depth: float = DEFAULT_GOAL_DEPTH_M
    reward_on_arrival: float = 1.0

    def __post_init__(self) -> None:
        rooms = self.office_map.rooms
        known = ", ".join(str(n) for n in sorted(rooms))
        for key, room in (("goal room", self.goal_room), ("start room", self.start_room)):
            if room is not None and room not in rooms:
                raise TaskError(f"{key} {room} is not on map '{self.office_map.name}' (rooms: {known})")
        if not self.time_limit_s > 0:
            raise TaskError(f"time limit: expected a number of seconds > 0, got {self.time_limit_s!r}")
        if not self.goal_depth >= 0:
            raise TaskError(f"goal depth: expected a number of metres >= 0, got {self.goal_depth!r}")

    @property
    def goal(self) -> Room:
        """The goal room."""
        return self.office_map.rooms[self.goal_room]

    @property
    def goal_name(self) -> str:
        """The goal's name as episodes store it (``"room<N>"``)."""
        return room_goal_name(self.goal_room)

    def arrived(self, truth: GroundTruth) -> bool:
        """The robot's centre is inside the goal room, at least ``goal_depth`` m from its walls."""
        return self.goal.contains(truth.x, truth.y, margin=self.goal_depth)

    def reward(self, truth: GroundTruth) -> float:
        """The reward "upon arriving" (Section IV.C): ``reward_on_arrival`` there, 0 elsewhere."""
        return self.reward_on_arrival if self.arrived(truth) else 0.0

    @property
    def ticks(self) -> int:
        """Control ticks the time limit allows."""
        return ticks_in(self.time_limit_s)


def room_goal_name(room: int) -> str:
    """The name under which a room's goal is stored and recalled."""
    return f"room{room}"
