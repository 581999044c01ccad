"""The planner, checked on every ordered pair of rooms of every shipped map.

``python -m episodic_air.experiments.planner_check --out docs/planner.json`` plans the route of each
ordered pair of rooms (:func:`episodic_air.planner.plan_route`) on the ``office``, ``tiny`` and
``two_halls`` maps and lets the :class:`~episodic_air.demonstration.Demonstrator` drive it once per
seed (1..5) by ground-truth switching -- exactly what ``episodic-air train --map M --from A --to B`` records:
sonar noise and dropouts of the CLI (:func:`~episodic_air.world.noisy.noisy_simulation`), the start pose of
:func:`~episodic_air.world.noisy.seeded_start`, 300 s of simulated time. Each pair's
entry holds its successes, collisions, the mean path ratio (path length over the floor of
:func:`~episodic_air.world.shortest_path.shortest_path`, room centre to room centre) and every failed
run; a pair counts as reached when all its runs reached the goal.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from episodic_air.agent_config import behavior_table
from episodic_air.arg_types import positive_int
from episodic_air.behavior.subsystem import default_library
from episodic_air.demonstration import Demonstrator, demonstrate_leg
from episodic_air.memory import EpisodicMemory
from episodic_air.planner import plan_route
from episodic_air.robot import OBS_DIM
from episodic_air.routes import Route
from episodic_air.seeding import Seeds
from episodic_air.world.maps import OfficeMap, load_map
from episodic_air.world.noisy import NOISE_DROPOUT, NOISE_SIGMA, noisy_simulation, seeded_start
from episodic_air.world.shortest_path import shortest_path

__all__ = ["MAPS_CHECKED", "check_map", "demonstrate_route"]

MAPS_CHECKED = ("office", "tiny", "two_halls")


def demonstrate_route(office_map: OfficeMap, route: Route, seed: int, time_limit_s: float = 300.0) -> dict[str, Any]:
    """One demonstration of ``route`` by ground-truth switching (the leg loop every controller runs
    in, through :func:`episodic_air.demonstration.demonstrate_leg`, without a memory): success, time, path."""
    library = default_library()
    ids, by_id = behavior_table(EpisodicMemory(OBS_DIM), library)
    seeds = Seeds(seed)
    sim = noisy_simulation(office_map, seeds)
    pose = seeded_start(office_map, route.start_room, seeds)
    dem = Demonstrator(route, office_map)
    rec = demonstrate_leg(sim, route, office_map, pose, ids, by_id, time_limit_s, dem)
    t = sim.truth
    return {"success": rec.success, "time_s": round(t.time, 2), "path_length_m": round(t.distance, 3),
            "collisions": t.collisions, "last_leg": dem.leg,
            "end_pose": [round(t.x, 2), round(t.y, 2)]}


def check_map(name: str, seeds: list[int], time_limit_s: float = 300.0) -> dict[str, Any]:
    """Every ordered pair of rooms of map ``name``: plan, demonstrate once per seed, compare with the floor.

    A pair is *reached* when every one of its runs reached the goal room."""
    office_map = load_map(name)
    rooms = sorted(office_map.rooms)
    pairs: list[dict[str, Any]] = []
    for a in rooms:
        for b in rooms:
            if a == b:
                continue
            route = plan_route(office_map, a, b)
            floor = shortest_path(office_map, a, b).length
            runs = [demonstrate_route(office_map, route, seed, time_limit_s) for seed in seeds]
            for r in runs:
                r["path_ratio"] = round(r["path_length_m"] / floor, 3)
            ok = [r for r in runs if r["success"]]
            pairs.append({
                "start": a, "goal": b, "legs": len(route.legs), "shortest_path_m": round(floor, 3),
                "reached": len(ok), "runs": len(runs), "success": len(ok) == len(runs),
                "path_ratio_mean": round(float(np.mean([r["path_ratio"] for r in ok])), 3) if ok else None,
                "collisions": int(sum(r["collisions"] for r in runs)),
                "failures": [{"seed": s, **r} for s, r in zip(seeds, runs, strict=True) if not r["success"]],
            })
    ok_pairs = [p for p in pairs if p["success"]]
    ratios = [p["path_ratio_mean"] for p in ok_pairs]
    return {
        "map": name,
        "pairs": len(pairs),
        "reached": len(ok_pairs),
        "runs": sum(p["runs"] for p in pairs),
        "runs_reached": sum(p["reached"] for p in pairs),
        "failed": [[p["start"], p["goal"]] for p in pairs if not p["success"]],
        "path_ratio_mean": round(float(np.mean(ratios)), 3) if ratios else None,
        "path_ratio_max": round(float(np.max(ratios)), 3) if ratios else None,
        "collisions": int(sum(p["collisions"] for p in pairs)),
        "pairs_detail": pairs,
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, help="JSON file to write (e.g. docs/planner.json)")
    p.add_argument("--seeds", type=positive_int, default=5, help="runs per pair, seeds 1..N (default 5)")
    p.add_argument("--maps", default=",".join(MAPS_CHECKED), help="comma-separated map names")
    a = p.parse_args(argv)
    t0 = time.process_time()
    seeds = list(range(1, a.seeds + 1))
    maps = [check_map(m, seeds) for m in a.maps.split(",")]
    result = {"command": "python -m episodic_air.experiments.planner_check --out " + a.out
              + ("" if a.seeds == 5 else f" --seeds {a.seeds}"), "seeds": seeds,
              "noise_sigma_m": NOISE_SIGMA, "dropout": NOISE_DROPOUT,
              "summary": {m["map"]: f"pairs {m['reached']}/{m['pairs']}, runs {m['runs_reached']}/{m['runs']}"
                          for m in maps}, "maps": maps,
              "cpu_s": round(time.process_time() - t0, 1)}
    Path(a.out).write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result["summary"]), {m["map"]: m["failed"] for m in maps})
    return 0 if all(m["reached"] == m["pairs"] for m in maps) else 1


if __name__ == "__main__":
    raise SystemExit(main())
