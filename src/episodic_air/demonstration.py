"""Demonstrations: the paper's "manual instantiation" of motor schemata along a route.

The :class:`Demonstrator` plays the operator watching the robot along a :class:`~episodic_air.routes.Route`
(data: the legs, each a behavior and the ground-truth condition that ends it, see
:mod:`episodic_air.routes`): ground truth decides only **when** to switch; what drives the robot is
always the behavior, which sees only the readings. Arrival in the goal room is rewarded.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from episodic_air.behavior.status import Status
from episodic_air.behavior.subsystem import Behavior, BehaviorSubsystem
from episodic_air.controller import Demonstration
from episodic_air.episodes import RunRecord, run_leg
from episodic_air.leg_world import Simulation
from episodic_air.routes import Route, check_on_map
from episodic_air.task import DEFAULT_TIME_LIMIT_S, Task
from episodic_air.world.maps import OfficeMap
from episodic_air.world.simulation import GroundTruth

__all__ = ["Demonstrator", "Operator", "demonstrate_leg"]


class Demonstrator:
    """Switches the route's behaviors by ground truth, like an operator watching the robot."""

    def __init__(self, route: Route, office_map: OfficeMap) -> None:
        check_on_map(route, office_map)  # raises RouteError naming the route
        self.route = route
        self.map = office_map
        self.leg = 0

    def reset(self) -> None:
        self.leg = 0

    def arrived(self, truth: GroundTruth) -> bool:
        """The route's task says the robot has arrived (inside the goal room by ``goal_depth``)."""
        return Task(self.map, self.route.goal_room, None, goal_depth=self.route.goal_depth).arrived(truth)

    def _holds(self, key: str, value: Any, truth: GroundTruth, until: dict[str, Any], status: Status) -> bool:
        if key == "done":
            return (status is Status.DONE) == bool(value)
        if key == "in_hallway":
            return self.map.in_hallway(truth.x, truth.y) == bool(value)
        if key == "beyond_door":
            door = self.map.door_of(self.route.start_room)
            nx, ny = door.normal  # outward, into the hallway
            return (truth.x - door.center[0]) * nx + (truth.y - door.center[1]) * ny >= float(value)
        if key == "in_room":
            margin = self.route.goal_depth if value == self.route.goal_room else 0.3
            return self.map.rooms[int(value)].contains(truth.x, truth.y, margin=margin)
        if key == "heading_deg":
            tol = math.radians(float(until.get("tol_deg", 15.0)))
            err = (truth.yaw - math.radians(float(value)) + math.pi) % (2 * math.pi) - math.pi
            return abs(err) <= tol
        if key == "tol_deg":
            return True
        coord = truth.x if key[0] == "x" else truth.y
        return coord < value if key.endswith("below") else coord > value

    def behavior(self, truth: GroundTruth, status: Status = Status.RUNNING) -> tuple[str, bool]:
        """The behavior to run now, and whether the operator just switched to it. ``status`` is the
        reactive layer's report on the behavior that ran up to now (the current leg's)."""
        switched = False
        while self.leg < len(self.route.legs) - 1:
            leg = self.route.legs[self.leg]
            until = dict(leg.until)
            if all(self._holds(k, v, truth, until, status) for k, v in leg.until):
                self.leg += 1
                switched = True
                status = Status.RUNNING  # the report was on the leg just ended, not on the next one
            else:
                break
        return self.route.legs[self.leg].behavior, switched


class Operator:
    """The demonstrator as a controller: it switches by ground truth and records every tick.

    ``truth`` is the operator's view of the world (ground truth, as in the paper's manual
    training); ``ids`` maps behavior names to the memory's behavior ids. After the leg,
    :meth:`demonstration` is the tick-by-tick record every learner (AIR, the peers) is taught from.
    """

    def __init__(self, demonstrator: Demonstrator, truth: Callable[[], GroundTruth], ids: Mapping[str, int]) -> None:
        self.demonstrator = demonstrator
        self.truth = truth
        self.ids = ids
        self.goal = ""
        self.reached = False
        self._rows: list[tuple[NDArray[np.float64], int, bool]] = []

    def begin(self, goal: str) -> None:
        self.goal, self.reached, self._rows = goal, False, []
        self.demonstrator.reset()

    def _choose(self, observation: NDArray[np.float64], status: Status = Status.RUNNING) -> int:
        name, switched = self.demonstrator.behavior(self.truth(), status)
        self._rows.append((np.array(observation, dtype=np.float64), self.ids[name], switched))
        return self.ids[name]

    def act(self, observation: NDArray[np.float64], status: Status = Status.RUNNING) -> int:
        return self._choose(observation, status)

    def end(self, reached: bool, observation: NDArray[np.float64] | None = None) -> None:
        self.reached = reached and observation is not None
        if self.reached:
            assert observation is not None
            self._choose(observation)

    def demonstration(self) -> Demonstration:
        """What this leg taught (see :class:`~episodic_air.controller.Demonstration`)."""
        m = self._rows[0][0].shape[0] if self._rows else 0
        obs = np.stack([r[0] for r in self._rows]) if self._rows else np.zeros((0, m))
        return Demonstration(self.goal, obs, np.array([r[1] for r in self._rows], dtype=np.int32), self.reached,
                             np.array([r[2] for r in self._rows], dtype=bool))


def demonstrate_leg(
    sim: Simulation,
    route: Route,
    office_map: OfficeMap,
    pose: tuple[float, float, float] | None,
    ids: Mapping[str, int],
    behaviors: Mapping[int, Behavior],
    time_limit_s: float = DEFAULT_TIME_LIMIT_S,
    demonstrator: Demonstrator | None = None,
) -> RunRecord:
    """One demonstration of ``route`` from ``pose``: the :class:`Operator` drives the shared leg loop
    (:func:`~episodic_air.episodes.run_leg`); the record carries the tick-by-tick
    :class:`~episodic_air.controller.Demonstration` as ``rec.demonstration``. Nothing is remembered:
    a learner is taught from that record afterwards (e.g. :meth:`AIRAgent.remember`). ``demonstrator``:
    the caller's, to read its leg afterwards (default: a new one for ``route``)."""
    task = Task(office_map, route.goal_room, pose, route.start_room, time_limit_s, route.goal_depth)
    operator = Operator(demonstrator or Demonstrator(route, office_map), lambda: sim.truth, ids)
    rec = run_leg(sim, task, operator, BehaviorSubsystem(), behaviors)
    rec.demonstration = operator.demonstration()
    return rec
