"""What a trial on a generated building draws from the building's seed: the map, room pairs, an errand plan.

A building seed ``S`` names one generated floor (:func:`episodic_air.buildings.building_map`,
redrawn by ``episodic-air map generate --seed S``). Everything a trial picks on that floor comes from
streams of the same seed, independent of the building generator's own draws and of the trial's
noise and start streams (:class:`~episodic_air.seeding.Seeds`): the room pairs of the operator's
check and of ``evaluate`` (:func:`room_pairs`) and the errand plan of 4-5 rooms (:func:`errand_plan`).
So one building seed reproduces the same trial on any machine, and two seeds give two buildings.

Building seeds below :data:`REPORTED_FIRST_BUILDING` are for tuning; figures are reported on
seeds from there on, never tuned on (a split of generated levels into training and test sets, as
in Procgen). :func:`route_facts` states the geometry a route meets (door and hallway widths,
junction kinds), so that a failure can be grouped by geometry and redrawn.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from episodic_air.buildings import FIRST_REPORTED_SEED as REPORTED_FIRST_BUILDING
from episodic_air.planner import hallway_route, junctions, plan_route
from episodic_air.world.office_map import OfficeMap

__all__ = ["REPORTED_FIRST_BUILDING", "TUNING_NOTE", "building", "building_rng", "errand_plan", "junction_kind",
           "route_facts", "room_pairs", "room_pairs_with_hallway"]

TUNING_NOTE = (f"building seeds below {REPORTED_FIRST_BUILDING} are for tuning; report on "
               f"{REPORTED_FIRST_BUILDING} and up, never tuned on")
"""The seed policy in one sentence, for the commands' ``--help``."""

_PURPOSES = {"pairs": 1, "errands": 2}
_STREAM_WORD = 7_000_001  # no stream of episodic_air.seeding.Seeds starts with this word


def building(seed: int, topology: str | None = None) -> OfficeMap:
    """The generated building of ``seed`` (``topology``: that hallway topology, else the seed's own)."""
    from episodic_air.buildings import building_map

    return building_map(seed, topology)


def building_rng(seed: int, purpose: str) -> np.random.Generator:
    """The stream of building ``seed`` for ``purpose`` (``"pairs"`` or ``"errands"``): a
    ``SeedSequence`` of ``[seed + 1, word, purpose]``, apart from every stream of the trial's
    :class:`~episodic_air.seeding.Seeds`."""
    if seed < 0:
        raise ValueError(f"building seed: expected an integer >= 0, got {seed}")
    if purpose not in _PURPOSES:
        raise ValueError(f"building stream: unknown {purpose!r} (known: {', '.join(_PURPOSES)})")
    return np.random.default_rng(np.random.SeedSequence([seed + 1, _STREAM_WORD, _PURPOSES[purpose]]))


def room_pairs(office: OfficeMap, rng: np.random.Generator, k: int | None) -> list[tuple[int, int]]:
    """``k`` distinct ordered pairs of different rooms, drawn without replacement (``None``, or ``k`` at
    least the number of pairs: every pair, in order)."""
    pairs = list(itertools.permutations(sorted(office.rooms), 2))
    if k is None or k >= len(pairs):
        return pairs
    picked = rng.choice(len(pairs), size=k, replace=False)
    return [pairs[int(i)] for i in picked]


def _hallway_length(office: OfficeMap, a: int, b: int) -> float:
    poly = hallway_route(office, a, b)
    return float(np.abs(np.diff(poly, axis=0)).sum()) if len(poly) > 1 else 0.0


def room_pairs_with_hallway(office: OfficeMap, rng: np.random.Generator, k: int,
                            min_hallway_m: float = 3.0) -> list[tuple[int, int]]:
    """:func:`room_pairs`, but only pairs whose hallway route (door to door) is at least
    ``min_hallway_m`` long: a route with a stretch of hallway to be kidnapped onto and to put a box
    on, not two doors facing each other. Raises ``ValueError`` naming the map if none is."""
    pairs = [p for p in itertools.permutations(sorted(office.rooms), 2) if _hallway_length(office, *p) >= min_hallway_m]
    if not pairs:
        raise ValueError(f"map '{office.name}': no room pair with {min_hallway_m:g} m of hallway between the doors")
    picked = rng.choice(len(pairs), size=min(k, len(pairs)), replace=False)
    return [pairs[int(i)] for i in picked]


