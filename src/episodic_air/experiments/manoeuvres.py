"""Each manoeuvre on its own, in the simulator, from a spread of poses: success rate and end heading.

``python -m episodic_air.experiments.manoeuvres --trials 30 --out docs/manoeuvres.json`` runs, on every
shipped map (sonar noise and dropouts as in ``evaluate``):

* ``exit+turn`` -- from a room's centre (+-0.3 m, +-15 deg facing the door, as a demonstration
  starts) ``exit_room`` then the turn onto the hallway toward a random side where the hallway runs
  on for 3 m or more (a route never turns toward a dead end); success: both done, the
  robot in the hallway, heading within 25 deg of the hallway's axis;
* ``exit-from-arrival`` -- the same from where a robot that just arrived stands (1.1-1.4 m inside
  the door, facing into the room, as an errand's next leg starts);
* ``exit+turn-box`` -- ``exit+turn`` from a room's centre with a 0.4 m box 0.3 hallway widths (0.6 m in a
  2 m hallway) off the hallway's centre line (either side, as ``perturbed`` places one), 1.5-2.5 m from
  the door along the way the turn goes (not from a door with another across the hallway): one forward
  sonar reads the box when the robot faces along the hallway;
* ``exit-from-anywhere`` -- ``exit_room`` alone from anywhere in a room at least 0.6 m from its
  walls, facing anywhere (a robot that took a wrong door, or was put down in a room); success:
  done with the robot in the hallway (the heading error is against the door's outward normal);
* ``take_door`` -- from the hallway 1.0-2.0 m before a door (heading along the hallway +-10 deg,
  no other opening on the door's side in between), the side-door manoeuvre; success: done (or
  arrived 1 m inside the room) with the heading error against the door's inward normal reported;
* ``take_hallway`` -- at a junction, from where the planner starts the side-hallway manoeuvre
  (:func:`~episodic_air.planner.opening_lead`) to 1 m before it or 0.3 m past it, never before the
  end of an opening on the turn's side that the planner's start is past (+-0.25 m across,
  heading along the hallway +-10 deg), every junction turn of every planned route of the map;
  success: done, then 4 s of ``follow_hallway`` carry the robot at least 0.8 m along the new
  hallway, heading within 25 deg of its axis (the error reported is at done);
* ``pass_box`` -- ``follow_hallway`` (a plain behavior) past a 0.4 m box standing 0.3 hallway widths off
  the hallway's centre line between two neighbouring doors, within a quarter of the way from
  half-way (as ``evaluate``'s ``perturbed`` places it), where the hallway runs on at least 2.5 m past
  it, from 2.5-3.5 m before it (+-0.3 m
  across, heading along the hallway +-15 deg), the drive's speed scaled by 0.7-1.3; success:
  within 60 s the robot is 1.5 m past the box, in the hallway, heading within 45 deg of the way
  it was going (the error reported).

Every start is drawn from the trial's own stream; rows carry Wilson 95 % intervals.

``--buildings N --first-building B`` runs the same scenarios on generated buildings ``B .. B + N - 1``
(:func:`episodic_air.evaluation.building_trials.building`; ``--trials`` starts per scenario and building,
from the stream ``[seed, building]``, so ``--buildings 1 --first-building S`` with the same ``--trials``
and ``--seed`` replays building S's starts). Every start is recorded with the geometry it met
(:func:`door_geometry`, a junction's kind and hallway widths), and the ``classes`` rows count each
scenario's starts and successes per geometry class (:data:`GEOMETRY_BANDS`: hallway width, door width,
room width, door offset; the junction kind, L / T / plus), each with its Wilson 95 % interval.
"""

from __future__ import annotations

import argparse
import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np

from episodic_air.arg_types import nonneg_int, positive_int
from episodic_air.behavior.status import Status
from episodic_air.behavior.subsystem import BehaviorSubsystem, default_library
from episodic_air.evaluation.stats import wilson_ci95
from episodic_air.experiments.common import write_with_rows
from episodic_air.planner import hallway_route, plan_route, side_openings
from episodic_air.teaching import arrival_pose
from episodic_air.world.maps import MAPS, OfficeMap, load_map
from episodic_air.world.noisy import simulation_with_noise
from episodic_air.world.office_map import Obstacle
from episodic_air.world.simulation import OfficeSimulation, Pose, start_pose

