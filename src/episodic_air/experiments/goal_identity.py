"""Goals with identity: one memory to two look-alike rooms, keyed by name or by look.

``python -m episodic_air.experiments.goal_identity --trials 20 --first-seed 5000 --out docs/goal_identity.json``

Rooms 1-8 of the office are identical 4 m x 4 m rooms, so their goal states (Eq 5: the noise-free
readings at the room's centre) are identical, and Eq 10 keyed by similarity (``recollection.key =
"similarity"``, the paper) recalls episodes to Room 2 and to Room 5 alike for either goal;
``recollection.key = "name"`` recalls only the episodes whose goal has the current goal's name.

Method, per trial seed ``s`` (:func:`run_trial`):

1. record ``demos`` demonstrations Room 8 -> Room 2 and ``demos`` Room 8 -> Room 5 by the ground-truth
   demonstrator on the planned routes (:func:`~episodic_air.planner.plan_route`), in the nominal world
   (:func:`~episodic_air.teaching.record_demonstrations`, route keys 1 and 2 of ``Seeds(s)``);
2. for every configuration and every goal, build a fresh memory and remember the demonstrations
   interleaved (2, 5, 2, 5, ...) -- the same memory each time, so the order of the drives does not
   matter -- and note which goals the episodes recalled for that goal (Eq 10) belong to;
3. let AIR drive from Room 8 to the goal: the start pose of ``Seeds(s).rng("start")``, sonar noise
   ``Seeds(s).int_seed("noise")`` with :data:`~episodic_air.world.noisy.NOISE_SIGMA` and
   :data:`~episodic_air.world.noisy.NOISE_DROPOUT`; the same pose and noise for every
   configuration and goal.

Configurations: ``name`` (:func:`~episodic_air.config.default_config`), ``similarity`` (the default
with ``recollection.key = "similarity"``), with ``--paper`` ``paper``
(:func:`~episodic_air.config.paper_config`), and with ``--control`` ``alone``: the default over a
memory of that goal's own five demonstrations only (what the route alone achieves; a failure there
is the route's, not the other goal's). Output: per configuration and goal the success rate
with its Wilson 95 % interval and the mean path ratio (path length over the shortest collision-free
path), and one row per trial, configuration and goal (success, the rooms the robot entered, where
it stopped, the goals of the recalled episodes).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from episodic_air.agent import AIRAgent
from episodic_air.arg_types import nonneg_int, positive_int
from episodic_air.config import AIRConfig, default_config, paper_config
from episodic_air.controller import Demonstration
from episodic_air.evaluation.stats import wilson_ci95
from episodic_air.memory import EpisodicMemory
from episodic_air.planner import plan_route
from episodic_air.seeding import Seeds
from episodic_air.task import DEFAULT_TIME_LIMIT_S, room_goal_name
from episodic_air.teaching import record_demonstrations
from episodic_air.world.maps import OfficeMap, load_map
from episodic_air.world.noisy import NOISE_DROPOUT, NOISE_SIGMA, noisy_simulation, seeded_start
from episodic_air.world.pioneer import OBS_DIM
from episodic_air.world.shortest_path import leg_floor

__all__ = ["ALONE", "CONFIGS", "config_named", "interleaved", "recalled_goals", "rooms_entered", "run_trial",
           "summarise", "taught_agent"]

CONFIGS = ("name", "similarity")
"""The configurations every run measures; ``paper`` is added by ``--paper``."""
ALONE = "alone"
"""The control (``--control``): the default over a memory of the goal's own demonstrations only --
what the route alone achieves, without the other room's episodes in memory."""
ROOM_MARGIN_M = 0.5
"""A room counts as entered when the robot's centre is this far inside its walls."""


