"""What errands drive, checked before any file is touched: the plan, its legs' routes, and what a rerun resumes.

:func:`parse_plan` reads ``--plan`` (``8,2,9,5,8``: rooms, each consecutive pair a leg), :func:`repeat_plan`
drives it again, :func:`check_plan` plans each leg's route (:func:`~episodic_air.planner.plan_route`)
and names the first leg that has none. A memory's :class:`RouteLedger` (``<memory>.routes.json``)
says which routes its episodes demonstrate; :func:`previous_errands` reads the summary an earlier run
left, :func:`seed_to_resume` the seed of the run a rerun continues, and :func:`errand_noise_seeds` the
noise stream of each leg. :mod:`episodic_air.errands` drives the legs. Light on purpose (no
simulator): a command refuses a bad plan, ledger or summary before the simulator is loaded.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from episodic_air.outputs import atomic_write_json
from episodic_air.planner import plan_route
from episodic_air.routes import Route, RouteError
from episodic_air.seeding import Seeds
from episodic_air.world.office_map import OfficeMap

__all__ = ["RouteLedger", "check_plan", "errand_noise_seeds", "errand_route", "parse_plan", "previous_errands",
           "repeat_plan", "seed_to_resume"]


def parse_plan(text: str, option: str = "--plan") -> tuple[int, ...]:
    """``"8,2,9,5,8"`` -> ``(8, 2, 9, 5, 8)``; a malformed plan is a one-line ValueError naming it."""
    parts = [p.strip() for p in str(text).split(",")]
    try:
        rooms = tuple(int(p) for p in parts)
    except ValueError:
        raise ValueError(f"{option}: expected room numbers separated by commas (e.g. 8,2,9,5,8), "
                         f"got {text!r}") from None
    if len(rooms) < 2:
        raise ValueError(f"{option}: expected at least two rooms (one leg), got {text!r}")
    for a, b in zip(rooms, rooms[1:], strict=False):
        if a == b:
            raise ValueError(f"{option}: leg {a} -> {b} goes nowhere (the same room twice in a row) in {text!r}")
    return rooms


def repeat_plan(plan: Sequence[int], times: int) -> tuple[int, ...]:
    """The plan driven ``times`` times over: a round trip (``8,2,9,5,8``) goes round again from its end;
    an open plan (``1,2``) drives back to its first room in between (``1,2,1,2``)."""
    if times < 1:
        raise ValueError(f"--repeat: expected an integer >= 1, got {times}")
    again = tuple(plan[1:]) if plan[0] == plan[-1] else tuple(plan)
    return tuple(plan) + again * (times - 1)


def check_plan(office: OfficeMap, plan: Sequence[int], option: str = "--plan") -> list[Route]:
    """The route of every leg (:func:`errand_route`); an unknown room or a leg without a hallway route
    raises RouteError naming the leg."""
    routes = []
    for i, (a, b) in enumerate(zip(plan, plan[1:], strict=False)):
        try:
            routes.append(errand_route(office, a, b, from_arrival=i > 0))
        except RouteError as exc:
            raise RouteError(f"{option}: leg {a} -> {b}: {exc}") from None
    return routes


def errand_route(office: OfficeMap, start_room: int, goal_room: int, *, from_arrival: bool) -> Route:
    """The demonstrator's route of one leg: the planned route (:func:`~episodic_air.planner.plan_route`).
    A leg that starts where the last one arrived (just inside the door, facing into the room) needs
    no leg of its own to face the door: ``exit_room`` rotates until the doorway is centred ahead.
    ``from_arrival`` is kept for the callers that say where a leg starts."""
    return plan_route(office, start_room, goal_room)


def errand_noise_seeds(seeds: Seeds, legs: int) -> list[int | None]:
    """The noise stream each leg of an errand restarts from (``seeds.int_seed("noise", i)`` for leg ``i``),
    so that a resumed errand drives as an uninterrupted one."""
    return [seeds.int_seed("noise", i) for i in range(legs)]


class RouteLedger:
    """Which routes a memory file's episodes demonstrate: ``<memory>.routes.json`` beside it.

    The memory stores each episode's goal, not where it started; the ledger remembers, per route
    ``A->B``, the ids of the demonstrations taught for it. It is rewritten atomically after each
    taught demonstration; ids the memory does not hold (a crash between the two) are dropped
    (``known_ids``, or :meth:`keep_only` once the memory is open). A file that is not a ledger is a
    one-line ValueError naming it.
    """

    def __init__(self, memory_path: Path, known_ids: set[int] | None = None) -> None:
        self.path = Path(str(memory_path) + ".routes.json")
        self.routes: dict[str, list[int]] = {}
        if self.path.exists():
            try:
                data = json.loads(self.path.read_text())
                self.routes = {str(k): [int(i) for i in v] for k, v in data.get("routes", {}).items()}
            except (json.JSONDecodeError, UnicodeDecodeError, AttributeError, TypeError, ValueError) as exc:
                raise ValueError(f"{self.path}: not a route ledger ({exc})") from None
        if known_ids is not None:
            self.keep_only(known_ids)

    def keep_only(self, known_ids: set[int]) -> None:
        """Forget the ids that the memory does not hold."""
        self.routes = {k: [i for i in v if i in known_ids] for k, v in self.routes.items()}

    @staticmethod
    def key(a: int, b: int) -> str:
        return f"{a}->{b}"

    def demonstrations(self, a: int, b: int) -> int:
        return len(self.routes.get(self.key(a, b), []))

    def add(self, a: int, b: int, episode_id: int) -> None:
        self.routes.setdefault(self.key(a, b), []).append(episode_id)
        atomic_write_json(self.path, {"routes": self.routes})


def previous_errands(out: Path) -> dict[str, Any]:
    """The ``summary.json`` an earlier errand run left in ``out`` (``{}`` if none); a file that is not one
    is a one-line ValueError naming it."""
    path = Path(out) / "summary.json"
    if not path.exists():
        return {}
    try:
        previous = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not an errands summary ({exc})") from None
    if not isinstance(previous, dict) or not isinstance(previous.get("legs", []), list):
        raise ValueError(f"{path}: not an errands summary (expected an object with a list of legs)")
    return previous


def seed_to_resume(previous: dict[str, Any], command: dict[str, Any]) -> int | None:
    """The seed of the unfinished run in ``previous`` (:func:`previous_errands`) that ``command`` (with no seed
    of its own) continues: the same map, plan, demonstrations, memory and config; ``None`` if there is none."""
    before = previous.get("command")
    if not isinstance(before, dict) or not isinstance(before.get("seed"), int):
        return None
    return int(before["seed"]) if {**before, "seed": None} == {**command, "seed": None} else None