__all__ = ["drive_manoeuvre", "main", "measure_map"]

OPENING_CLEAR_M = 0.2  # a take_hallway start put past an opening before the planner's start is this far past it
PASSED_M = 1.5  # pass_box ends this far past the box
FAR_TICKS = 3000  # 300 s, a demonstration's time limit: a room's wall search alone may take 150 s


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def drive_manoeuvre(sim: OfficeSimulation, name: str, pose: Pose | None, ticks: int = FAR_TICKS) -> Status:
    """Run the manoeuvre ``name`` of the default library from ``pose`` (None: where the robot is)
    until it reports done or failed (or ``ticks`` pass); its final status."""
    lib = default_library()
    obs = sim.reset(pose) if pose is not None else sim.observation
    bs = BehaviorSubsystem()
    for _ in range(ticks):
        v, w = bs.drive(lib[name], bs.sense(obs))
        obs = sim.step(v, w)
        if bs.status is not Status.RUNNING:
            break
    return bs.status


def _rate(ok: list[bool], errors: list[float]) -> dict[str, Any]:
    n, k = len(ok), int(sum(ok))
    lo, hi = wilson_ci95(k, n) if n else (0.0, 0.0)
    return {"trials": n, "success": k, "rate": round(k / n, 3) if n else None, "ci95": [round(lo, 3), round(hi, 3)],
            "heading_error_deg_median": round(float(np.median(errors)), 1) if errors else None,
            "heading_error_deg_max": round(float(np.max(errors)), 1) if errors else None}


def _travel_axis(office: OfficeMap, room: int) -> tuple[float, float]:
    nx, ny = office.door_of(room).normal
    return (-ny, nx)  # along the hallway the door opens onto


def junction_approaches(office: OfficeMap) -> list[tuple[tuple[float, float], tuple[int, int], tuple[int, int], float]]:
    """Every junction turn of the map's planned routes: ``(junction centre, travel before, travel
    after, where the planner starts the side-hallway manoeuvre along the travel before)``."""
    out = {}
    for a, b in itertools.permutations(sorted(office.rooms), 2):
        poly = hallway_route(office, a, b)
        legs = plan_route(office, a, b).legs
        leads = [float(legs[i - 1].until[0][1]) for i in range(1, len(legs))
                 if legs[i].behavior.startswith("take_hallway_")]
        for k, lead in enumerate(leads, start=1):
            before = tuple(int(v) for v in np.sign(poly[k] - poly[k - 1]))
            after = tuple(int(v) for v in np.sign(poly[k + 1] - poly[k]))
            out[((float(poly[k][0]), float(poly[k][1])), before, after)] = lead
    return [(c, bf, af, lead) for (c, bf, af), lead in sorted(out.items())]  # type: ignore[misc]


def _after_last_opening(office: OfficeMap, centre: tuple[float, float], before: tuple[int, int], side: str,
                        along: float, lead: float) -> float:
    """``along`` (the start's coordinate on the travel axis), moved past any opening on ``side`` between it
    and ``lead``: the manoeuvre takes the first opening on its side, so a start before a door takes the
    door (the planner starts it after the last one, :func:`~episodic_air.planner.opening_lead`)."""
    axis = 0 if before[0] else 1
    sign = before[axis]
    point = (lead, centre[1]) if axis == 0 else (centre[0], lead)
    hallways = [h for h in office.hallways if h.contains(*point)
                and ((h.xmax - h.xmin >= h.ymax - h.ymin) == (axis == 0))]
    if not hallways:
        return along
    for lo, hi in side_openings(office, hallways[0], before, side):
        near, far = (lo, hi) if sign > 0 else (hi, lo)
        if (far - along) * sign > 0 and (lead - near) * sign > 0:  # the opening's end lies ahead, before the lead
            along = far + sign * OPENING_CLEAR_M
    return along


