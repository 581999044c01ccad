"""Demonstrations: the paper's "manual instantiation" of motor schemata along a route.

A :class:`Route` is data (TOML): a start room, a goal room, and *legs* -- a behavior from the
behavior library and the condition on ground truth that ends it. The :class:`Demonstrator` plays
the operator watching the robot: ground truth decides only **when** to switch; what drives the
robot is always the behavior, which sees only the readings. Arrival in the goal room is rewarded.

Conditions (``until`` tables; all keys of a table must hold):

* ``in_hallway = true`` -- the robot's centre is in a hallway; ``beyond_door = d`` -- and at least
  d metres past the door line of the start room;
* ``in_room = N`` -- inside room N by at least the route's ``goal_depth`` when N is the goal;
* ``heading_deg = a`` with ``tol_deg`` -- the heading is within tolerance of a (0 = +x, 90 = +y);
* ``x_below``, ``x_above``, ``y_below``, ``y_above`` -- a coordinate has passed a value (m);
* ``done = true`` -- the leg's behavior is a manoeuvre and its own trigger has fired (the reactive
  layer reports :attr:`~episodic_air.behavior.status.Status.DONE`): the operator switches the same
  manoeuvres that AIR runs, when they end themselves.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from episodic_air.behavior.status import Status
from episodic_air.behavior.subsystem import Behavior, BehaviorLibrary, BehaviorSubsystem
from episodic_air.controller import Demonstration
from episodic_air.episodes import RunRecord, Simulation, run_leg
from episodic_air.task import DEFAULT_TIME_LIMIT_S, Task
from episodic_air.world.maps import OfficeMap
from episodic_air.world.simulation import GroundTruth

__all__ = ["Demonstrator", "Leg", "Operator", "Route", "RouteError", "demonstrate_leg", "load_route", "shipped_routes"]

_CONDITIONS = {
    "done": bool,
    "in_hallway": bool,
    "beyond_door": float,
    "in_room": int,
    "heading_deg": float,
    "tol_deg": float,
    "x_below": float,
    "x_above": float,
    "y_below": float,
    "y_above": float,
}
_ROUTE_KEYS = {"name", "map", "start_room", "goal_room", "goal_depth", "legs"}


class RouteError(ValueError):
    """A route file is malformed; the message names the file, the key and the problem."""


@dataclass(frozen=True)
class Leg:
    behavior: str
    until: tuple[tuple[str, float | int | bool], ...]


@dataclass(frozen=True)
class Route:
    name: str
    map: str
    start_room: int
    goal_room: int
    legs: tuple[Leg, ...]
    goal_depth: float = 1.0


def _route_from_dict(data: dict[str, Any], source: str, library: BehaviorLibrary | None) -> Route:
    def fail(key: str, problem: str) -> RouteError:
        shown = key if key.isprintable() else repr(key)[1:-1]  # the message stays one line
        return RouteError(f"{source}: route key '{shown}': {problem}")

    unknown = sorted(set(data) - _ROUTE_KEYS)
    if unknown:
        raise fail(unknown[0], f"unknown key (known: {', '.join(sorted(_ROUTE_KEYS))})")
    for key in ("name", "start_room", "goal_room", "legs"):
        if key not in data:
            raise fail(key, "missing")
    for key in ("name", "map"):
        if key in data and not isinstance(data[key], str):
            raise fail(key, f"expected a string, got {data[key]!r}")
    for key in ("start_room", "goal_room"):
        if not isinstance(data[key], int) or isinstance(data[key], bool):
            raise fail(key, f"expected a room number, got {data[key]!r}")
    if not isinstance(data["legs"], list) or not data["legs"]:
        raise fail("legs", "expected a non-empty array of tables")
    legs = []
    for i, leg in enumerate(data["legs"]):
        where = f"legs[{i}]"
        if not isinstance(leg, dict) or set(leg) != {"behavior", "until"}:
            raise fail(where, "expected a table with exactly 'behavior' and 'until'")
        if not isinstance(leg["behavior"], str):
            raise fail(f"{where}.behavior", f"expected a behavior name (a string), got {leg['behavior']!r}")
        if library is not None and leg["behavior"] not in library:
            known = ", ".join(library.names())
            raise fail(f"{where}.behavior", f"unknown behavior {leg['behavior']!r} (known: {known})")
        until = leg["until"]
        if not isinstance(until, dict) or not until:
            raise fail(f"{where}.until", "expected a non-empty table of conditions")
        conds = []
        for k, v in until.items():
            if k not in _CONDITIONS:
                raise fail(f"{where}.until.{k}", f"unknown condition (known: {', '.join(_CONDITIONS)})")
            tp = _CONDITIONS[k]
            ok = isinstance(v, bool) if tp is bool else (isinstance(v, int | float) and not isinstance(v, bool))
            if tp is int:
                ok = isinstance(v, int) and not isinstance(v, bool)
            if not ok:
                raise fail(f"{where}.until.{k}", f"expected {tp.__name__}, got {v!r}")
            conds.append((k, v))
        legs.append(Leg(str(leg["behavior"]), tuple(conds)))
    depth = data.get("goal_depth", 1.0)
    if not isinstance(depth, int | float) or depth < 0:
        raise fail("goal_depth", f"expected a number >= 0, got {depth!r}")
    return Route(str(data["name"]), str(data.get("map", "office")), data["start_room"], data["goal_room"],
                 tuple(legs), float(depth))


def shipped_routes() -> list[str]:
    """Names of the routes that ship with the package."""
    folder = resources.files("episodic_air").joinpath("data/routes")
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def load_route(name_or_path: str | Path, library: BehaviorLibrary | None = None) -> Route:
    """A shipped route by name, or a TOML file by path; errors name the file and key."""
    p = Path(name_or_path)
    if str(name_or_path) in shipped_routes():
        text = resources.files("episodic_air").joinpath(f"data/routes/{name_or_path}.toml").read_text("utf-8")
        source = f"route '{name_or_path}'"
    else:
        try:
            text = p.read_text(encoding="utf-8")
        except (FileNotFoundError, IsADirectoryError):
            raise RouteError(f"{p}: route file not found (shipped routes: {', '.join(shipped_routes())})") from None
        except UnicodeDecodeError as exc:
            raise RouteError(f"{p}: not valid TOML ({exc})") from None
        except OSError as exc:  # no permission, ...
            raise RouteError(f"{p}: cannot read the route file ({exc.strerror or exc})") from None
        source = str(p)
    try:
        data = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise RouteError(f"{source}: not valid TOML ({exc})") from None
    return _route_from_dict(data, source, library)


class Demonstrator:
    """Switches the route's behaviors by ground truth, like an operator watching the robot."""

    def __init__(self, route: Route, office_map: OfficeMap) -> None:
        for n in (route.start_room, route.goal_room):
            if n not in office_map.rooms:
                raise RouteError(f"route '{route.name}': room {n} is not on map '{office_map.name}'")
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
