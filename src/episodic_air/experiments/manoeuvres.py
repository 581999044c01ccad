"""Each manoeuvre on its own, in the simulator, from a spread of poses: success rate and end heading.

``python -m episodic_air.experiments.manoeuvres --trials 30 --out docs/manoeuvres.json`` runs, on every
shipped map (sonar noise and dropouts as in ``evaluate``):

* ``exit+turn`` -- from a room's centre (+-0.3 m, +-15 deg facing the door, as a demonstration
  starts) ``exit_room`` then the turn onto the hallway toward a random side where the hallway runs
  on for 3 m or more (a route never turns toward a dead end); success: both done, the
  robot in the hallway, heading within 25 deg of the hallway's axis;
* ``exit-from-arrival`` -- the same from where a robot that just arrived stands (1.1-1.4 m inside
  the door, facing into the room, as an errand's next leg starts);
* ``exit+turn-box`` -- ``exit+turn`` from a room's centre with a 0.4 m box 0.6 m off the hallway's
  centre line (either side, as ``perturbed`` places one), 1.5-2.5 m from the door along the way the
  turn goes (not from a door with another across the hallway): one forward sonar reads the box when
  the robot faces along the hallway;
* ``exit-from-anywhere`` -- ``exit_room`` alone from anywhere in a room at least 0.6 m from its
  walls, facing anywhere (a robot that took a wrong door, or was put down in a room); success:
  done with the robot in the hallway (the heading error is against the door's outward normal);
* ``take_door`` -- from the hallway 1.0-2.0 m before a door (heading along the hallway +-10 deg,
  no other opening on the door's side in between), the side-door manoeuvre; success: done (or
  arrived 1 m inside the room) with the heading error against the door's inward normal reported;
* ``take_hallway`` -- at a junction, from where the planner starts the side-hallway manoeuvre
  (:func:`~episodic_air.planner.opening_lead`) to 1 m before it or 0.3 m past it (+-0.25 m across,
  heading along the hallway +-10 deg), every junction turn of every planned route of the map;
  success: done, then 4 s of ``follow_hallway`` carry the robot at least 0.8 m along the new
  hallway, heading within 25 deg of its axis (the error reported is at done);
* ``pass_box`` -- ``follow_hallway`` (a plain behavior) past a 0.4 m box standing 0.6 m off the
  hallway's centre line between two neighbouring doors, within a quarter of the way from
  half-way (as ``evaluate``'s ``perturbed`` places it), from 2.5-3.5 m before it (+-0.3 m
  across, heading along the hallway +-15 deg), the drive's speed scaled by 0.7-1.3; success:
  within 60 s the robot is 1.5 m past the box, in the hallway, heading within 45 deg of the way
  it was going (the error reported).

Every start is drawn from the trial's own stream; rows carry Wilson 95 % intervals.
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
from episodic_air.planner import hallway_route, plan_route
from episodic_air.teaching import arrival_pose
from episodic_air.world.maps import MAPS, OfficeMap, load_map
from episodic_air.world.noisy import simulation_with_noise
from episodic_air.world.office_map import Obstacle
from episodic_air.world.simulation import OfficeSimulation, Pose, start_pose

__all__ = ["drive_manoeuvre", "main", "measure_map"]

FAR_TICKS = 400  # 40 s: far longer than any manoeuvre takes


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


def _take_hallway(office: OfficeMap, sim: OfficeSimulation, rng: np.random.Generator,
                  approaches: list[Any]) -> tuple[bool, float]:
    centre, before, after, lead = approaches[int(rng.integers(len(approaches)))]
    axis = 0 if before[0] else 1
    along = lead - before[axis] * float(rng.uniform(-0.3, 1.0))
    across = centre[1 - axis] + float(rng.uniform(-0.25, 0.25))
    x, y = (along, across) if axis == 0 else (across, along)
    yaw = math.atan2(before[1], before[0]) + math.radians(float(rng.uniform(-10, 10)))
    side = "left" if before[0] * after[1] - before[1] * after[0] > 0 else "right"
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
    return status is Status.DONE and err < 25.0 and moved >= 0.8 and office.in_hallway(t.x, t.y), err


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
              stretches: list[tuple[tuple[float, float], tuple[float, float]]]) -> tuple[bool, float] | None:
    a, b = stretches[int(rng.integers(len(stretches)))]
    if rng.random() < 0.5:
        a, b = b, a
    length = math.dist(a, b)
    ux, uy = (b[0] - a[0]) / length, (b[1] - a[1]) / length  # the travel direction
    nx, ny = -uy, ux
    side = float(rng.choice([-1.0, 1.0]))
    shift = float(rng.uniform(-0.25, 0.25)) * length / 2.0  # as perturbed: within a quarter of mid-way
    cx, cy = (a[0] + b[0]) / 2.0 + shift * ux, (a[1] + b[1]) / 2.0 + shift * uy  # the box, on the centre line
    bx, by = cx + side * 0.6 * nx, cy + side * 0.6 * ny
    back, across = float(rng.uniform(2.5, 3.5)), float(rng.uniform(-0.3, 0.3))
    x, y = cx - back * ux + across * nx, cy - back * uy + across * ny
    if not (office.in_hallway(x, y) and office.in_hallway(cx + 1.5 * ux, cy + 1.5 * uy)):
        return None  # the hallway does not run on 3 m before and 1.5 m past the box here
    box = Obstacle(center=(bx, by), size=(0.4, 0.4), yaw=float(rng.uniform(0, math.pi / 2)))
    sim = simulation_with_noise(office, seed, speed_scale=float(rng.uniform(0.7, 1.3)), extra_obstacles=(box,))
    travel = math.atan2(uy, ux)
    obs = sim.reset((x, y, travel + math.radians(float(rng.uniform(-15, 15)))))
    lib, bs = default_library(), BehaviorSubsystem()
    for _ in range(600):  # 60 s
        obs = sim.step(*bs.drive(lib["follow_hallway"], bs.sense(obs)))
        t = sim.truth
        if (t.x - cx) * ux + (t.y - cy) * uy >= 1.5:
            break
    t = sim.truth
    err = abs(math.degrees(_wrap(t.yaw - travel)))
    past = (t.x - cx) * ux + (t.y - cy) * uy >= 1.5
    return past and office.in_hallway(t.x, t.y) and err < 45.0, err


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
    along, off = float(rng.uniform(1.5, 2.5)), float(rng.choice([-1.0, 1.0])) * 0.6
    box = Obstacle(center=(hx + along * dx - off * nx, hy + along * dy - off * ny), size=(0.4, 0.4),
                   yaw=float(rng.uniform(0, math.pi / 2)))
    sim = simulation_with_noise(office, seed, extra_obstacles=(box,))
    first = drive_manoeuvre(sim, "exit_room", start_pose(office, room, rng))
    second = drive_manoeuvre(sim, f"turn_{side}", None)
    t = sim.truth
    err = abs(math.degrees(_wrap(t.yaw - math.atan2(dy, dx))))
    return first is Status.DONE and second is Status.DONE and office.in_hallway(t.x, t.y) and err < 25.0, err


def measure_map(map_name: str, trials: int, seed: int) -> list[dict[str, Any]]:
    """The rows of one map: each scenario of the module docstring, ``trials`` starts each."""
    office = load_map(map_name)
    rng = np.random.default_rng(seed)
    rooms = sorted(office.rooms)
    rows = []
    approaches = junction_approaches(office)
    stretches = box_stretches(office)
    for scenario in ("exit+turn", "exit+turn-box", "exit-from-arrival", "exit-from-anywhere", "take_door",
                     "take_hallway", "pass_box"):
        ok: list[bool] = []
        errors: list[float] = []
        if (scenario == "take_hallway" and not approaches) or (scenario == "pass_box" and not stretches):
            continue  # no junction (no two doors on one hallway) on this map
        for _ in range(trials):
            if scenario == "pass_box":
                result = _pass_box(office, int(rng.integers(2**31)), rng, stretches)
                if result is not None:
                    ok.append(result[0])
                    errors.append(result[1])
                continue
            if scenario == "exit+turn-box":
                result = _exit_turn_box(office, int(rng.integers(2**31)), rng, int(rng.choice(rooms)))
                if result is not None:
                    ok.append(result[0])
                    errors.append(result[1])
                continue
            sim = simulation_with_noise(office, int(rng.integers(2**31)))
            if scenario == "take_hallway":
                good, err = _take_hallway(office, sim, rng, approaches)
                ok.append(good)
                errors.append(err)
                continue
            room = int(rng.choice(rooms))
            door = office.door_of(room)
            if scenario == "exit-from-anywhere":
                r = office.rooms[room]
                pose = (float(rng.uniform(r.xmin + 0.6, r.xmax - 0.6)), float(rng.uniform(r.ymin + 0.6, r.ymax - 0.6)),
                        float(rng.uniform(-math.pi, math.pi)))
                status = drive_manoeuvre(sim, "exit_room", pose)
                t = sim.truth
                ok.append(status is Status.DONE and office.in_hallway(t.x, t.y))
                errors.append(abs(math.degrees(_wrap(t.yaw - math.atan2(door.normal[1], door.normal[0])))))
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
                ok.append(inside and status is not Status.FAILED)
                errors.append(abs(math.degrees(_wrap(t.yaw - math.atan2(-door.normal[1], -door.normal[0])))))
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
            errors.append(err)
            ok.append(first is Status.DONE and second is Status.DONE and office.in_hallway(t.x, t.y) and err < 25.0)
        rows.append({"map": map_name, "scenario": scenario, **_rate(ok, errors)})
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m episodic_air.experiments.manoeuvres",
                                description="Each manoeuvre on its own, from a spread of poses.")
    p.add_argument("--trials", type=positive_int, default=30, help="starts per map and scenario (default 30)")
    p.add_argument("--seed", type=nonneg_int, default=0, help="the starts' stream (default 0)")
    p.add_argument("--out", default="docs/manoeuvres.json", help="the JSON written (default docs/manoeuvres.json)")
    args = p.parse_args(argv)
    if args.trials < 1:
        p.error(f"--trials: expected an integer >= 1, got {args.trials}")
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