def _take_hallway(office: OfficeMap, sim: OfficeSimulation, rng: np.random.Generator,
                  approaches: list[Any]) -> tuple[bool, float, tuple[Any, Any, Any, Any]]:
    centre, before, after, lead = approaches[int(rng.integers(len(approaches)))]
    axis = 0 if before[0] else 1
    along = lead - before[axis] * float(rng.uniform(-0.3, 1.0))
    across = centre[1 - axis] + float(rng.uniform(-0.25, 0.25))
    side = "left" if before[0] * after[1] - before[1] * after[0] > 0 else "right"
    along = _after_last_opening(office, centre, before, side, along, lead)
    x, y = (along, across) if axis == 0 else (across, along)
    yaw = math.atan2(before[1], before[0]) + math.radians(float(rng.uniform(-10, 10)))
    status = drive_manoeuvre(sim, f"take_hallway_{side}", (x, y, yaw))
    t = sim.truth
    err = abs(math.degrees(_wrap(t.yaw - math.atan2(after[1], after[0]))))
    x0, y0 = t.x, t.y
    lib, bs = default_library(), BehaviorSubsystem()
    obs = sim.observation
    for _ in range(40):
        obs = sim.step(*bs.drive(lib["follow_hallway"], bs.sense(obs)))
    t = sim.truth
    moved = (t.x - x0) * after[0] + (t.y - y0) * after[1]
    good = status is Status.DONE and err < 25.0 and moved >= 0.8 and office.in_hallway(t.x, t.y)
    return good, err, (centre, before, after, (x, y))


