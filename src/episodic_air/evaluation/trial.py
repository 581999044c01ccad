"""One trial of `episodic-air evaluate`: its demonstrations recorded once, then every controller.

A trial is a pure function of its seed and its :class:`~episodic_air.evaluation.spec.EvaluationSpec`
(:func:`run_trial`): the demonstrations of the main route (and, for ``errands``, of each leg of the
plan) are recorded in the nominal world by the ground-truth demonstrator, each with its own noise and
start stream; then every controller, built from those same demonstrations, drives every condition's
plan of legs (:mod:`~episodic_air.evaluation.plans`). Rows of the result are plain dicts (one per
controller, condition and leg), so that a process pool or Ray can carry them.
"""

from __future__ import annotations

import statistics
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from episodic_air.agent_config import behavior_table
from episodic_air.behavior.subsystem import default_library
from episodic_air.episodes import RunRecord, drive_legs
from episodic_air.evaluation.controllers import CONTROLLERS, TrialContext, air_builder
from episodic_air.evaluation.plans import TrialPlan, trial_plans
from episodic_air.evaluation.spec import ERRAND_CONDITIONS, EvaluationSpec
from episodic_air.logs.bag_writer import write_agent_bag, write_run_bag
from episodic_air.memory import EpisodicMemory
from episodic_air.seeding import Seeds
from episodic_air.world.maps import OfficeMap
from episodic_air.world.pioneer import OBS_DIM
from episodic_air.world.shortest_path import leg_floor
from episodic_air.world.simulation import GroundTruth

__all__ = ["OPERATOR", "TrialResult", "builders", "run_trial", "trial_rows", "truth_of"]

OPERATOR = "operator"
"""The controller name of the ground-truth operator's demonstrations (on generated buildings): the ceiling."""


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


def builders(spec: EvaluationSpec) -> list[tuple[str, Any]]:
    """(name, builder) of every controller of the trial: the registered ones, then the variants."""
    return [(n, CONTROLLERS[n]) for n in spec.controllers] + [(n, air_builder(c)) for n, c in spec.variants]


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


def _record(spec: EvaluationSpec, controller: Any, rec: RunRecord, behaviors: dict[int, Any], where: str) -> None:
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


def _refused_rows(name: str, cond: str, seed: int, plan: TrialPlan, office: OfficeMap,
                  why: str) -> list[dict[str, Any]]:
    """Rows of a controller that refused the trial's demonstrations: every leg failed, ``refused`` saying
    why; the shortest path of leg 0 is from the trial's start pose, of later legs from their room's centre."""
    rows = []
    for i, leg in enumerate(plan.legs):
        start = plan.from_rooms[i]
        x, y, yaw = plan.trial.pose if i == 0 or start is None else (*office.rooms[start].center, 0.0)
        pose = (float(x), float(y), float(yaw))
        row = TrialResult(name, cond, seed, i, start, leg.goal_room, False, 0.0, leg_floor(office, pose, leg.goal_room),
                          0.0, 0, 0, None, pose).as_dict()
        row["controller_config"] = None
        row["refused"] = why
        rows.append(row)
    return rows


def _operator_rows(plan: TrialPlan, cond: str, seed: int, office: OfficeMap) -> list[dict[str, Any]]:
    """The ground-truth operator's demonstrations behind ``plan``'s lessons, one row each (the ceiling):
    controller ``operator``, the leg they teach, their demonstration's number."""
    rows = []
    for i, (leg, runs) in enumerate(zip(plan.legs, plan.taught_runs, strict=False)):
        for k, rec in enumerate(runs):
            row = _row(OPERATOR, cond, seed, i, leg.start_room, leg.goal_room, rec, office, None)
            row["demonstration"] = k
            rows.append(row)
    return rows


