"""Where AIR believes it is, against where it is: the localisation error of the episodic belief.

``python -m episodic_air.experiments.localisation --trials 20 --first-seed 3000
--variant salient-timed=configs/salient_timed.toml --out docs/events/localisation.json`` (``make docs``)

Success says whether a configuration drives; this says why not. Per trial seed, the five
demonstrations of Room 8 -> Room 2 are recorded as ``episodic-air evaluate`` records them (the same
streams, so the same runs: a row's success is evaluate's for that seed, condition and
configuration), keeping each demonstration's poses; then AIR drives each condition (``nominal``,
``perturbed``, ``kidnapped``). At every event-matching cycle, for every recalled demonstration, the
most probable event of its belief (Eq 11; ``Match.argmax``) was taught at a known pose (the
demonstrator's pose when that event's reading was taken); the **localisation error** is the
distance from there to where the robot is now. The signed **along-route error** (belief minus
robot, > 0 when the belief is ahead) is the difference of both poses' arc lengths on the route's
hallway centre line (:func:`~episodic_air.world.route_poses.arc_length_along`), counted when both
stand within ``HALLWAY_M`` of it. A **slip** is an along-route error of at least ``SLIP_M``: the
belief nearer another door than the robot's (the office's doors are 4 m apart). A run is **lost**
from the first cycle at which every recalled demonstration's belief is ``SLIP_M`` or more from the
robot; where the robot was then (the hallway, a room) is counted per configuration and condition,
over all runs and over the failed ones.

The JSON holds, per configuration and condition, the success rate and the pooled errors (median,
90th percentile, the fractions of slips ahead and behind), over all cycles and over the matched
ones only (Eq 16: the beliefs that vote in Eq 18-20) and over the failed runs, and one row per
run with its own figures.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from episodic_air.agent_config import behavior_table
from episodic_air.arg_types import nonneg_int, positive_int
from episodic_air.behavior.subsystem import default_library
from episodic_air.config import load_air_config
from episodic_air.episodes import RunRecord, drive_legs
from episodic_air.evaluation.controllers import TrialContext, air_builder
from episodic_air.evaluation.plans import main_route_plan
from episodic_air.evaluation.spec import CONDITIONS, EvaluationSpec
from episodic_air.evaluation.stats import wilson_ci95
from episodic_air.evaluation.trial import truth_of
from episodic_air.experiments.common import ROUTE, parse_variants, write_with_rows
from episodic_air.experiments.runner import make_runner
from episodic_air.memory import EpisodicMemory
from episodic_air.planner import hallway_route
from episodic_air.routes import load_route
from episodic_air.seeding import Seeds
from episodic_air.teaching import record_demonstration_runs
from episodic_air.world.maps import OfficeMap, load_map
from episodic_air.world.pioneer import OBS_DIM
from episodic_air.world.route_poses import arc_length_along

__all__ = ["CONDITIONS", "HALLWAY_M", "SLIP_M", "BeliefError", "LocalisationTask", "belief_errors", "first_lost",
           "localisation", "localisation_trial", "main", "region", "summarise"]

HALLWAY_M = 1.0
"""Both poses within this of the hallway centre line: the along-route error is defined."""
SLIP_M = 2.0
"""Half the office's door spacing (4 m): an along-route error this large is a door away."""
N_DEMOS: int = EvaluationSpec._field_defaults["demos"]
"""The demonstrations per trial: evaluate's."""


class BeliefError(NamedTuple):
    """One (matching cycle, recalled demonstration) of a drive."""

    step: int  # the cycle's step
    error_m: float  # from where the most probable event was taught to where the robot is
    along_m: float  # the same along the hallway's centre line (belief minus robot), NaN off it
    matched: bool  # Eq 16: the belief votes in Eq 18-20


@dataclass(frozen=True)
class LocalisationTask:
    """One trial seed: its demonstrations, then every configuration under every condition."""

    seed: int
    variants: tuple[tuple[str, str], ...]  # (name, preset or TOML)
    conditions: tuple[str, ...] = CONDITIONS
    time_limit_s: float = 300.0


