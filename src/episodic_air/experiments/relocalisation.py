"""Start anywhere on known ground: AIR put down on the route, for each ``matching.relocalise``.

``python -m episodic_air.experiments.relocalisation --trials 20 --first-seed 100 --out docs/relocalisation.json``

Per trial seed: five demonstrations Room 8 -> Room 2 recorded once, as ``episodic-air evaluate``
records them (:func:`episodic_air.evaluation.trial.run_trial`, the alternatives being AIR variants
of one trial), then, for each alternative, AIR taught those demonstrations drives

* ``nominal`` -- from Room 8, the trial's start pose of the evaluation's ``nominal`` condition;
* ``perturbed`` -- the evaluation's ``perturbed`` trial (an unseen box in the hallway, speed x0.7-1.3);
* ``kidnapped`` -- the evaluation's ``kidnapped`` trial: :func:`~episodic_air.world.route_poses.kidnapped_pose`
  on the route's hallway centre line, facing along it.

Every alternative sees the same memory, poses and noise. The JSON holds per alternative and
condition the success rate (Wilson 95 % interval), the mean path ratio of successful runs (path over
the shortest collision-free path from the start to the goal room's centre), the mean number of
global re-localisations, and every run.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any, get_args

import numpy as np

from episodic_air.config import AIRConfig, RelocaliseMode, default_config
from episodic_air.demonstration import load_route
from episodic_air.evaluation.stats import wilson_ci95
from episodic_air.evaluation.trial import TrialSpec, run_trial
from episodic_air.experiments.common import write_with_rows
from episodic_air.world.maps import load_map

__all__ = ["ALTERNATIVES", "alternative_config", "main", "relocalisation_trials"]

ALTERNATIVES: tuple[RelocaliseMode, ...] = get_args(RelocaliseMode)


def alternative_config(spec: str) -> AIRConfig:
    """``MODE`` or ``MODE@NATSxPATIENCE`` (e.g. ``uniform_when_surprised@8x3``) on the default config."""
    mode, _, trigger = spec.partition("@")
    if mode not in ALTERNATIVES:
        raise ValueError(f"alternative {spec!r}: {mode!r} is not one of {', '.join(ALTERNATIVES)}")
    config = default_config().with_(matching__relocalise=mode)
    if trigger:
        nats, _, patience = trigger.partition("x")
        try:
            config = config.with_(matching__relocalise_nats=float(nats), matching__relocalise_patience=int(patience))
        except ValueError as exc:  # a ConfigError names the field
            raise ValueError(f"alternative {spec!r}: expected MODE@NATSxPATIENCE, e.g. {mode}@8x3 ({exc})") from None
    return config
ROUTE = "room8_to_room2"
CONDITIONS = ("kidnapped", "nominal", "perturbed")


def _summary(runs: list[dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in runs if r["success"]]
    return {
        "trials": len(runs),
        "successes": len(ok),
        "success_rate": len(ok) / len(runs) if runs else None,
        "success_ci95": list(wilson_ci95(len(ok), len(runs))) if runs else None,
        "path_ratio_mean": float(np.mean([r["path_ratio"] for r in ok])) if ok else None,
        "relocalisations_mean": float(np.mean([r["relocalisations"] for r in runs])) if runs else None,
    }


def relocalisation_trials(
    seeds: range, alternatives: tuple[str, ...] = ALTERNATIVES, demos: int = 5, time_limit_s: float = 300.0,
    conditions: tuple[str, ...] = CONDITIONS, log: bool = True,
) -> dict[str, Any]:
    """Drive every alternative under each condition of each seed (one ``evaluate`` trial per seed:
    the alternatives are AIR variants taught the same demonstrations)."""
    office = load_map(load_route(ROUTE).map)
    spec = TrialSpec((), conditions, ROUTE, demos, time_limit_s,
                     variants=tuple((alt, alternative_config(alt)) for alt in alternatives))
    runs: list[dict[str, Any]] = []
    for seed in seeds:
        t0 = time.perf_counter()
        rows = run_trial(seed, spec)
        runs.extend({"seed": seed, "condition": r["condition"], "alternative": r["controller"],
                     "success": r["success"], "path_length_m": r["path_length_m"],
                     "path_ratio": r["path_length_m"] / r["shortest_path_m"], "time_s": r["time_s"],
                     "events": r["events"], "relocalisations": r["relocalisations"],
                     "start": [round(v, 4) for v in r["start_pose"]]} for r in rows)
        if log:
            marks = " ".join(f"{r['condition'][0]}:{r['controller']}={'ok' if r['success'] else 'FAIL'}" for r in rows)
            print(f"seed {seed} ({time.perf_counter() - t0:.0f} s) {marks}", file=sys.stderr, flush=True)
    table: dict[str, dict[str, Any]] = {}
    junction_x = office.hallway_point(9)[0]  # where the branch to Rooms 9 and 10 meets the hallway
    for alt in alternatives:
        mine = [r for r in runs if r["alternative"] == alt]
        table[alt] = {cond: _summary([r for r in mine if r["condition"] == cond]) for cond in conditions}
        # Put down before the junction, the robot passes the one landmark that tells the doors apart;
        # past it, only look-alike doors (Rooms 4, 3, 2) lie ahead.
        kid = [r for r in mine if r["condition"] == "kidnapped"]
        table[alt]["kidnapped_junction_ahead"] = _summary([r for r in kid if r["start"][0] > junction_x])
        table[alt]["kidnapped_past_junction"] = _summary([r for r in kid if r["start"][0] <= junction_x])
    return {
        "settings": {"route": ROUTE, "conditions": list(conditions), "seeds": [seeds.start, seeds.stop],
                     "demonstrations": demos, "time_limit_s": time_limit_s,
                     "kidnapped_pose": "evaluate's kidnapped condition (Seeds(seed).rng('kidnap'))",
                     "base_config": "default", "junction_x_m": junction_x},
        "alternatives": table,
        "runs": runs,
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=20)
    p.add_argument("--first-seed", type=int, default=100)
    p.add_argument("--alternatives", default=",".join(ALTERNATIVES),
                   help="comma-separated matching.relocalise values, each MODE or MODE@NATSxPATIENCE")
    p.add_argument("--conditions", default=",".join(CONDITIONS), help="comma-separated, among " + ", ".join(CONDITIONS))
    p.add_argument("--time-limit", type=float, default=300.0, help="simulated seconds per run")
    p.add_argument("--out", type=Path, default=Path("docs/relocalisation.json"))
    a = p.parse_args(argv)
    alternatives = tuple(x for x in a.alternatives.split(",") if x)
    conditions = tuple(x for x in a.conditions.split(",") if x)
    wrong = []
    for x in alternatives:
        try:
            alternative_config(x)
        except ValueError as exc:
            wrong.append(f"--alternatives: {exc}")
    wrong += [f"--conditions: {x!r} is not one of {', '.join(CONDITIONS)}" for x in conditions if x not in CONDITIONS]
    problem = wrong[0] if wrong else None
    if problem is None and (not alternatives or not conditions):
        problem = "--alternatives and --conditions: expected at least one value each"
    if problem is None and a.trials < 1:
        problem = f"--trials: expected an integer >= 1, got {a.trials}"
    if problem is not None:
        print(f"relocalisation: {problem}", file=sys.stderr)
        return 2
    res = relocalisation_trials(range(a.first_seed, a.first_seed + a.trials), alternatives,
                                time_limit_s=a.time_limit, conditions=conditions)
    write_with_rows(a.out, res, "runs")
    print(json.dumps(res["alternatives"], indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
