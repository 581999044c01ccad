"""Routes as data (TOML): a start room, a goal room, and *legs* -- a behavior and the condition that ends it.

A :class:`Route` names a behavior of the behavior library for each leg and the condition on ground
truth that ends it; the :class:`~episodic_air.demonstration.Demonstrator` plays them (the paper's
"manual instantiation" of motor schemata), and :func:`~episodic_air.planner.plan_route` writes them
for any two rooms of a map. Arrival in the goal room is rewarded.

Conditions (``until`` tables; all keys of a table must hold):

* ``in_hallway = true`` -- the robot's centre is in a hallway; ``beyond_door = d`` -- and at least
  d metres past the door line of the start room;
* ``in_room = N`` -- inside room N by at least the route's ``goal_depth`` when N is the goal;
* ``heading_deg = a`` with ``tol_deg`` -- the heading is within tolerance of a (0 = +x, 90 = +y);
* ``x_below``, ``x_above``, ``y_below``, ``y_above`` -- a coordinate has passed a value (m);
* ``done = true`` -- the leg's behavior is a manoeuvre and its own trigger has fired (the reactive
  layer reports :attr:`~episodic_air.behavior.status.Status.DONE`): the operator switches the same
  manoeuvres that AIR runs, when they end themselves.

Light on purpose (the standard library only): a command checks a route file, and the rooms it names
against its map, before the simulator is loaded.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from episodic_air.errors import EpisodicAirError

if TYPE_CHECKING:  # pragma: no cover
    from episodic_air.behavior.subsystem import BehaviorLibrary
    from episodic_air.world.office_map import OfficeMap

__all__ = ["Leg", "Route", "RouteError", "check_on_map", "load_route", "shipped_routes"]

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


class RouteError(EpisodicAirError):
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


def check_on_map(route: Route, office_map: OfficeMap) -> None:
    """A :class:`RouteError` naming the route when its start or goal room is not on ``office_map``."""
    for n in (route.start_room, route.goal_room):
        if n not in office_map.rooms:
            raise RouteError(f"route '{route.name}': room {n} is not on map '{office_map.name}'")