def region(office: OfficeMap, x: float, y: float) -> str:
    """Where a pose is on the map: ``"hallway"``, ``"room N"`` or ``"elsewhere"`` (a wall, a doorway)."""
    if office.in_hallway(x, y):
        return "hallway"
    for n, room in office.rooms.items():
        if room.contains(x, y):
            return f"room {n}"
    return "elsewhere"


def first_lost(errors: list[BeliefError]) -> int | None:
    """The step of the first cycle at which every recalled demonstration's belief is ``SLIP_M`` or
    more from the robot, or None if it never is."""
    nearest: dict[int, float] = {}
    for x in errors:
        nearest[x.step] = min(nearest.get(x.step, np.inf), x.error_m)
    return next((step for step, e in sorted(nearest.items()) if e >= SLIP_M), None)


def belief_errors(rec: RunRecord, memory: EpisodicMemory, demonstrations: list[RunRecord],
                  polyline: np.ndarray) -> list[BeliefError]:
    """The :class:`BeliefError` of every (matching cycle, recalled demonstration) of the drive ``rec``;
    ``demonstrations[p]`` is the run memory's episode ``p`` was taught from (the first episodes of
    ``memory``)."""
    position = {int(memory.episode_ids[p]): p for p in range(len(demonstrations))}
    out = []
    for step, d in rec.log.decisions:
        if d.event is None:
            continue
        live = rec.pose_at_reading(step)
        s_live, off_live = arc_length_along(polyline, live)
        for m in d.matches:
            p = position.get(m.episode_id)
            if p is None or m.argmax < 0:
                continue
            tick = int(memory.ticks[memory.episode_slice(p)][m.argmax])
            taught = demonstrations[p].pose_at_reading(tick)
            s_taught, off_taught = arc_length_along(polyline, taught)
            along = s_taught - s_live if max(off_live, off_taught) <= HALLWAY_M else float("nan")
            out.append(BeliefError(step, float(np.hypot(taught[0] - live[0], taught[1] - live[1])), along, m.matched))
    return out


def _stats(errors: list[BeliefError]) -> dict[str, Any]:
    if not errors:
        return {"pairs": 0}
    e = np.array([x.error_m for x in errors])
    a = np.array([x.along_m for x in errors])
    a = a[np.isfinite(a)]
    return {"pairs": int(e.size), "error_median_m": float(np.median(e)), "error_p90_m": float(np.percentile(e, 90)),
            "along_pairs": int(a.size),
            "along_median_m": float(np.median(a)) if a.size else None,
            "slips_ahead": float(np.mean(a >= SLIP_M)) if a.size else None,
            "slips_behind": float(np.mean(a <= -SLIP_M)) if a.size else None}


def _where(runs: list[dict[str, Any]]) -> dict[str, int]:
    """How many of ``runs`` were first lost in each region (``never``: not lost), most first."""
    return dict(Counter(r["lost_in"] or "never" for r in runs).most_common())


def localisation_trial(task: LocalisationTask) -> list[dict[str, Any]]:
    """Every configuration of ``task`` under every condition of its seed (see the module doc)."""
    route = load_route(ROUTE)
    office = load_map(route.map)
    seeds = Seeds(task.seed)
    taught = record_demonstration_runs(office, route, seeds, N_DEMOS, 0, task.time_limit_s)
    lesson = [rec.demonstration for rec in taught if rec.demonstration is not None]
    polyline = hallway_route(office, route.start_room, route.goal_room)
    behavior_ids = behavior_table(EpisodicMemory(OBS_DIM), default_library())[1]
    rows = []
    for name, config in task.variants:
        build = air_builder(load_air_config(config))
        for cond in task.conditions:
            plan = main_route_plan(office, route, task.seed, cond, lesson)
            sim = plan.trial.simulation(office)
            ctx = TrialContext(office, seeds, list(plan.lessons), plan.routes, truth_of(sim), None)
            controller: Any = build(ctx)  # AIR's learner: its agent holds the memory the beliefs index
            (rec,) = drive_legs(sim, office, plan.legs, controller, behavior_ids, plan.trial.pose, plan.noise_seeds,
                                time_limit_s=task.time_limit_s)
            errors = belief_errors(rec, controller.agent.episodic.memory, taught, polyline)
            lost = first_lost(errors)
            rows.append({"variant": name, "condition": cond, "seed": task.seed, "success": bool(rec.success),
                         "events": int(rec.log.events),
                         "lost_in": None if lost is None else region(office, *rec.pose_at_reading(lost)[:2]),
                         "errors": [x._replace(error_m=round(x.error_m, 3), along_m=round(x.along_m, 3))
                                    for x in errors]})
    return rows