def config_named(name: str) -> AIRConfig:
    """``name``: the default (key ``name``); ``similarity``: the default keyed by look; ``paper``."""
    if name in ("name", ALONE):
        return default_config()
    if name == "similarity":
        return default_config().with_(recollection__key="similarity")
    if name == "paper":
        return paper_config()
    raise ValueError(f"config: expected one of name, similarity, paper, {ALONE}, got {name!r}")


def interleaved(groups: Sequence[Sequence[Demonstration]]) -> list[Demonstration]:
    """One of each group in turn: ``[a0, b0, a1, b1, ...]`` (groups of unequal length: the rest at the end)."""
    out: list[Demonstration] = []
    for k in range(max((len(g) for g in groups), default=0)):
        out.extend(g[k] for g in groups if k < len(g))
    return out


def taught_agent(office: OfficeMap, demonstrations: Sequence[Demonstration], config: AIRConfig) -> AIRAgent:
    """AIR over a fresh memory that has remembered ``demonstrations`` in order."""
    agent = AIRAgent(EpisodicMemory(OBS_DIM), office, None, config)
    for d in demonstrations:
        agent.remember(d)
    return agent


def recalled_goals(agent: AIRAgent, goal: str) -> list[str]:
    """The goal names of the episodes Eq 10 recalls for ``goal`` from the agent's memory, newest first."""
    mem = agent.episodic.memory
    names = mem.goal_names
    positions = agent.episodic.recollector(agent.goals[goal].vector, mem.goals, goal, mem.goal_names_since)
    return [names[int(p)] for p in positions]


def rooms_entered(office: OfficeMap, poses: Sequence[tuple[float, float, float]]) -> list[int]:
    """The rooms the robot's centre entered (``ROOM_MARGIN_M`` inside the walls), in order, repeats merged."""
    out: list[int] = []
    for x, y, _ in poses:
        r = office.room_at(x, y, ROOM_MARGIN_M)
        if r is not None and (not out or out[-1] != r):
            out.append(r)
    return out


def run_trial(seed: int, office: OfficeMap, start_room: int, goal_rooms: Sequence[int], configs: Sequence[str],
              demos: int = 5, time_limit_s: float = DEFAULT_TIME_LIMIT_S) -> list[dict[str, Any]]:
    """One row per configuration and goal room for trial ``seed`` (see the module doc)."""
    seeds = Seeds(seed)
    groups = [record_demonstrations(office, plan_route(office, start_room, g), seeds, demos, route_key=i + 1,
                                    time_limit_s=time_limit_s) for i, g in enumerate(goal_rooms)]
    taught = interleaved(groups)
    demo_ok = {room_goal_name(g): sum(bool(d.reached) for d in grp) for g, grp in zip(goal_rooms, groups, strict=True)}
    pose = seeded_start(office, start_room, seeds)
    rows = []
    for cname in configs:
        for g in goal_rooms:
            goal = room_goal_name(g)
            own = groups[list(goal_rooms).index(g)]
            agent = taught_agent(office, own if cname == ALONE else taught, config_named(cname))
            recalled = recalled_goals(agent, goal)
            sim = noisy_simulation(office, seeds)
            agent.begin(goal)
            rec = agent.drive(sim, pose, time_limit_s, goal_room=g)
            end = rec.poses[-1] if rec.poses else rec.start_pose
            floor = leg_floor(office, rec.start_pose, g)
            rows.append({
                "seed": seed, "config": cname, "goal_room": g, "success": bool(rec.success),
                "path_length_m": round(rec.path_length_m, 3), "shortest_path_m": round(floor, 3),
                "path_ratio": round(rec.path_length_m / floor, 3), "time_s": round(rec.time_s, 2),
                "collisions": rec.collisions, "events": rec.log.events,
                "rooms_entered": rooms_entered(office, rec.poses),
                "end_pose": [round(float(v), 3) for v in end],
                "recalled_goals": recalled, "demonstrations_reached": demo_ok,
            })
    return rows


