"""Procedural office floors: a seed gives a map table that :func:`~episodic_air.world.maps.map_from_dict` accepts.

Generated buildings follow ProcTHOR (Deitke et al., NeurIPS 2022: floor plans sampled from a
distribution, rooms joined by doors) and Procgen (Cobbe et al., ICML 2020: levels split by seed into
training and test). Seeds below :data:`FIRST_REPORTED_SEED` are for tuning; figures are reported on
seeds from it up, never tuned on.

**The distribution** (lengths in metres, every value drawn on a 0.05 m grid, uniform unless said):

* **Topology** (:data:`TOPOLOGIES`, uniform when not given): ``straight`` (one hallway), ``L`` (a
  branch leaves the main hallway's end at a right angle: one corner), ``T`` (a branch leaves the
  main hallway at least 4 m from both its ends: one T junction), ``plus`` (a cross hallway passes
  through the main one, each of its arms 5-14 m: one crossing), ``U`` (two branches leave the two ends
  of a base hallway on the same side: two corners), ``H`` (two parallel hallways joined by a
  perpendicular connector 8-20 m long that meets each of them at least 4 m from its ends: two T's).
  The planner joins perpendicular hallways only (and parallel ones on one centre line), so every
  joint is a right angle.
* **Hallways:** each 1.6-3.5 m wide (drawn per hallway); a main hallway (and both parallel
  hallways of an H) 14-36 m long, a branch (L, T, each of a U's) 8-24 m.
* **Rooms** line the long walls of every hallway: per hallway both sides (probability 0.6) or one
  (0.2 each). Along a side, from a dead-end stub at each free end (none with probability 0.5, else
  1-3 m of hallway past the last room), rooms follow one another, each 3-7 m wide (along the
  hallway) and 3-6 m deep; the next one shares the wall (0.5) or leaves a 0.3-2 m gap. A room that
  would overlap a hallway or a room already placed is not placed (the start moves on 0.5 m): rooms
  never overlap, and none stands across another hallway's mouth or at a hallway's end wall (its door
  would face along the hallway). Rooms are numbered 1..N in the order placed.
* **Doors:** one per room, in its hallway wall, 0.8-1.5 m wide, its centre anywhere on the wall
  that keeps the opening one wall thickness from the room's corners (the map format's margin) and
  :data:`MOUTH_CLEARANCE_M` from every other hallway's mouth on either wall (a door opens onto one
  hallway only, and never faces a mouth across the hallway). When doors already on the opposite
  wall have their centres within this door's reach, with probability 0.3 it faces one of them (same
  centre); otherwise its centre is drawn, and redrawn (up to 30 times, then the room is dropped)
  while its opening and one on the opposite wall overlap by less than the robot's width yet are not
  :data:`MOUTH_CLEARANCE_M` apart: two doors across a hallway are either straight across (the
  planner's :func:`~episodic_air.planner.straight_across`) or clearly offset.
* **Boxes** (optional): with probability 0.5 a building has them; then each room, with probability
  0.35, holds a box 0.4-0.8 m a side in one of the two corners of its back wall (the wall opposite
  the door), 0.1 m from the walls: the way from the door to the room's centre stays clear.
* **Orientation:** the plan is transposed (x and y swapped) with probability 0.5, then mirrored in x
  and in y, each with probability 0.5, and shifted so that the hallways start at x = 0 and y = 0.

The rules keep out what the planner's legs cannot express: a door in a hallway's end wall or facing
another hallway's mouth (the route would go straight on out of the door where it must turn onto the
hallway) and doors across a hallway that half face each other.

**Resampling.** ``np.random.default_rng([seed, 0])`` draws the topology (so the same seed with
``topology=None`` and with the topology it drew gives the same building) and
``np.random.default_rng([seed, 1])`` everything else. A drawn plan is checked
(:func:`building_problems`): ``map_from_dict`` accepts it, it has at least :data:`MIN_ROOMS` rooms,
the junctions are the topology's, every door opens onto exactly one hallway and is wider than the
robot, and :func:`~episodic_air.planner.plan_route` plans every ordered pair of rooms (so the
hallway graph connects every door to every other). On a failed check the next plan is drawn from the
same stream; after :data:`MAX_DRAWS` failures ``RuntimeError`` is raised: an invalid map is never
returned.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from episodic_air.planner import plan_route
from episodic_air.robot import BODY_WIDTH
from episodic_air.routes import RouteError
from episodic_air.world.building_facts import building_facts, junction_kinds, topology_of
from episodic_air.world.maps import MapError, OfficeMap, map_from_dict

__all__ = [
    "DISTRIBUTION",
    "FIRST_REPORTED_SEED",
    "MAX_DRAWS",
    "MIN_ROOMS",
    "MOUTH_CLEARANCE_M",
    "TOPOLOGIES",
    "building_facts",
    "building_map",
    "building_problems",
    "drawn_topology",
    "generate_building",
    "generate_with_draws",
    "junction_kinds",
    "topology_of",
    "write_building",
]  # building_facts, junction_kinds, topology_of: re-exported from episodic_air.world.building_facts

TOPOLOGIES: tuple[str, ...] = ("straight", "L", "T", "plus", "U", "H")
"""Hallway layouts: one hallway, a corner, a T, a crossing, two corners, two parallel hallways joined (two T's)."""

FIRST_REPORTED_SEED = 10000  # building seeds below are for tuning, from here up for reported figures
MOUTH_CLEARANCE_M = 0.6  # m: a door's opening keeps this far (along the hallway) from another hallway's mouth
MIN_ROOMS = 5  # an errand plan visits 4-5 rooms
MAX_DRAWS = 200

WALL_THICKNESS = 0.1
GRID_M = 0.05
HALL_WIDTH_M = (1.6, 3.5)
MAIN_LENGTH_M = (14.0, 36.0)
BRANCH_LENGTH_M = (8.0, 24.0)
CROSS_ARM_M = (5.0, 14.0)
CONNECTOR_M = (8.0, 20.0)
ARM_MIN_M = 4.0
ROOM_WIDTH_M = (3.0, 7.0)
ROOM_DEPTH_M = (3.0, 6.0)
DOOR_WIDTH_M = (0.8, 1.5)
STUB_M = (1.0, 3.0)
ROOM_GAP_M = (0.3, 2.0)
BOX_SIZE_M = (0.4, 0.8)
BOX_WALL_GAP_M = 0.1
P_BOTH_SIDES = 0.6  # rooms on both long walls of a hallway; else on one, either with the same probability
P_NO_STUB = 0.5  # a free end of a side without a dead-end stub
P_SHARED_WALL = 0.5  # the next room shares the wall with the one before
P_FACING = 0.3  # a door placed facing one on the opposite wall
P_BOXES = 0.5  # a building with boxes
P_BOX_IN_ROOM = 0.35  # then, each room holding one
P_TURN = 0.5  # each of transposing, mirroring in x, mirroring in y

DISTRIBUTION: dict[str, Any] = {
    "topologies": list(TOPOLOGIES), "grid_m": GRID_M, "hallway_width_m": list(HALL_WIDTH_M),
    "main_hallway_length_m": list(MAIN_LENGTH_M), "branch_length_m": list(BRANCH_LENGTH_M),
    "cross_arm_m": list(CROSS_ARM_M), "connector_m": list(CONNECTOR_M), "arm_min_m": ARM_MIN_M,
    "room_width_m": list(ROOM_WIDTH_M), "room_depth_m": list(ROOM_DEPTH_M), "door_width_m": list(DOOR_WIDTH_M),
    "stub_m": list(STUB_M), "room_gap_m": list(ROOM_GAP_M), "box_size_m": list(BOX_SIZE_M),
    "box_wall_gap_m": BOX_WALL_GAP_M, "mouth_clearance_m": MOUTH_CLEARANCE_M, "robot_width_m": BODY_WIDTH,
    "wall_thickness_m": WALL_THICKNESS, "min_rooms": MIN_ROOMS, "max_draws": MAX_DRAWS,
    "p_both_sides": P_BOTH_SIDES, "p_no_stub": P_NO_STUB, "p_shared_wall": P_SHARED_WALL, "p_facing": P_FACING,
    "p_boxes": P_BOXES, "p_box_in_room": P_BOX_IN_ROOM, "p_turn": P_TURN,
    "first_reported_seed": FIRST_REPORTED_SEED,
}
"""The distribution's parameters (the module docstring), as :mod:`~episodic_air.building_summary` records them."""

_EPS = 1e-6

Rect = tuple[float, float, float, float]  # xmin, xmax, ymin, ymax


def _r(v: float) -> float:
    return round(float(v), 4) + 0.0


def _grid(rng: np.random.Generator, lo: float, hi: float) -> float:
    """A value of ``[lo, hi]`` on the 0.05 m grid, uniform."""
    steps = int(round((hi - lo) / GRID_M))
    return _r(lo + GRID_M * int(rng.integers(0, steps + 1)))


def _overlap(a: Rect, b: Rect) -> bool:
    return a[0] < b[1] - _EPS and b[0] < a[1] - _EPS and a[2] < b[3] - _EPS and b[2] < a[3] - _EPS


# ------------------------------------------------------------------------------------------ hallways


def _hallways(topology: str, rng: np.random.Generator) -> list[tuple[str, Rect]]:
    """The hallway rectangles of ``topology`` in the canonical frame (the main hallway along x at y = 0)."""
    wa = _grid(rng, *HALL_WIDTH_M)
    la = _grid(rng, *MAIN_LENGTH_M)
    main: Rect = (0.0, la, _r(-wa / 2), _r(wa / 2))
    if topology == "straight":
        return [("main", main)]
    if topology in ("L", "T"):
        wb, lb = _grid(rng, *HALL_WIDTH_M), _grid(rng, *BRANCH_LENGTH_M)
        if topology == "L":
            x0 = _r(la - wb)
        else:
            x0 = _grid(rng, ARM_MIN_M, la - ARM_MIN_M - wb)
        return [("main", main), ("branch", (x0, _r(x0 + wb), _r(wa / 2), _r(wa / 2 + lb)))]
    if topology == "plus":
        wb = _grid(rng, *HALL_WIDTH_M)
        north, south = _grid(rng, *CROSS_ARM_M), _grid(rng, *CROSS_ARM_M)
        x0 = _grid(rng, CROSS_ARM_M[0], la - CROSS_ARM_M[0] - wb)
        return [("main", main), ("cross", (x0, _r(x0 + wb), _r(-wa / 2 - south), _r(wa / 2 + north)))]
    if topology == "U":
        w1, l1 = _grid(rng, *HALL_WIDTH_M), _grid(rng, *BRANCH_LENGTH_M)
        w2, l2 = _grid(rng, *HALL_WIDTH_M), _grid(rng, *BRANCH_LENGTH_M)
        return [("base", main), ("left", (0.0, w1, _r(wa / 2), _r(wa / 2 + l1))),
                ("right", (_r(la - w2), la, _r(wa / 2), _r(wa / 2 + l2)))]
    if topology == "H":
        wc, lc = _grid(rng, *HALL_WIDTH_M), _grid(rng, *CONNECTOR_M)
        w2, l2 = _grid(rng, *HALL_WIDTH_M), _grid(rng, *MAIN_LENGTH_M)
        xc = _grid(rng, ARM_MIN_M, la - ARM_MIN_M - wc)  # the connector's west wall
        x2 = _grid(rng, xc + wc + ARM_MIN_M - l2, xc - ARM_MIN_M)  # the north hallway's west end
        y1 = _r(wa / 2 + lc)
        return [("south", main), ("connector", (xc, _r(xc + wc), _r(wa / 2), y1)),
                ("north", (x2, _r(x2 + l2), y1, _r(y1 + w2)))]
    raise ValueError(f"topology: expected one of {', '.join(TOPOLOGIES)}, got {topology!r}")


# ------------------------------------------------------------------------------------------ rooms


class _Side:
    """One long wall of a hallway: ``axis`` 0 (hallway along x) or 1, ``wall`` its coordinate across,
    ``out`` +1 when rooms lie on the larger-coordinate side."""

    def __init__(self, hall: int, rect: Rect, out: int) -> None:
        self.hall, self.rect, self.out = hall, rect, out
        self.axis = 0 if rect[1] - rect[0] >= rect[3] - rect[2] else 1
        self.lo, self.hi = (rect[0], rect[1]) if self.axis == 0 else (rect[2], rect[3])
        across = (rect[2], rect[3]) if self.axis == 0 else (rect[0], rect[1])
        self.wall = across[1] if out > 0 else across[0]
        self.far = across[0] if out > 0 else across[1]

    def room(self, a0: float, a1: float, depth: float) -> Rect:
        c0, c1 = sorted((self.wall, _r(self.wall + self.out * depth)))
        return (a0, a1, c0, c1) if self.axis == 0 else (c0, c1, a0, a1)


def _door_ok(c: float, wd: float, side: _Side, halls: list[Rect], doors: list[tuple[_Side, float, float]]) -> bool:
    """The door of width ``wd`` centred at ``c`` on ``side`` keeps clear of other hallways' mouths and is
    either straight across or clearly offset from every door on the opposite wall."""
    lo, hi = c - wd / 2 - MOUTH_CLEARANCE_M, c + wd / 2 + MOUTH_CLEARANCE_M
    c0, c1 = sorted((side.wall, side.far - side.out * 0.05))
    strip = (lo, hi, c0, c1) if side.axis == 0 else (c0, c1, lo, hi)
    if any(k != side.hall and _overlap(strip, h) for k, h in enumerate(halls)):
        return False
    for other, oc, ow in doors:
        if other.hall == side.hall and other.out != side.out:
            ov = min(c + wd / 2, oc + ow / 2) - max(c - wd / 2, oc - ow / 2)
            if -MOUTH_CLEARANCE_M < ov < BODY_WIDTH:
                return False
    return True


def _place_rooms(halls: list[Rect], rng: np.random.Generator) -> list[dict[str, Any]]:
    t = WALL_THICKNESS
    rooms: list[Rect] = []
    doors: list[tuple[_Side, float, float]] = []
    out: list[dict[str, Any]] = []
    for k, rect in enumerate(halls):
        u = float(rng.random())
        outs = [1, -1] if u < P_BOTH_SIDES else ([1] if u < (1 + P_BOTH_SIDES) / 2 else [-1])
        for o in outs:
            side = _Side(k, rect, o)
            stubs = [0.0 if rng.random() < P_NO_STUB else _grid(rng, *STUB_M) for _ in range(2)]
            pos, end = _r(side.lo + stubs[0]), _r(side.hi - stubs[1])
            while pos + ROOM_WIDTH_M[0] <= end + _EPS:
                width = min(_grid(rng, *ROOM_WIDTH_M), _r(end - pos))
                depth = _grid(rng, *ROOM_DEPTH_M)
                box = side.room(pos, _r(pos + width), depth)
                if any(_overlap(box, h) for h in halls) or any(_overlap(box, r) for r in rooms):
                    pos = _r(pos + 0.5)
                    continue
                wd = _grid(rng, *DOOR_WIDTH_M)
                c_lo, c_hi = pos + t + wd / 2, pos + width - t - wd / 2
                centre: float | None = None
                facing = [oc for s, oc, _ in doors if s.hall == k and s.out != o and c_lo - _EPS <= oc <= c_hi + _EPS]
                if facing and rng.random() < P_FACING:
                    oc = facing[int(rng.integers(len(facing)))]
                    if _door_ok(oc, wd, side, halls, doors):
                        centre = oc
                tries = 0
                while centre is None and tries < 30:
                    steps = int(math.floor((c_hi - c_lo) / GRID_M + _EPS))
                    c = _r(c_lo + GRID_M * int(rng.integers(0, steps + 1)))
                    if _door_ok(c, wd, side, halls, doors):
                        centre = c
                    tries += 1
                if centre is not None:
                    rooms.append(box)
                    doors.append((side, centre, wd))
                    dc = [centre, side.wall] if side.axis == 0 else [side.wall, centre]
                    out.append({"number": len(out) + 1, "x": [box[0], box[1]], "y": [box[2], box[3]],
                                "door": {"center": dc, "width": wd}, "_back": (side, depth)})
                gap = 0.0 if rng.random() < P_SHARED_WALL else _grid(rng, *ROOM_GAP_M)
                pos = _r(pos + width + gap)
    return out


def _boxes(rooms: list[dict[str, Any]], rng: np.random.Generator) -> list[dict[str, Any]]:
    if rng.random() >= P_BOXES:
        return []
    boxes = []
    for room in rooms:
        if rng.random() >= P_BOX_IN_ROOM:
            continue
        side, _ = room["_back"]
        sx, sy = _grid(rng, *BOX_SIZE_M), _grid(rng, *BOX_SIZE_M)
        (x0, x1), (y0, y1) = room["x"], room["y"]
        g = BOX_WALL_GAP_M
        low_end = rng.random() < 0.5  # which corner of the back wall
        if side.axis == 0:  # door in a horizontal wall: the back wall is the other horizontal one
            cy = y1 - g - sy / 2 if side.out > 0 else y0 + g + sy / 2
            cx = x0 + g + sx / 2 if low_end else x1 - g - sx / 2
        else:
            cx = x1 - g - sx / 2 if side.out > 0 else x0 + g + sx / 2
            cy = y0 + g + sy / 2 if low_end else y1 - g - sy / 2
        boxes.append({"center": [_r(cx), _r(cy)], "size": [sx, sy], "yaw_deg": 0.0})
    return boxes


# ------------------------------------------------------------------------------------------ the table


def _orient(table: dict[str, Any], rng: np.random.Generator) -> None:
    """Transpose and mirror the plan in place (each with probability 0.5); shift the hallways to start at 0."""
    transpose, flip_x, flip_y = (bool(rng.random() < P_TURN) for _ in range(3))

    def pt(p: list[float]) -> list[float]:
        x, y = (p[1], p[0]) if transpose else (p[0], p[1])
        return [-x if flip_x else x, -y if flip_y else y]

    def span(xs: list[float], ys: list[float]) -> tuple[list[float], list[float]]:
        a, b = pt([xs[0], ys[0]]), pt([xs[1], ys[1]])
        return sorted((a[0], b[0])), sorted((a[1], b[1]))

    items = table["hallways"] + table["rooms"]
    for it in items:
        it["x"], it["y"] = span(it["x"], it["y"])
    for room in table["rooms"]:
        room["door"]["center"] = pt(room["door"]["center"])
    for box in table.get("obstacles", []):
        box["center"] = pt(box["center"])
        if transpose:
            box["size"] = [box["size"][1], box["size"][0]]
    dx = -min(h["x"][0] for h in table["hallways"])
    dy = -min(h["y"][0] for h in table["hallways"])
    for it in items:
        it["x"] = [_r(v + dx) for v in it["x"]]
        it["y"] = [_r(v + dy) for v in it["y"]]
    for room in table["rooms"]:
        c = room["door"]["center"]
        room["door"]["center"] = [_r(c[0] + dx), _r(c[1] + dy)]
    for box in table.get("obstacles", []):
        box["center"] = [_r(box["center"][0] + dx), _r(box["center"][1] + dy)]


def _draw(seed: int, topology: str, rng: np.random.Generator) -> dict[str, Any]:
    named = _hallways(topology, rng)
    halls = [r for _, r in named]
    rooms = _place_rooms(halls, rng)
    boxes = _boxes(rooms, rng)
    for room in rooms:
        del room["_back"]
    table: dict[str, Any] = {
        "name": f"building-{seed}",
        "description": f"generated building {seed}: topology {topology}, {len(halls)} hallways, {len(rooms)} rooms",
        "wall_thickness": WALL_THICKNESS,
        "wall_height": 0.5,
        "hallways": [{"name": n, "x": [r[0], r[1]], "y": [r[2], r[3]]} for n, r in named],
        "rooms": rooms,
    }
    if boxes:
        table["obstacles"] = boxes
    _orient(table, rng)
    return table


def _check_seed(seed: int) -> None:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")


def _check_topology(topology: str | None) -> None:
    if topology is not None and topology not in TOPOLOGIES:
        raise ValueError(f"topology: expected one of {', '.join(TOPOLOGIES)}, got {topology!r}")


def generate_building(seed: int, topology: str | None = None) -> dict[str, Any]:
    """The map table of building ``seed`` (the module docstring's distribution and resampling).

    ``topology`` one of :data:`TOPOLOGIES`, or ``None``: drawn from the seed. Raises ``ValueError``
    for a negative or non-integer seed or an unknown topology."""
    return generate_with_draws(seed, topology)[0]


def drawn_topology(seed: int) -> str:
    """The topology building ``seed`` has when none is asked for: uniform over :data:`TOPOLOGIES` from
    ``np.random.default_rng([seed, 0])``."""
    _check_seed(seed)
    return TOPOLOGIES[int(np.random.default_rng([int(seed), 0]).integers(len(TOPOLOGIES)))]


def generate_with_draws(seed: int, topology: str | None = None) -> tuple[dict[str, Any], int]:
    """:func:`generate_building` and how many plans of the seed's stream were drawn to find it."""
    _check_seed(seed)
    _check_topology(topology)
    seed = int(seed)
    topology = topology if topology is not None else drawn_topology(seed)
    rng = np.random.default_rng([seed, 1])
    for draws in range(1, MAX_DRAWS + 1):
        table = _draw(seed, topology, rng)
        if not building_problems(table, topology):
            return table, draws
    raise RuntimeError(f"building {seed}: no valid {topology} plan in {MAX_DRAWS} draws")  # pragma: no cover


def building_map(seed: int, topology: str | None = None) -> OfficeMap:
    """Building ``seed`` as an :class:`OfficeMap` named ``building-{seed}`` (source ``building {seed}``)."""
    return map_from_dict(generate_building(seed, topology), source=f"building {seed}")


def write_building(seed: int, path: str | Path, topology: str | None = None) -> Path:
    """Write building ``seed``'s map table as TOML to ``path`` (its folder must exist); returns the path."""
    import tomli_w

    table = generate_building(seed, topology)
    out = Path(path)
    header = f"# {table['description']}: episodic-air map generate --seed {seed}"
    if topology is not None:
        header += f" --topology {topology}"
    out.write_text(header + "\n" + tomli_w.dumps(table), encoding="utf-8")
    return out


def building_problems(table: dict[str, Any], topology: str | None = None) -> list[str]:
    """What makes ``table`` fail the generator's check (empty: valid); ``topology`` the one expected."""
    try:
        m = map_from_dict(table, source=str(table.get("name", "<table>")))
    except MapError as exc:
        return [str(exc)]
    problems = []
    if len(m.rooms) < MIN_ROOMS:
        problems.append(f"{len(m.rooms)} rooms, fewer than {MIN_ROOMS}")
    if topology is not None and topology_of(m) != topology:
        problems.append(f"junctions {[k for k, _ in junction_kinds(m)]} do not make a {topology}")
    for n, door in m.doors.items():
        if door.width < BODY_WIDTH:
            problems.append(f"door of room {n} ({door.width} m) is narrower than the robot")
        probe = door.outside(0.05)
        if sum(h.contains(*probe) for h in m.hallways) != 1:
            problems.append(f"door of room {n} does not open onto exactly one hallway")
    if problems:
        return problems
    for a in m.rooms:
        for b in m.rooms:
            if a != b:
                try:
                    plan_route(m, a, b)
                except RouteError as exc:
                    return [str(exc)]
    return []
