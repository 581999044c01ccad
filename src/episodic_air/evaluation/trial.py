"""One trial of `episodic-air evaluate`: its demonstrations recorded once, then every controller.

A trial is a pure function of its seed (:func:`run_trial`): the demonstrations of the main route
(and, for ``errands``, of each leg of the plan) are recorded in the nominal world by the
ground-truth demonstrator, each with its own noise and start stream; then every controller, built
from those same demonstrations, drives every condition. Rows of the result are plain dicts (one per
controller, condition and leg), so that a process pool or Ray can carry them.
"""

from __future__ import annotations

import statistics
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from episodic_air.agent_config import behavior_table
from episodic_air.behavior.subsystem import BehaviorSubsystem, default_library
from episodic_air.config import AIRConfig
from episodic_air.controller import Demonstration
from episodic_air.episodes import RunRecord, run_leg
from episodic_air.errand_plan import errand_route
from episodic_air.errands import drive_legs
from episodic_air.evaluation.conditions import ERRANDS, ERRANDS_PLAN, make_trial
from episodic_air.evaluation.controllers import CONTROLLERS, TrialContext, air_builder
from episodic_air.logs.bag_writer import write_agent_bag, write_run_bag
from episodic_air.memory import EpisodicMemory
from episodic_air.planner import plan_route
from episodic_air.routes import Route, load_route
from episodic_air.seeding import Seeds
from episodic_air.task import Task, room_goal_name
from episodic_air.teaching import record_demonstrations
from episodic_air.world.maps import OfficeMap, load_map
from episodic_air.world.pioneer import OBS_DIM
from episodic_air.world.shortest_path import leg_floor
from episodic_air.world.simulation import GroundTruth

__all__ = ["TrialResult", "TrialSpec", "run_trial", "trial_rows", "truth_of"]


@dataclass(frozen=True)
class TrialResult:
    """One controller on one leg of one condition of one trial."""

    controller: str
    condition: str
    seed: int
    leg: int
    start_room: int | None
    goal_room: int
    success: bool
    path_length_m: float
    shortest_path_m: float
    time_s: float
    collisions: int
    events: int
    matching_us_median: float | None
    start_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    relocalisations: int | None = None
    """AIR's global re-localisations during the leg (``matching.relocalise``); None without a memory."""
    act_us_median: float | None = None
    """Median wall time of the controller's ``act`` per tick (µs): what choosing costs, for every controller."""

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class TrialSpec:
    """Everything a trial needs besides its seed (picklable: it crosses to worker processes)."""

    controllers: tuple[str, ...]
    conditions: tuple[str, ...]
    route: str = "room8_to_room2"
    demos: int = 5
    time_limit_s: float = 300.0
    config: AIRConfig | None = None
    errands_plan: tuple[int, ...] = ERRANDS_PLAN
    variants: tuple[tuple[str, AIRConfig], ...] = ()
    """Extra AIR controllers by name and configuration (the ablation's steps), run after ``controllers``."""
    record: str | None = None
    """A folder: every leg is also written there as a ROS 2 bag (``evaluate --record``)."""
    planned: tuple[str, int, int] | None = None
    """(map, start room, goal room): the main route planned from the map instead of ``route``."""

    def main_route(self) -> tuple[OfficeMap, Route]:
        """The map and the trial's main route (a route file, or planned from the map)."""
        if self.planned is not None:
            office = load_map(self.planned[0])
            return office, plan_route(office, self.planned[1], self.planned[2])
        route = load_route(self.route)
        return load_map(route.map), route

    def builders(self) -> list[tuple[str, Any]]:
        """(name, builder) of every controller of the trial: the registered ones, then the variants."""
        return [(n, CONTROLLERS[n]) for n in self.controllers] + [(n, air_builder(c)) for n, c in self.variants]


def _row(name: str, cond: str, seed: int, leg: int, start: int | None, goal: int, rec: RunRecord,
         office: OfficeMap, controller: Any) -> dict[str, Any]:
    med = statistics.median(rec.log.matching_s) * 1e6 if rec.log.matching_s else None
    act = statistics.median(rec.act_s) * 1e6 if rec.act_s else None
    row = TrialResult(name, cond, seed, leg, start, goal, bool(rec.success), rec.path_length_m,
                      leg_floor(office, rec.start_pose, goal), rec.time_s, rec.collisions, rec.log.events, med,
                      rec.start_pose, rec.log.relocalisations, act).as_dict()
    config = getattr(controller, "config", None)  # a peer's effective settings, for the record
    row["controller_config"] = config() if callable(config) else None
    return row