def box_stretches(office: OfficeMap) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """Neighbouring doors' hallway points along one straight hallway (where ``perturbed`` puts a box)."""
    points = sorted({office.hallway_point(n) for n in office.rooms})

    def on_segment(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> bool:
        return math.isclose(math.dist(a, p) + math.dist(p, b), math.dist(a, b))

    out = []
    for a, b in itertools.combinations(points, 2):
        mid = ((a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0)
        straight = math.isclose(a[0], b[0]) or math.isclose(a[1], b[1])
        alone = not any(on_segment(p, a, b) for p in points if p not in (a, b))
        if straight and alone and math.dist(a, b) > 1.0 and office.in_hallway(*mid):
            out.append((a, b))
    return out


def _pass_box(office: OfficeMap, seed: int, rng: np.random.Generator,
              stretches: list[tuple[tuple[float, float], tuple[float, float]]]
              ) -> tuple[tuple[bool, float] | None, float | None]:
    a, b = stretches[int(rng.integers(len(stretches)))]
    if rng.random() < 0.5:
        a, b = b, a
    length = math.dist(a, b)
    ux, uy = (b[0] - a[0]) / length, (b[1] - a[1]) / length  # the travel direction
    nx, ny = -uy, ux
    side = float(rng.choice([-1.0, 1.0]))
    shift = float(rng.uniform(-0.25, 0.25)) * length / 2.0  # as perturbed: within a quarter of mid-way
    cx, cy = (a[0] + b[0]) / 2.0 + shift * ux, (a[1] + b[1]) / 2.0 + shift * uy  # the box, on the centre line
    width = _hallway_width(office, cx, cy, (ux, uy)) or 2.0
    off = 0.3 * width  # as perturbed: 0.3 hallway widths off the centre line (0.6 m in a 2 m hallway)
    bx, by = cx + side * off * nx, cy + side * off * ny
    back, across = float(rng.uniform(2.5, 3.5)), float(rng.uniform(-0.3, 0.3))
    x, y = cx - back * ux + across * nx, cy - back * uy + across * ny
    beyond = PASSED_M + 1.0  # the pass's end and a metre more: the avoidance keeps the robot off a wall ahead
    if not (office.in_hallway(x, y) and office.in_hallway(cx + beyond * ux, cy + beyond * uy)):
        return None, width  # the hallway does not run on from 3 m before the box to past where the pass ends
    box = Obstacle(center=(bx, by), size=(0.4, 0.4), yaw=float(rng.uniform(0, math.pi / 2)))
    sim = simulation_with_noise(office, seed, speed_scale=float(rng.uniform(0.7, 1.3)), extra_obstacles=(box,))
    travel = math.atan2(uy, ux)
    obs = sim.reset((x, y, travel + math.radians(float(rng.uniform(-15, 15)))))
    lib, bs = default_library(), BehaviorSubsystem()
    for _ in range(600):  # 60 s
        obs = sim.step(*bs.drive(lib["follow_hallway"], bs.sense(obs)))
        t = sim.truth
        if (t.x - cx) * ux + (t.y - cy) * uy >= PASSED_M:
            break
    t = sim.truth
    err = abs(math.degrees(_wrap(t.yaw - travel)))
    past = (t.x - cx) * ux + (t.y - cy) * uy >= PASSED_M
    return (past and office.in_hallway(t.x, t.y) and err < 45.0, err), width


def _turn_sides(office: OfficeMap, room: int) -> dict[str, tuple[float, float]]:
    """The turns a route out of ``room``'s door can take, each with its travel direction: the sides
    where the hallway runs on at least 3 m (a route never turns toward a dead end)."""
    nx, ny = office.door_of(room).normal
    hx, hy = office.hallway_point(room)
    return {s: d for s, d in (("left", (-ny, nx)), ("right", (ny, -nx)))
            if office.in_hallway(hx + 3.0 * d[0], hy + 3.0 * d[1])}


def _exit_turn_box(office: OfficeMap, seed: int, rng: np.random.Generator, room: int) -> tuple[bool, float] | None:
    nx, ny = office.door_of(room).normal
    hx, hy = office.hallway_point(room)
    sides = list(_turn_sides(office, room).items())
    facing = [n for n in office.rooms if n != room and math.dist(office.hallway_point(n), (hx, hy)) < 1.5]
    if not sides or facing:
        return None  # a dead end both ways, or a door across the hallway (no room for a box off its line)
    side, (dx, dy) = sides[int(rng.integers(len(sides)))]
    width = _hallway_width(office, hx, hy, (dx, dy)) or 2.0  # 0.3 hallway widths off its centre line, as perturbed
    along, off = float(rng.uniform(1.5, 2.5)), float(rng.choice([-1.0, 1.0])) * 0.3 * width
    box = Obstacle(center=(hx + along * dx - off * nx, hy + along * dy - off * ny), size=(0.4, 0.4),
                   yaw=float(rng.uniform(0, math.pi / 2)))
    sim = simulation_with_noise(office, seed, extra_obstacles=(box,))
    first = drive_manoeuvre(sim, "exit_room", start_pose(office, room, rng))
    second = drive_manoeuvre(sim, f"turn_{side}", None)
    t = sim.truth
    err = abs(math.degrees(_wrap(t.yaw - math.atan2(dy, dx))))
    return first is Status.DONE and second is Status.DONE and office.in_hallway(t.x, t.y) and err < 25.0, err


def _hallway_width(office: OfficeMap, x: float, y: float, along: tuple[float, float] | None = None) -> float | None:
    """The width of the hallway under ``(x, y)`` (the one whose long axis runs ``along``, when given)."""
    widths = [h.width for h in office.hallways if h.contains(x, y)
              and (along is None or ((h.xmax - h.xmin >= h.ymax - h.ymin) == (abs(along[0]) > abs(along[1]))))]
    return round(min(widths), 3) if widths else None


def door_geometry(office: OfficeMap, room: int) -> dict[str, Any]:
    """The geometry a manoeuvre at ``room``'s door meets: the door's width and its offset from the middle of
    its wall, the room's width along that wall (m), and the width of the hallway it opens onto."""
    r = office.rooms[room]
    d = r.door
    along_x = d.orientation == "horizontal"
    mid = (r.xmin + r.xmax) / 2.0 if along_x else (r.ymin + r.ymax) / 2.0
    px, py = d.outside(0.05)
    return {"door_width_m": round(d.width, 3), "door_offset_m": round(abs(d.center[0 if along_x else 1] - mid), 3),
            "room_width_m": round((r.xmax - r.xmin) if along_x else (r.ymax - r.ymin), 3),
            "hallway_width_m": _hallway_width(office, px, py)}


def _record(out: list[dict[str, Any]], scenario: str, result: tuple[bool, float] | None,
            geometry: dict[str, Any]) -> None:
    if result is not None:
        out.append({"scenario": scenario, "ok": bool(result[0]), "heading_error_deg": round(float(result[1]), 1),
                    **geometry})


def measure_trials(office: OfficeMap, trials: int, rng: np.random.Generator) -> list[dict[str, Any]]:
    """Every start of every scenario of the module docstring on ``office`` (``trials`` each, drawn from
    ``rng``): one record per start that the map allows, with its success, heading error and the geometry
    it met (:func:`door_geometry`; a junction's kind and hallway widths for ``take_hallway``)."""
    from episodic_air.evaluation.building_trials import junction_kind

    rooms = sorted(office.rooms)
    out: list[dict[str, Any]] = []
    approaches = junction_approaches(office)
    stretches = box_stretches(office)
    for scenario in SCENARIOS:
        if (scenario == "take_hallway" and not approaches) or (scenario == "pass_box" and not stretches):
            continue  # no junction (no two doors on one hallway) on this map
        for _ in range(trials):
            if scenario == "pass_box":
                result, where = _pass_box(office, int(rng.integers(2**31)), rng, stretches)
                _record(out, scenario, result, {"hallway_width_m": where})
                continue
            if scenario == "exit+turn-box":
                noise_seed = int(rng.integers(2**31))
                room = int(rng.choice(rooms))
                _record(out, scenario, _exit_turn_box(office, noise_seed, rng, room), door_geometry(office, room))
                continue
            sim = simulation_with_noise(office, int(rng.integers(2**31)))
            if scenario == "take_hallway":
                good, err, (centre, before, after, start) = _take_hallway(office, sim, rng, approaches)
                reach = max(h.width for h in office.hallways) / 2.0 + 0.3  # just into the side hallway
                _record(out, scenario, (good, err), {
                    "junction": junction_kind(office, centre),
                    "hallway_width_m": _hallway_width(office, start[0], start[1], before),
                    "side_hallway_width_m": _hallway_width(office, centre[0] + reach * after[0],
                                                           centre[1] + reach * after[1], after)})
                continue
            room = int(rng.choice(rooms))
            door = office.door_of(room)
            geometry = door_geometry(office, room)
            if scenario == "exit-from-anywhere":
                r = office.rooms[room]
                pose = (float(rng.uniform(r.xmin + 0.6, r.xmax - 0.6)), float(rng.uniform(r.ymin + 0.6, r.ymax - 0.6)),
                        float(rng.uniform(-math.pi, math.pi)))
                status = drive_manoeuvre(sim, "exit_room", pose)
                t = sim.truth
                _record(out, scenario, (status is Status.DONE and office.in_hallway(t.x, t.y),
                                        abs(math.degrees(_wrap(t.yaw - math.atan2(door.normal[1], door.normal[0]))))),
                        geometry)
                continue
            if scenario == "take_door":
                ax, ay = _travel_axis(office, room)
                sign = float(rng.choice([-1.0, 1.0]))
                hx, hy = office.hallway_point(room)
                d = float(rng.uniform(1.0, 2.0))
                x, y = hx - sign * ax * d, hy - sign * ay * d
                others = [n for n in rooms if n != room and office.door_of(n).normal == door.normal
                          and math.dist(office.hallway_point(n), (hx, hy)) < d + 1.0]
                if not office.in_hallway(x, y) or others:
                    continue  # no clean approach from this side
                yaw = math.atan2(sign * ay, sign * ax) + math.radians(float(rng.uniform(-10, 10)))
                tx, ty = sign * ax, sign * ay
                side = "left" if tx * -door.normal[1] - ty * -door.normal[0] > 0 else "right"
                status = drive_manoeuvre(sim, f"take_door_{side}", (x, y, yaw))
                t = sim.truth
                inside = office.rooms[room].contains(t.x, t.y, margin=0.5)
                _record(out, scenario, (inside and status is not Status.FAILED,
                                        abs(math.degrees(_wrap(t.yaw - math.atan2(-door.normal[1], -door.normal[0]))))),
                        geometry)
                continue
            pose = (start_pose(office, room, rng) if scenario == "exit+turn"
                    else arrival_pose(office, room, rng))
            sides = _turn_sides(office, room)
            if not sides:
                continue
            first = drive_manoeuvre(sim, "exit_room", pose)
            side = str(rng.choice(list(sides)))
            second = drive_manoeuvre(sim, f"turn_{side}", None)
            t = sim.truth
            dx, dy = sides[side]
            err = abs(math.degrees(_wrap(t.yaw - math.atan2(dy, dx))))
            _record(out, scenario, (first is Status.DONE and second is Status.DONE and office.in_hallway(t.x, t.y)
                                    and err < 25.0, err), geometry)
    return out


SCENARIOS = ("exit+turn", "exit+turn-box", "exit-from-arrival", "exit-from-anywhere", "take_door", "take_hallway",
             "pass_box")
"""The scenarios of the module docstring, in the order their starts are drawn."""


def _scenario_rows(where: str, records: list[dict[str, Any]], scenarios: tuple[str, ...] = SCENARIOS,
                   skip_empty: bool = True) -> list[dict[str, Any]]:
    rows = []
    for scenario in scenarios:
        mine = [r for r in records if r["scenario"] == scenario]
        if not mine and skip_empty:
            continue
        rows.append({"map": where, "scenario": scenario, **_rate([r["ok"] for r in mine],
                                                                  [r["heading_error_deg"] for r in mine])})
    return rows


def measure_map(map_name: str | OfficeMap, trials: int, seed: int) -> list[dict[str, Any]]:
    """The rows of one map: each scenario of the module docstring, ``trials`` starts each."""
    office = load_map(map_name) if isinstance(map_name, str) else map_name
    records = measure_trials(office, trials, np.random.default_rng(seed))
    skipped = {"take_hallway"} if not junction_approaches(office) else set()
    skipped |= {"pass_box"} if not box_stretches(office) else set()
    present = tuple(s for s in SCENARIOS if s not in skipped)
    return _scenario_rows(office.name, records, present, skip_empty=False)


GEOMETRY_BANDS: dict[str, tuple[tuple[str, float, float], ...]] = {
    "hallway_width_m": (("1.6-2.2 m", 1.6, 2.2), ("2.2-2.8 m", 2.2, 2.8), ("2.8-3.5 m", 2.8, 3.5)),
    "door_width_m": (("0.8-1.0 m", 0.8, 1.0), ("1.0-1.2 m", 1.0, 1.2), ("1.2-1.5 m", 1.2, 1.5)),
    "room_width_m": (("3-4 m", 3.0, 4.0), ("4-5.5 m", 4.0, 5.5), ("5.5-7 m", 5.5, 7.0)),
    "door_offset_m": (("centred", 0.0, 0.25), ("off-centre", 0.25, math.inf)),
}
"""The geometry classes: each measured quantity's bands, ``(label, low, high)`` (m; low inclusive, the
last band's high too). A value outside every band is its own class, ``"< low"`` or ``"> high"``."""


def geometry_class(quantity: str, value: float) -> str:
    """The band of :data:`GEOMETRY_BANDS` that ``value`` of ``quantity`` falls in."""
    bands = GEOMETRY_BANDS[quantity]
    for i, (label, lo, hi) in enumerate(bands):
        if lo - 1e-9 <= value < hi or (i == len(bands) - 1 and lo - 1e-9 <= value <= hi + 1e-9):
            return label
    return f"< {bands[0][1]:g} m" if value < bands[0][1] else f"> {bands[-1][2]:g} m"


def class_rows(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per scenario and geometry class (each band of :data:`GEOMETRY_BANDS` a scenario's starts met, and the
    junction kind of ``take_hallway``): the starts, successes and their Wilson 95 % interval."""
    rows = []
    for scenario in SCENARIOS:
        mine = [r for r in records if r["scenario"] == scenario]
        for quantity in (*GEOMETRY_BANDS, "side_hallway_width_m", "junction"):
            groups: dict[str, list[dict[str, Any]]] = {}
            for r in mine:
                v = r.get(quantity)
                if v is None:
                    continue
                band = str(v) if quantity == "junction" else geometry_class(
                    "hallway_width_m" if quantity == "side_hallway_width_m" else quantity, float(v))
                groups.setdefault(band, []).append(r)
            for band in sorted(groups):
                g = groups[band]
                rows.append({"scenario": scenario, "class": quantity, "band": band,
                             **_rate([r["ok"] for r in g], [r["heading_error_deg"] for r in g])})
    return rows


def _building_task(task: tuple[int, int, int]) -> list[dict[str, Any]]:
    """Every scenario's starts on generated building ``seed`` (``(seed, trials, stream seed)``), each record
    naming its building."""
    from episodic_air.evaluation.building_trials import building

    seed, trials, stream = task
    office = building(seed)
    return [{"building": seed, **r} for r in measure_trials(office, trials, np.random.default_rng([stream, seed]))]


def measure_buildings(first: int, count: int, trials: int, seed: int, workers: int = 1) -> dict[str, Any]:
    """The scenarios on generated buildings ``first .. first + count - 1`` (``trials`` starts per scenario and
    building, from the stream ``[seed, building]``): rows per scenario over all buildings, rows per geometry
    class (:func:`class_rows`) and every start's record."""
    from episodic_air.experiments.runner import make_runner

    tasks = [(b, trials, seed) for b in range(first, first + count)]
    records = [r for block in make_runner(workers).map(_building_task, tasks) for r in block]
    where = f"buildings {first}-{first + count - 1}"
    return {"rows": _scenario_rows(where, records), "classes": class_rows(records), "trials": records}


def main(argv: list[str] | None = None) -> int:
    from episodic_air.evaluation.building_trials import TUNING_NOTE

    p = argparse.ArgumentParser(prog="python -m episodic_air.experiments.manoeuvres",
                                description="Each manoeuvre on its own, from a spread of poses, on the shipped maps "
                                            "or (--buildings) on generated buildings, by geometry class. "
                                            f"{TUNING_NOTE}.")
    p.add_argument("--trials", type=positive_int, default=30,
                   help="starts per map (or building) and scenario (default 30)")
    p.add_argument("--seed", type=nonneg_int, default=0, help="the starts' stream (default 0)")
    p.add_argument("--buildings", type=positive_int, default=None, metavar="N",
                   help="run on N generated buildings instead of the shipped maps")
    p.add_argument("--first-building", type=nonneg_int, default=None, metavar="B",
                   help="the first building seed (default 0, with --buildings only)")
    p.add_argument("--workers", type=positive_int, default=1, metavar="W",
                   help="worker processes for --buildings (default 1)")
    p.add_argument("--out", default="docs/manoeuvres.json", help="the JSON written (default docs/manoeuvres.json)")
    args = p.parse_args(argv)
    if args.first_building is not None and args.buildings is None:
        p.error("--first-building: only with --buildings N")
    if args.buildings is not None:
        first = args.first_building or 0
        result = measure_buildings(first, args.buildings, args.trials, args.seed, args.workers)
        for r in result["rows"]:
            print(f"{r['map']:16} {r['scenario']:18} {r['success']}/{r['trials']}  ci95 {r['ci95']}")
        for r in result["classes"]:
            print(f"  {r['scenario']:18} {r['class']:20} {r['band']:10} {r['success']}/{r['trials']}  ci95 {r['ci95']}")
        command = (f"python -m episodic_air.experiments.manoeuvres --buildings {args.buildings} --first-building "
                   f"{first} --trials {args.trials} --seed {args.seed} --out {args.out}")
        write_with_rows(Path(args.out), {"command": command, "bands": {k: [b[0] for b in v]
                                                                        for k, v in GEOMETRY_BANDS.items()},
                                         **result}, "rows")
        return 0
    rows = [r for name in MAPS.names() for r in measure_map(name, args.trials, args.seed)]
    for r in rows:
        print(f"{r['map']:10} {r['scenario']:18} {r['success']}/{r['trials']}  ci95 {r['ci95']}  "
              f"heading err median {r['heading_error_deg_median']} deg")
    command = (f"python -m episodic_air.experiments.manoeuvres --trials {args.trials} --seed {args.seed} "
               f"--out {args.out}")
    write_with_rows(Path(args.out), {"command": command, "rows": rows}, "rows")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