def run_trial(seed: int, spec: EvaluationSpec) -> list[dict[str, Any]]:
    """Every controller of ``spec`` under every condition of trial ``seed`` (see the module doc): each
    condition a plan of legs (:mod:`~episodic_air.evaluation.plans`), driven by the one leg loop. On a
    generated building (``spec.first_building``) the operator's demonstrations come first, as rows of
    controller ``operator`` under ``nominal`` (the main route's) and the errand conditions (each leg's),
    and every row names the building and the geometry of its leg's route."""
    world = spec.trial_world(seed)
    office, route = world.office, world.route
    seeds = Seeds(seed)
    plans = trial_plans(office, route, seed, spec, world.errands_plan)
    rows: list[dict[str, Any]] = []
    if world.building is not None:
        for cond in spec.conditions:
            if cond == "nominal" or cond in ERRAND_CONDITIONS:
                rows += _operator_rows(plans[cond], cond, seed, office)
    behavior_ids = behavior_table(EpisodicMemory(OBS_DIM), default_library())[1]
    for name, build in builders(spec):
        for cond in spec.conditions:
            plan = plans[cond]
            sim = plan.trial.simulation(office)
            try:
                controller = build(TrialContext(office, seeds, list(plan.lessons), plan.routes, truth_of(sim),
                                                spec.config))
            except ValueError as refused:
                # a peer that cannot learn from these demonstrations (one goal's show a single behavior:
                # they never left the room) drives nothing: each leg a failure, saying why
                rows += _refused_rows(name, cond, seed, plan, office, str(refused))
                continue
            recs = drive_legs(sim, office, plan.legs, controller, behavior_ids, plan.trial.pose, plan.noise_seeds,
                              time_limit_s=spec.time_limit_s)
            for i, (leg, rec) in enumerate(zip(plan.legs, recs, strict=True)):
                rows.append(_row(name, cond, seed, i, plan.from_rooms[i], leg.goal_room, rec, office, controller))
                _record(spec, controller, rec, behavior_ids, f"{name}/{cond}/{plan.record_names[i]}")
    if world.building is not None:
        _name_the_building(rows, world.building, office, plans, spec, (route.start_room, route.goal_room))
    return rows


def _redraw(building: int, row: dict[str, Any], plans: dict[str, TrialPlan], spec: EvaluationSpec,
            pair: tuple[int, int]) -> str:
    """The commands that drive ``row``'s trial again on the building's map file: ``map generate`` and
    ``evaluate --map`` with the trial's seed, main pair and, for an errand, its drawn plan (the
    ``operator``'s rows come back as that trial's demonstrations, taught to ``switching``)."""
    errands = ""
    if row["condition"] in ERRAND_CONDITIONS:
        legs = plans[row["condition"]].legs
        errands = " --errands-plan " + ",".join(str(r) for r in [legs[0].start_room, *(x.goal_room for x in legs)])
    controller = "switching" if row["controller"] == OPERATOR else row["controller"]
    f = f"building-{building}.toml"
    return (f"episodic-air map generate --seed {building} --out {f} && episodic-air evaluate --map {f} "
            f"--from {pair[0]} --to {pair[1]} --first-seed {row['seed']} --trials 1 --demos {spec.demos} "
            f"--controllers {controller} --conditions {row['condition']}{errands}")


def _name_the_building(rows: list[dict[str, Any]], building: int, office: OfficeMap,
                       plans: dict[str, TrialPlan], spec: EvaluationSpec, pair: tuple[int, int]) -> None:
    """Each row gets its building seed (``building``: ``episodic-air map generate --seed S`` redraws the map),
    the map's name and topology, the route its leg drives (``route_start_room``) and that route's geometry
    (:func:`~episodic_air.evaluation.building_trials.route_facts`), so that a failure can be redrawn."""
    from episodic_air.buildings import building_facts
    from episodic_air.evaluation.building_trials import route_facts

    topology = building_facts(office)["topology"]
    facts: dict[tuple[int, int], dict[str, Any]] = {}
    for row in rows:
        leg = plans[row["condition"]].legs[row["leg"]]
        key = (leg.start_room, leg.goal_room)
        if key not in facts:
            facts[key] = route_facts(office, *key)
        row.update(building=building, map=office.name, topology=topology, route_start_room=leg.start_room,
                   route_facts=facts[key], redraw=_redraw(building, row, plans, spec, pair))


def trial_rows(args: tuple[int, EvaluationSpec]) -> list[dict[str, Any]]:
    """:func:`run_trial` on one ``(seed, spec)`` pair (the runners map one-argument functions)."""
    return run_trial(*args)