def errand_plan(office: OfficeMap, rng: np.random.Generator, rooms: tuple[int, int] = (4, 5),
                starts: tuple[int, ...] = ()) -> tuple[int, ...]:
    """An errand of ``rooms[0]..rooms[1]`` rooms (uniform), beginning with ``starts`` (e.g. the trial's main
    pair, whose demonstrations the first leg then shares), the others drawn uniformly: each a room not yet
    in the plan when the map has enough, else never the same room twice in a row."""
    n = int(rng.integers(rooms[0], rooms[1] + 1))
    numbers = sorted(office.rooms)
    if len(numbers) < 2:
        raise ValueError(f"map '{office.name}': an errand needs two rooms, the map has {len(numbers)}")
    plan = [int(r) for r in starts]
    while len(plan) < n:
        fresh = [r for r in numbers if r not in plan]
        pool = fresh if len(fresh) >= n - len(plan) else [r for r in numbers if not plan or r != plan[-1]]
        plan.append(int(pool[int(rng.integers(len(pool)))]))
    return tuple(plan)


def junction_kind(office: OfficeMap, centre: tuple[float, float]) -> str:
    """``"L"``, ``"T"`` or ``"plus"``: how many of the four ways out of the junction at ``centre``
    are hallway floor (2, 3 or 4), probed along the axes just past the widest hallway's half width;
    ``"end-to-end"`` for two ways in line, ``"dead end"`` for one."""
    reach = max(h.width for h in office.hallways) / 2.0 + 0.3
    ways = [(1, 0), (0, 1), (-1, 0), (0, -1)]
    open_ = [d for d in ways if office.in_hallway(centre[0] + reach * d[0], centre[1] + reach * d[1])]
    if len(open_) == 4:
        return "plus"
    if len(open_) == 3:
        return "T"
    if len(open_) == 2:
        a, b = open_
        return "end-to-end" if a[0] == -b[0] and a[1] == -b[1] else "L"
    return "dead end"


def _hallways_on(office: OfficeMap, poly: np.ndarray) -> list[float]:
    """The width of the hallway under the middle of each stretch of ``poly``."""
    out = []
    for p, q in zip(poly, poly[1:], strict=False):
        mid = (p + q) / 2.0
        along_x = abs(q[0] - p[0]) > 1e-6
        for h in office.hallways:
            if ((h.xmax - h.xmin >= h.ymax - h.ymin) == along_x) and h.contains(float(mid[0]), float(mid[1])):
                out.append(round(h.width, 3))
                break
    return out


def route_facts(office: OfficeMap, start_room: int, goal_room: int) -> dict[str, Any]:
    """The geometry a route between two rooms meets: the start and goal doors' widths and offsets
    from their walls' centres (m), the rooms' sizes (width along the door's wall, depth across; m), the
    width of each hallway stretch, the kind of each junction it turns at (:func:`junction_kind`), its
    hallway length (m), and whether the planned route crosses straight over to a door across the hallway."""
    poly = hallway_route(office, start_room, goal_room)
    centres = {(round(c[0], 6), round(c[1], 6)) for _, _, c in junctions(office)}
    kinds = [junction_kind(office, (float(p[0]), float(p[1]))) for p in poly[1:-1]
             if (round(float(p[0]), 6), round(float(p[1]), 6)) in centres]

    def door(room: int) -> dict[str, float]:
        r = office.rooms[room]
        d = r.door
        along_x = d.orientation == "horizontal"
        mid = (r.xmin + r.xmax) / 2.0 if along_x else (r.ymin + r.ymax) / 2.0
        size = (r.xmax - r.xmin, r.ymax - r.ymin) if along_x else (r.ymax - r.ymin, r.xmax - r.xmin)
        return {"door_width_m": round(d.width, 3), "door_offset_m": round(abs(d.center[0 if along_x else 1] - mid), 3),
                "room_width_m": round(size[0], 3), "room_depth_m": round(size[1], 3)}

    return {"start": door(start_room), "goal": door(goal_room), "hallway_widths_m": _hallways_on(office, poly),
            "junctions": kinds, "hallway_m": round(_hallway_length(office, start_room, goal_room), 3),
            "across": plan_route(office, start_room, goal_room).legs[-1].behavior == "enter_room"}
