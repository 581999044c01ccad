"""The reactive layer alone: the demonstrator's ground-truth switching from perturbed starts.

``python -m episodic_air.experiments.switching --seeds 20`` runs the ``switching`` controller of
``episodic-air evaluate`` (the schemata switched by ground truth; no memory, no AIR) in the nominal
world -- start poses jittered by +-0.3 m and +-15 deg, sonar noise and dropouts -- once per seed,
and prints how many runs reached the goal room.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from episodic_air.arg_types import nonneg_int, positive_int
from episodic_air.evaluation.spec import EvaluationSpec
from episodic_air.evaluation.trial import run_trial
from episodic_air.routes import load_route
from episodic_air.world.maps import load_map
from episodic_air.world.shortest_path import shortest_path

__all__ = ["switching_trials"]


def switching_trials(
    route_name: str = "room8_to_room2", seeds: range | list[int] = range(20), time_limit_s: float = 300.0
) -> dict[str, object]:
    """Run the demonstrator's switching rule once per seed; report success and path ratios."""
    route = load_route(route_name)
    office = load_map(route.map)
    floor = shortest_path(office, route.start_room, route.goal_room).length
    runs = []
    for seed in seeds:
        (r,) = run_trial(seed, EvaluationSpec(("switching",), ("nominal",), demos=0, route=route_name,
                                              time_limit_s=time_limit_s))
        runs.append({"seed": seed, "success": r["success"], "path_ratio": r["path_length_m"] / floor,
                     "time_s": r["time_s"], "collisions": r["collisions"]})
    ok = [r for r in runs if r["success"]]
    return {
        "route": route_name,
        "trials": len(runs),
        "successes": len(ok),
        "path_ratio_mean": float(np.mean([r["path_ratio"] for r in ok])) if ok else None,
        "time_s_mean": float(np.mean([r["time_s"] for r in ok])) if ok else None,
        "runs": runs,
    }


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--seeds", type=positive_int, default=20)
    p.add_argument("--first-seed", type=nonneg_int, default=0)
    p.add_argument("--route", default="room8_to_room2")
    a = p.parse_args(argv)
    res = switching_trials(a.route, range(a.first_seed, a.first_seed + a.seeds))
    print(json.dumps({k: v for k, v in res.items() if k != "runs"}, indent=2))


if __name__ == "__main__":
    main()
