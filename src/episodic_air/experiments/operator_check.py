"""The operator's ceiling on generated buildings: planned demonstrations, and the first manoeuvre that went wrong.

``python -m episodic_air.experiments.operator_check --buildings 20 --first-building 0 --out F.json`` takes
building seeds ``B .. B + N - 1`` (:func:`episodic_air.evaluation.building_trials.building`), draws
``--pairs`` ordered room pairs from each building's ``pairs`` stream (``--all-pairs``: every pair) and lets
the ground-truth demonstrator drive each planned route (:func:`~episodic_air.planner.plan_route`) exactly as
``episodic-air train --map M --from A --to B`` records a demonstration
(:func:`~episodic_air.demonstration.demonstrate_leg`: the manoeuvres see only the sonars, ground truth only
says when a leg ends), with the runs' sonar noise and dropouts, from two starts: the start room's centre
(+-0.3 m, +-15 deg, facing the door) and an arrival pose (:func:`~episodic_air.teaching.arrival_pose`, as an
errand's next leg starts). Each run's noise and start come from ``Seeds(building).demonstration(kind,
route_key(A, B))`` (kind 0 centre, 1 arrival), so one building seed and pair reproduce the run (``--pair
A,B``).

A row per run: the building seed and topology, the pair, the start kind, reached, the path length, the
floor under it (:func:`~episodic_air.world.shortest_path.leg_floor`) and their ratio, the route's geometry
(:func:`~episodic_air.evaluation.building_trials.route_facts`), and ``first_wrong``: the first leg that went
wrong, judged on ground truth as each leg ends --

* a manoeuvre reported ``failed``;
* ``exit_room`` ended with the robot's centre not past the start door's line, or heading more than
  :data:`EXIT_TOL_DEG` off the door's outward normal;
* a turn onto a hallway (``turn_*``, ``take_hallway_*``) ended off the hallway floor or more than
  :data:`TURN_TOL_DEG` off the route's next direction of travel;
* ``follow_hallway`` ended off the hallway floor or more than :data:`FOLLOW_TOL_DEG` off its direction;
* the robot entered a room that is neither the start nor the goal (0.3 m inside its walls);
* the run ran out of time in the leg (``timed out``);

with the leg's index and behavior, its start pose and the pose at the failure (m, m, deg). The summary
gives the reach rate and the share of runs that reached within 1.5x the floor, each with its Wilson
95 % interval, overall, by topology and by start kind, and the first wrong manoeuvres counted.
Buildings run on a process pool (``--workers``); ``--trace`` prints each failure on one line;
``--quick`` ends each run at its first wrong leg (not reached), for a fast look while tuning.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from episodic_air.arg_types import nonneg_int, positive_int
from episodic_air.behavior.status import Status
from episodic_air.demonstration import Demonstrator
from episodic_air.evaluation.building_trials import TUNING_NOTE, building, building_rng, room_pairs, route_facts
from episodic_air.evaluation.stats import wilson_ci95
from episodic_air.routes import Route
from episodic_air.world.office_map import OfficeMap
from episodic_air.world.simulation import GroundTruth, Pose

__all__ = ["EXIT_TOL_DEG", "FOLLOW_TOL_DEG", "START_KINDS", "TURN_TOL_DEG", "CheckSettings", "LegJudge", "StopRun",
           "TracingDemonstrator", "check_building", "first_wrong", "main", "route_key", "summarise", "trace_line"]

START_KINDS = ("centre", "arrival")
"""The two starts of every pair: the room's centre facing its door, and where an arriving robot stands."""
TURN_TOL_DEG = 25.0
"""A turn onto a hallway that ends further than this off the route's direction of travel went wrong."""
EXIT_TOL_DEG = 45.0
"""``exit_room`` that ends further than this off the door's outward normal went wrong."""
FOLLOW_TOL_DEG = 45.0
"""``follow_hallway`` that ends further than this off its stretch's direction went wrong."""
ROOM_MARGIN_M = 0.3
"""How far inside another room's walls the robot's centre must be to have entered it."""


class CheckSettings(NamedTuple):
    """What each building's task runs (picklable: it travels to the pool's workers)."""

    pairs: int | None = 4
    """Room pairs per building (``None``: every ordered pair)."""
    topology: str | None = None
    time_limit_s: float = 300.0
    only_pair: tuple[int, int] | None = None
    """Drive this pair only (a failure replayed), instead of drawing pairs."""
    start_kinds: tuple[str, ...] = START_KINDS
    stop_at_wrong: bool = False
    """End each run at its first wrong leg (counted not reached): a quick look while tuning."""