def summarise(rows: Sequence[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per configuration and goal room: successes, trials, Wilson 95 % CI, mean path ratio of successes."""
    out: dict[str, dict[str, Any]] = {}
    for cname in dict.fromkeys(r["config"] for r in rows):
        per_goal: dict[str, Any] = {}
        for g in dict.fromkeys(r["goal_room"] for r in rows if r["config"] == cname):
            sel = [r for r in rows if r["config"] == cname and r["goal_room"] == g]
            ok = [r for r in sel if r["success"]]
            lo, hi = wilson_ci95(len(ok), len(sel))
            per_goal[room_goal_name(g)] = {
                "successes": len(ok), "trials": len(sel), "success_rate": round(len(ok) / len(sel), 4),
                "ci95": [round(lo, 4), round(hi, 4)],
                "path_ratio_mean": round(statistics.fmean(r["path_ratio"] for r in ok), 3) if ok else None,
                "failed_seeds": [r["seed"] for r in sel if not r["success"]],
            }
        out[cname] = per_goal
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    p.add_argument("--trials", type=positive_int, default=20,
                   help="trial seeds first-seed .. first-seed+N-1 (default 20)")
    p.add_argument("--first-seed", type=nonneg_int, default=5000, help="the first trial seed (default 5000)")
    p.add_argument("--demos", type=positive_int, default=5, help="demonstrations per goal room (default 5)")
    p.add_argument("--paper", action="store_true", help="also measure the paper configuration")
    p.add_argument("--control", action="store_true",
                   help=f"also measure '{ALONE}': the default over the goal's own demonstrations only")
    p.add_argument("--time-limit", type=float, default=DEFAULT_TIME_LIMIT_S, help="simulated s per run (300)")
    p.add_argument("--out", required=True, help="JSON file to write (e.g. docs/goal_identity.json)")
    a = p.parse_args(argv)
    if a.trials < 1 or a.demos < 1 or a.first_seed < 0:
        p.error(f"expected --trials >= 1, --demos >= 1, --first-seed >= 0, got {a.trials}, {a.demos}, {a.first_seed}")
    office = load_map("office")
    configs = (*CONFIGS, *(("paper",) if a.paper else ()), *((ALONE,) if a.control else ()))
    t0 = time.process_time()
    rows: list[dict[str, Any]] = []
    command = (f"python -m episodic_air.experiments.goal_identity --trials {a.trials} --first-seed {a.first_seed}"
               + (f" --demos {a.demos}" if a.demos != 5 else "") + (" --paper" if a.paper else "")
               + (" --control" if a.control else "")
               + (f" --time-limit {a.time_limit:g}" if a.time_limit != DEFAULT_TIME_LIMIT_S else "")
               + f" --out {a.out}")
    result: dict[str, Any] = {}
    for seed in range(a.first_seed, a.first_seed + a.trials):
        rows.extend(run_trial(seed, office, 8, (2, 5), configs, a.demos, a.time_limit))
        print(f"seed {seed}: " + ", ".join(f"{r['config']}->{r['goal_room']} {'ok' if r['success'] else 'FAIL'}"
                                           for r in rows if r["seed"] == seed), flush=True)
        # Rewritten after every trial, so that a killed run leaves the trials it finished.
        result = {"command": command, "map": "office", "start_room": 8, "goal_rooms": [2, 5],
                  "demos_per_goal": a.demos, "order": "interleaved 2, 5, 2, 5, ...",
                  "seeds": [a.first_seed, seed], "trials_done": seed - a.first_seed + 1,
                  "noise_sigma_m": NOISE_SIGMA, "dropout": NOISE_DROPOUT, "time_limit_s": a.time_limit,
                  "summary": summarise(rows), "rows": rows, "cpu_s": round(time.process_time() - t0, 1)}
        tmp = Path(a.out + ".tmp")
        tmp.write_text(json.dumps(result, indent=1) + "\n")
        tmp.replace(a.out)
    print(json.dumps(result["summary"], indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