def _record(spec: TrialSpec, controller: Any, rec: RunRecord, behaviors: dict[int, Any], where: str) -> None:
    """``evaluate --record``: the leg as a ROS 2 bag (AIR's with its goal, sensors and beliefs)."""
    if spec.record is None:
        return
    path = Path(spec.record) / where
    agent = getattr(controller, "agent", None)
    if agent is not None:
        write_agent_bag(path, agent, rec)
    else:
        write_run_bag(path, rec, {i: b.name for i, b in behaviors.items()}, convention="demonstration")


def truth_of(sim: Any) -> Callable[[], GroundTruth]:
    """The operator's view of ``sim``: a callable reading its ground truth now."""
    return lambda: sim.truth


def run_trial(seed: int, spec: TrialSpec) -> list[dict[str, Any]]:
    """Every controller of ``spec`` under every condition of trial ``seed`` (see the module doc)."""
    office, route = spec.main_route()
    seeds = Seeds(seed)
    main = record_demonstrations(office, route, seeds, spec.demos, 0, spec.time_limit_s)
    main_routes = {room_goal_name(route.goal_room): route}
    legs: list[Route] = []
    lessons: list[list[Demonstration]] = []  # what is taught right before each leg (nothing if known)
    if ERRANDS in spec.conditions:
        taught: dict[tuple[int, int], list[Demonstration]] = {(route.start_room, route.goal_room): main}
        known: set[tuple[int, int]] = set()
        for i, (a, b) in enumerate(zip(spec.errands_plan, spec.errands_plan[1:], strict=False)):
            main_route = i == 0 and (a, b) == (route.start_room, route.goal_room)
            legs.append(route if main_route else errand_route(office, a, b, from_arrival=i > 0))
            if (a, b) not in taught:
                taught[(a, b)] = record_demonstrations(office, legs[-1], seeds, spec.demos, i + 1, spec.time_limit_s,
                                                       from_arrival=i > 0)
            lessons.append([] if (a, b) in known else taught[(a, b)])
            known.add((a, b))
    rows: list[dict[str, Any]] = []
    behavior_ids = behavior_table(EpisodicMemory(OBS_DIM), default_library())[1]
    for name, build in spec.builders():
        for cond in spec.conditions:
            if cond == ERRANDS:
                trial = make_trial(office, spec.errands_plan[0], spec.errands_plan[1], seed, cond)
                sim = trial.simulation(office)
                ctx = TrialContext(office, seeds, lessons, {room_goal_name(r.goal_room): r for r in legs},
                                   truth_of(sim), spec.config)
                controller = build(ctx)
                recs = drive_legs(sim, office, legs, controller, behavior_ids, seeds, trial.pose,  # type: ignore[arg-type]
                                  time_limit_s=spec.time_limit_s)
                for i, (leg, rec) in enumerate(zip(legs, recs, strict=True)):
                    rows.append(_row(name, cond, seed, i, leg.start_room, leg.goal_room, rec, office, controller))
                    _record(spec, controller, rec, behavior_ids, f"{name}/{cond}/seed{seed}_leg{i + 1}")
                continue
            trial = make_trial(office, route.start_room, route.goal_room, seed, cond)
            sim = trial.simulation(office)
            ctx = TrialContext(office, seeds, [main], main_routes, truth_of(sim), spec.config)
            task = Task(office, route.goal_room, trial.pose, route.start_room, spec.time_limit_s, route.goal_depth)
            controller = build(ctx)
            rec = run_leg(sim, task, controller, BehaviorSubsystem(), behavior_ids)
            start = route.start_room if cond != "kidnapped" else None
            rows.append(_row(name, cond, seed, 0, start, route.goal_room, rec, office, controller))
            _record(spec, controller, rec, behavior_ids, f"{name}/{cond}/seed{seed}")
    return rows


def trial_rows(args: tuple[int, TrialSpec]) -> list[dict[str, Any]]:
    """:func:`run_trial` on one ``(seed, spec)`` pair (the runners map one-argument functions)."""
    return run_trial(*args)