def route_key(start_room: int, goal_room: int) -> int:
    """The route key of a pair's demonstration streams: ``1000 * A + B`` (rooms below 1000)."""
    return 1000 * start_room + goal_room


def _wrap_deg(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


def _pose(p: Sequence[float]) -> list[float]:
    return [round(float(p[0]), 3), round(float(p[1]), 3), round(math.degrees(float(p[2])), 1)]


class StopRun(Exception):
    """Raised by a :class:`TracingDemonstrator` told to stop a run at its first wrong leg."""


class TracingDemonstrator(Demonstrator):
    """The demonstrator, keeping at every tick the leg before and after its switch, the pose and the
    reactive layer's report (``trace``), judged leg by leg as it goes (``judge``: a :class:`LegJudge`);
    ``stop_at_wrong``: raise :class:`StopRun` at the first wrong leg instead of driving on."""

    def __init__(self, route: Route, office_map: OfficeMap, stop_at_wrong: bool = False) -> None:
        super().__init__(route, office_map)
        self.stop_at_wrong = stop_at_wrong
        self.trace: list[tuple[int, int, Pose, Status]] = []
        self.judge: LegJudge | None = None

    def reset(self) -> None:
        super().reset()
        self.trace, self.judge = [], None

    def behavior(self, truth: GroundTruth, status: Status = Status.RUNNING) -> tuple[str, bool]:
        before = self.leg
        name, switched = super().behavior(truth, status)
        pose = (truth.x, truth.y, truth.yaw)
        self.trace.append((before, self.leg, pose, status))
        if self.judge is None:
            self.judge = LegJudge(self.map, self.route, pose)
        if self.judge.see(before, self.leg, pose, status) is not None and self.stop_at_wrong:
            raise StopRun
        return name, switched


def _directions(office: OfficeMap, route: Route) -> list[tuple[float, float] | None]:
    """The direction of travel each leg should end facing (unit axis vector; ``None``: not judged)."""
    from episodic_air.planner import hallway_route

    poly = hallway_route(office, route.start_room, route.goal_room)
    travels = [tuple(float(v) for v in np.sign(q - p)) for p, q in zip(poly, poly[1:], strict=False)]
    turns = [leg for leg in route.legs if leg.behavior.startswith(("turn_", "take_hallway_"))]
    known = len(turns) == len(travels)
    door = office.door_of(route.start_room)
    out: list[tuple[float, float] | None] = []
    k, heading = 0, None
    for leg in route.legs:
        if leg.behavior == "exit_room":
            out.append((door.normal[0], door.normal[1]))
        elif leg.behavior.startswith(("turn_", "take_hallway_")):
            heading = travels[k] if known and k < len(travels) else None
            out.append(heading)  # type: ignore[arg-type]
            k += 1
        elif leg.behavior == "follow_hallway":
            out.append(heading)  # type: ignore[arg-type]
        else:
            out.append(None)
    return out


def _leg_end_problem(office: OfficeMap, route: Route, leg: int, pose: Pose,
                     direction: tuple[float, float] | None) -> tuple[str, str, float | None] | None:
    """Why leg ``leg`` of ``route``, ended at ``pose``, went wrong: its kind, the reason and the heading error
    (deg); ``None`` if it did not."""
    name = route.legs[leg].behavior
    err = None if direction is None else abs(_wrap_deg(math.degrees(pose[2] - math.atan2(direction[1],
                                                                                          direction[0]))))
    if name == "exit_room":
        door = office.door_of(route.start_room)
        past = (pose[0] - door.center[0]) * door.normal[0] + (pose[1] - door.center[1]) * door.normal[1]
        if past < 0.0:
            room = office.room_at(pose[0], pose[1])
            where = "the start room" if room == route.start_room else f"room {room}" if room else "no room"
            return "inside the door", f"ended {-past:.2f} m short of the door's line, in {where}", err
        if err is not None and err > EXIT_TOL_DEG:
            return "off heading", f"ended {err:.0f} deg off the door's normal", err
        return None
    tol = TURN_TOL_DEG if name.startswith(("turn_", "take_hallway_")) else FOLLOW_TOL_DEG
    if name.startswith(("turn_", "take_hallway_", "follow_hallway")):
        if not office.in_hallway(pose[0], pose[1]):
            return "off the hallway", "ended off the hallway floor", err
        if err is not None and err > tol:
            return "off heading", f"ended {err:.0f} deg off the route's direction", err
    return None


class LegJudge:
    """Judges a run tick by tick (see the module doc): :meth:`see` each tick's ``(leg before, leg after,
    pose, report)``, :meth:`end` when the run ends; ``wrong`` is the first wrong leg, once found."""

    def __init__(self, office: OfficeMap, route: Route, start: Pose) -> None:
        self.office, self.route, self.start = office, route, start
        self.directions = _directions(office, route)
        self.leg_start: dict[int, Pose] = {0: start}
        self.known = {route.start_room, route.goal_room}
        self.tick = -1
        self.last: tuple[int, int, Pose, Status] = (0, 0, start, Status.RUNNING)
        self.wrong: dict[str, Any] | None = None

    def _found(self, leg: int, kind: str, reason: str, pose: Pose, err: float | None = None) -> dict[str, Any]:
        self.wrong = {"leg": leg, "behavior": self.route.legs[leg].behavior, "kind": kind, "reason": reason,
                      "tick": self.tick, "leg_start_pose": _pose(self.leg_start.get(leg, self.start)),
                      "pose": _pose(pose), "heading_error_deg": None if err is None else round(err, 1)}
        return self.wrong

    def see(self, before: int, after: int, pose: Pose, status: Status) -> dict[str, Any] | None:
        """One tick; the first wrong leg (this tick's or an earlier one), ``None`` while none is."""
        if self.wrong is not None:
            return self.wrong
        self.tick += 1
        self.last = (before, after, pose, status)
        if status is Status.FAILED:
            return self._found(before, "failed", "the manoeuvre reported failed", pose)
        for leg in range(before, after):
            problem = _leg_end_problem(self.office, self.route, leg, pose, self.directions[leg])
            if problem is not None:
                return self._found(leg, problem[0], problem[1], pose, problem[2])
            self.leg_start[leg + 1] = pose
        room = self.office.room_at(pose[0], pose[1], ROOM_MARGIN_M)
        if room is not None and room not in self.known:
            return self._found(before, "wrong room", f"entered room {room}", pose)
        return None

    def end(self, reached: bool) -> dict[str, Any] | None:
        """The run ended (``reached`` or not): the first wrong leg, a time-out in the last leg if none was."""
        if self.wrong is None and not reached:
            self.tick = max(self.tick, 0)
            return self._found(self.last[1], "timed out", "the time limit passed in this leg", self.last[2])
        return self.wrong


def first_wrong(office: OfficeMap, route: Route, trace: Sequence[tuple[int, int, Pose, Status]], start: Pose,
                reached: bool) -> dict[str, Any] | None:
    """The first leg of a run that went wrong (see the module doc), from the demonstrator's ``trace``;
    ``None`` when every leg ended as the route wants and the run reached the goal."""
    judge = LegJudge(office, route, start)
    for entry in trace:
        if judge.see(*entry) is not None:
            return judge.wrong
    return judge.end(reached)


def _drive(office: OfficeMap, route: Route, seed: int, kind: str, time_limit_s: float,
           stop_at_wrong: bool = False) -> dict[str, Any]:
    """One planned demonstration of ``route`` from start ``kind``: the row's measured part (``stop_at_wrong``:
    the run ends at its first wrong leg, not reached)."""
    from episodic_air.agent_config import behavior_table
    from episodic_air.behavior.subsystem import default_library
    from episodic_air.demonstration import demonstrate_leg
    from episodic_air.memory import EpisodicMemory
    from episodic_air.robot import OBS_DIM
    from episodic_air.seeding import Seeds
    from episodic_air.teaching import arrival_pose
    from episodic_air.world.noisy import noisy_simulation
    from episodic_air.world.shortest_path import leg_floor
    from episodic_air.world.simulation import start_pose

    ids, by_id = behavior_table(EpisodicMemory(OBS_DIM), default_library())
    s = Seeds(seed).demonstration(START_KINDS.index(kind), route_key(route.start_room, route.goal_room))
    where = arrival_pose if kind == "arrival" else start_pose
    start = where(office, route.start_room, s.rng("start"))
    dem = TracingDemonstrator(route, office, stop_at_wrong)
    sim = noisy_simulation(office, s)
    try:
        rec = demonstrate_leg(sim, route, office, start, ids, by_id, time_limit_s, dem)
        reached, time_s, length, collisions = bool(rec.success), rec.time_s, rec.path_length_m, rec.collisions
    except StopRun:
        t = sim.truth
        reached, time_s, length, collisions = False, t.time, t.distance, t.collisions
    floor = leg_floor(office, start, route.goal_room)
    ratio = length / floor if floor > 0 else None
    assert dem.judge is not None
    return {"reached": reached, "time_s": round(time_s, 2), "path_length_m": round(length, 3),
            "shortest_path_m": round(floor, 3), "ratio": None if ratio is None else round(ratio, 3),
            "within_1p5": bool(reached and ratio is not None and ratio <= 1.5), "collisions": collisions,
            "start_pose": _pose(start), "last_leg": dem.leg, "stopped_at_first_wrong": dem.judge.wrong is not None
            and stop_at_wrong, "first_wrong": dem.judge.end(reached)}


def _topology(office: OfficeMap, asked: str | None) -> str | None:
    try:
        from episodic_air.buildings import building_facts

        return str(building_facts(office).get("topology", asked))
    except (ImportError, KeyError, TypeError, ValueError, AttributeError):
        return asked


def check_building(task: tuple[int, CheckSettings]) -> list[dict[str, Any]]:
    """Every run of building ``seed`` (see the module doc): one row per pair and start kind."""
    from episodic_air.planner import plan_route
    from episodic_air.routes import RouteError

    seed, settings = task
    office = building(seed, settings.topology)
    topology = _topology(office, settings.topology)
    pairs = ([settings.only_pair] if settings.only_pair is not None
             else room_pairs(office, building_rng(seed, "pairs"), settings.pairs))
    rows: list[dict[str, Any]] = []
    for a, b in pairs:
        base = {"building": seed, "topology": topology, "map": office.name, "start_room": a, "goal_room": b}
        try:
            route = plan_route(office, a, b)
            facts: dict[str, Any] | str = route_facts(office, a, b)
        except (RouteError, ValueError) as exc:
            for kind in settings.start_kinds:
                rows.append({**base, "start_kind": kind, "reached": False, "within_1p5": False, "legs": [],
                             "first_wrong": {"leg": None, "behavior": None, "kind": "no plan",
                                                             "reason": str(exc)}})
            continue
        for kind in settings.start_kinds:
            run = _drive(office, route, seed, kind, settings.time_limit_s, settings.stop_at_wrong)
            rows.append({**base, "start_kind": kind, **run, "legs": [leg.behavior for leg in route.legs],
                         "facts": facts})
    return rows


def _rates(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    n = len(rows)
    k = sum(bool(r["reached"]) for r in rows)
    w = sum(bool(r["within_1p5"]) for r in rows)
    ratios = [r["ratio"] for r in rows if r["reached"] and r.get("ratio") is not None]
    return {"runs": n, "reached": k, "reach_rate": round(k / n, 4) if n else None,
            "reach_ci95": [round(v, 4) for v in wilson_ci95(k, n)], "within_1p5": w,
            "within_1p5_rate": round(w / n, 4) if n else None,
            "within_1p5_ci95": [round(v, 4) for v in wilson_ci95(w, n)],
            "ratio_median": round(float(np.median(ratios)), 3) if ratios else None}


def summarise(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Reach rate and share within 1.5x the floor (Wilson 95 %), overall, by topology and by start kind;
    the first wrong manoeuvres counted by behavior and by reason."""
    wrongs = [r["first_wrong"] for r in rows if r.get("first_wrong")]
    reasons = Counter(f"{w['behavior']}: {w['kind']}" for w in wrongs)
    return {
        "overall": _rates(rows),
        "by_topology": {t: _rates([r for r in rows if r["topology"] == t])
                        for t in sorted({str(r["topology"]) for r in rows})},
        "by_start_kind": {k: _rates([r for r in rows if r["start_kind"] == k])
                          for k in dict.fromkeys(r["start_kind"] for r in rows)},
        "first_wrong_by_behavior": dict(Counter(str(w["behavior"]) for w in wrongs).most_common()),
        "first_wrong_by_reason": dict(reasons.most_common()),
    }


def trace_line(row: dict[str, Any], topology_option: str | None) -> str:
    """One failure (or detour) on one line, with the command that replays it."""
    w = row["first_wrong"] or {}
    topo = f" --topology {topology_option}" if topology_option else ""
    replay = (f"python -m episodic_air.experiments.operator_check --buildings 1 --first-building {row['building']}"
              f"{topo} --pair {row['start_room']},{row['goal_room']} --start {row['start_kind']} --trace "
              f"--out /tmp/replay.json")
    verdict = "reached" if row["reached"] else "NOT reached"
    ratio = f" ratio {row['ratio']}" if row["reached"] and row.get("ratio") is not None else ""
    return (f"building {row['building']} ({row['topology']}) {row['start_room']}->{row['goal_room']} "
            f"{row['start_kind']}: {verdict}{ratio}; first wrong: leg {w.get('leg')} {w.get('behavior')} "
            f"{w.get('kind')}: {w.get('reason')} (leg start {w.get('leg_start_pose')}, at {w.get('pose')}, "
            f"tick {w.get('tick')})"
            f"\n    replay: {replay}")


def _pair(text: str) -> tuple[int, int]:
    parts = text.split(",")
    try:
        a, b = (int(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two room numbers A,B, got {text!r}") from None
    if a == b:
        raise argparse.ArgumentTypeError(f"expected two different rooms, got {text!r}")
    return a, b


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m episodic_air.experiments.operator_check",
                                description="The ground-truth operator's planned demonstrations on generated "
                                            f"buildings: reach rate, path ratio, the first manoeuvre that went wrong. "
                                            f"{TUNING_NOTE}.")
    p.add_argument("--buildings", type=positive_int, required=True, metavar="N", help="how many buildings")
    p.add_argument("--first-building", type=nonneg_int, default=0, metavar="B", help="the first building seed")
    p.add_argument("--pairs", type=positive_int, default=4, metavar="K",
                   help="ordered room pairs per building, drawn from the building's stream (default 4)")
    p.add_argument("--all-pairs", action="store_true", help="every ordered room pair of each building")
    p.add_argument("--pair", type=_pair, default=None, metavar="A,B", help="only this pair (replay a failure)")
    p.add_argument("--topology", default=None, metavar="T",
                   help="generate every building with this hallway topology (straight, L, T, plus, U, H)")
    p.add_argument("--start", choices=(*START_KINDS, "both"), default="both",
                   help="which starts to drive (default both)")
    p.add_argument("--time-limit", type=positive_int, default=300, metavar="S", help="simulated s per run (300)")
    p.add_argument("--workers", type=positive_int, default=2, metavar="W", help="worker processes (default 2)")
    p.add_argument("--trace", action="store_true", help="print each run that went wrong, with its replay command")
    p.add_argument("--quick", action="store_true",
                   help="end each run at its first wrong leg (counted not reached; a run that would have "
                        "recovered is missed): several times faster while most runs fail")
    p.add_argument("--out", required=True, metavar="F.json", help="the JSON written")
    args = p.parse_args(argv)
    if args.topology is not None:
        from episodic_air.buildings import TOPOLOGIES

        if args.topology not in TOPOLOGIES:
            p.error(f"--topology: expected one of {', '.join(TOPOLOGIES)}, got {args.topology!r}")
    out = Path(args.out)
    if not out.parent.is_dir():
        p.error(f"--out: no directory {out.parent}")
    from episodic_air.experiments.runner import make_runner

    settings = CheckSettings(None if args.all_pairs else args.pairs, args.topology, float(args.time_limit), args.pair,
                             START_KINDS if args.start == "both" else (args.start,), args.quick)
    seeds = range(args.first_building, args.first_building + args.buildings)
    t0 = time.perf_counter()
    rows = [r for block in make_runner(args.workers).map(check_building, [(s, settings) for s in seeds])
            for r in block]
    wall = time.perf_counter() - t0
    summary = summarise(rows)
    command = "python -m episodic_air.experiments.operator_check " + " ".join(argv if argv is not None else
                                                                             __import__("sys").argv[1:])
    result = {"command": command, "buildings": list(seeds), "settings": settings._asdict(),
              "tolerances_deg": {"turn": TURN_TOL_DEG, "exit": EXIT_TOL_DEG, "follow": FOLLOW_TOL_DEG},
              "wall_s": round(wall, 1), "summary": summary, "rows": rows}
    out.write_text(json.dumps(result, indent=1) + "\n")
    if args.trace:
        for r in rows:
            if r.get("first_wrong") is not None:
                print(trace_line(r, args.topology))
    o = summary["overall"]
    print(f"operator: reached {o['reached']}/{o['runs']} ({o['reach_rate']:.0%}, 95% {o['reach_ci95']}), "
          f"within 1.5x {o['within_1p5']}/{o['runs']} ({o['within_1p5_rate']:.0%}) in {wall:.0f} s")
    for t, r in summary["by_topology"].items():
        print(f"  {t:9s} reached {r['reached']}/{r['runs']} {r['reach_ci95']}, within 1.5x {r['within_1p5']}")
    print(f"  first wrong: {summary['first_wrong_by_behavior']}")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