def summarise(rows: list[dict[str, Any]], variants: dict[str, str],
              conditions: tuple[str, ...] = CONDITIONS) -> dict[str, Any]:
    """Per configuration and condition: success and the pooled errors (all cycles, matched only)."""
    table: dict[str, Any] = {}
    for name in variants:
        table[name] = {}
        for cond in conditions:
            mine = [r for r in rows if r["variant"] == name and r["condition"] == cond]
            pooled = [x for r in mine for x in r["errors"]]
            ok = sum(r["success"] for r in mine)
            table[name][cond] = {
                "runs": len(mine), "success_rate": ok / len(mine) if mine else None,
                "success_ci95": list(wilson_ci95(ok, len(mine))) if mine else None,
                "all": _stats(pooled),
                "matched": _stats([x for x in pooled if x.matched]),
                "failed_runs": _stats([x for r in mine if not r["success"] for x in r["errors"]]),
                "lost_in": _where(mine),
                "failed_lost_in": _where([r for r in mine if not r["success"]]),
            }
    return table


def localisation(variants: dict[str, str], trials: int, first_seed: int, workers: int = 2,
                 conditions: tuple[str, ...] = CONDITIONS) -> dict[str, Any]:
    """Run ``trials`` seeds from ``first_seed`` for each configuration (name -> preset or TOML)."""
    tasks = [LocalisationTask(first_seed + i, tuple(variants.items()), conditions) for i in range(trials)]
    rows = [r for block in make_runner(workers).map(localisation_trial, tasks) for r in block]
    table = summarise(rows, variants, conditions)
    # Each run's own figures stand in for its cycles in the JSON (all of them would be tens of MB).
    runs = [{**{k: v for k, v in r.items() if k != "errors"}, **_stats(r["errors"])}
            for r in rows]
    return {"settings": {"route": ROUTE, "trials": trials, "first_seed": first_seed, "conditions": list(conditions),
                         "demonstrations": N_DEMOS, "hallway_m": HALLWAY_M, "slip_m": SLIP_M,
                         "error": "distance from the pose where each recalled demonstration's most probable "
                                  "event was taught to the robot's pose, at every event-matching cycle",
                         "along": "arc length on the route's hallway centre line, belief minus robot"},
            "variants": table, "runs": runs}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=20)  # checked below, with the other options' errors
    p.add_argument("--first-seed", type=nonneg_int, default=3000)
    p.add_argument("--conditions", default=",".join(CONDITIONS))
    p.add_argument("--variant", action="append", default=[], metavar="NAME=CONFIG",
                   help="a configuration to run beside the default (a preset name or an AIR config TOML)")
    p.add_argument("--workers", type=positive_int, default=2)
    p.add_argument("--out", type=Path, default=Path("docs/events/localisation.json"))
    a = p.parse_args(argv)
    conditions = tuple(c for c in a.conditions.split(",") if c)
    try:
        variants = parse_variants(a.variant, {"air": "default"})
        unknown = [c for c in conditions if c not in CONDITIONS]
        if unknown or not conditions:
            raise ValueError(f"--conditions: expected some of {','.join(CONDITIONS)}, got {a.conditions!r}")
        if a.trials < 1:
            raise ValueError(f"--trials: expected an integer >= 1, got {a.trials}")
    except ValueError as exc:
        print(f"localisation: {exc}", file=sys.stderr)
        return 2
    res = localisation(variants, a.trials, a.first_seed, a.workers, conditions)
    write_with_rows(a.out, res, "runs")
    for name, block in res["variants"].items():
        for cond, row in block.items():
            s = row["all"]
            print(f"{name:22s} {cond:10s} success {row['success_rate']:.0%}"
                  f"  error median {s.get('error_median_m', 0):.2f} m  p90 {s.get('error_p90_m', 0):.2f} m"
                  f"  slips ahead {s.get('slips_ahead') or 0:.0%} behind {s.get('slips_behind') or 0:.0%}")
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
