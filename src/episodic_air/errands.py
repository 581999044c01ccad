"""`episodic-air errands`: many goals in one memory, chosen by motivation, from wherever the robot is.

A *plan* is a list of rooms (``8,2,9,5,8``); each consecutive pair is a *leg*. The internal state
mu of Eq 21 holds one drive per goal: reaching a goal satisfies its drive and the next errand's
drive wins (:meth:`AIRAgent.begin`). Each leg is its own episode, and it starts where the last one
ended (the robot stops on arrival; the next leg drives on from that pose). A leg whose route the
memory holds no demonstrations of is first taught: ``--demos`` demonstrations by the planned
ground-truth demonstrator (:func:`episodic_air.planner.plan_route`), each starting in the leg's start
room, committed to the memory one by one; then AIR drives it.

Crash safety: every episode is committed when it ends (the memory is SQLite, one transaction per
episode), and after each leg ``DIR/summary.json`` and the memory's route ledger
(``<memory>.routes.json``: which routes its episodes demonstrate) are rewritten atomically. A
rerun of the same command continues from the first unfinished leg, from the pose where the last
finished leg ended; a killed leg is driven again from its start.

Determinism: leg ``i`` gets its own noise stream and starts from a known pose, so a resumed run
drives exactly as an uninterrupted one.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from episodic_air.agent import AIRAgent
from episodic_air.config import AIRConfig
from episodic_air.episodes import RunRecord, drive_legs
from episodic_air.errand_plan import RouteLedger, errand_noise_seeds, previous_errands
from episodic_air.logs.bag_writer import write_agent_bag
from episodic_air.memory import EpisodicMemory
from episodic_air.outputs import atomic_write_json, check_out_dir, out_dir
from episodic_air.pictures import errands_png
from episodic_air.progress import Progress
from episodic_air.robot import OBS_DIM
from episodic_air.routes import Route
from episodic_air.seeding import Seeds
from episodic_air.teaching import record_demonstrations
from episodic_air.world.maps import OfficeMap
from episodic_air.world.noisy import noisy_simulation, seeded_start
from episodic_air.world.shortest_path import leg_floor

__all__ = ["leg_summary", "run_errands"]


def leg_summary(leg: Route, rec: RunRecord, office: OfficeMap) -> dict[str, Any]:
    """One leg's entry of ``summary.json``."""
    t = rec.poses[-1] if rec.poses else rec.start_pose
    return {"from": leg.start_room, "to": leg.goal_room, "success": bool(rec.success),
            "path_length_m": round(rec.path_length_m, 3),
            "shortest_path_m": round(leg_floor(office, rec.start_pose, leg.goal_room), 3),
            "time_s": round(rec.time_s, 2), "events": rec.log.events, "collisions": rec.collisions,
            # Poses unrounded: a resumed errand starts its next leg from exactly this pose.
            "episode_id": rec.log.episode_id, "start_pose": [float(v) for v in rec.start_pose],
            "end_pose": [float(v) for v in t]}


def run_errands(office: OfficeMap, plan: Sequence[int], legs: Sequence[Route], memory_path: Path, out: Path,
                config: AIRConfig, command: dict[str, Any], *, demos: int, seed: int,
                progress: bool = True) -> dict[str, Any]:
    """Drive a checked plan (:func:`~episodic_air.errand_plan.check_plan`) into ``memory_path`` and ``out``
    (see the module doc): each untaught leg first taught ``demos`` demonstrations, each finished leg committed
    (its bag, the summary, the ledger) before the next; a rerun of an equal ``command`` resumes at the first
    unfinished leg. ``command`` (map, plan, demonstrations, seed, memory, config) is stored in the summary: a rerun
    with an equal one resumes. Returns the summary (also ``out/summary.json``); ``out/errands.png`` draws
    the legs driven."""
    summary_path = check_out_dir(out) / "summary.json"
    previous = previous_errands(out)
    done: list[dict[str, Any]] = list(previous.get("legs", [])) if previous.get("command") == command else []
    ledger = RouteLedger(memory_path)  # a bad ledger is refused before the memory file is opened or created
    seeds = Seeds(seed)
    records: list[RunRecord] = []
    with EpisodicMemory.open(memory_path, OBS_DIM) as memory:
        out = out_dir(out)  # only once the memory file opened
        agent = AIRAgent(memory, office, None, config)
        ledger.keep_only({int(i) for i in memory.episode_ids})
        bar = Progress(len(legs), "errands", "legs", enabled=progress)
        if done:
            bar.update(len(done), note=f"resumed after {len(done)} finished legs of {len(legs)} ({summary_path})")

        def teach(i: int, leg: Route) -> None:
            a, b = leg.start_room, leg.goal_room
            missing = demos - ledger.demonstrations(a, b)
            if missing <= 0:
                return
            # Demonstrations taught before a crash are in the memory already: record only the rest.
            for demo in record_demonstrations(office, leg, seeds, demos, i + 1, first=demos - missing,
                                              from_arrival=i > 0):
                with memory.provenance("demonstration", seed):
                    log = agent.remember(demo)
                assert log.episode_id is not None
                ledger.add(a, b, log.episode_id)

        def commit(i: int, leg: Route, rec: RunRecord) -> None:
            write_agent_bag(out / "bags" / f"leg{i + 1:02d}_{leg.start_room}_to_{leg.goal_room}", agent, rec)
            records.append(rec)
            done.append(leg_summary(leg, rec, office))
            atomic_write_json(summary_path, _errands_summary(command, done, len(plan) - 1, len(memory)))
            verdict = "reached" if rec.success else "not reached"
            bar.update(1, note=f"leg {i + 1} {leg.start_room} -> {leg.goal_room}: {verdict} in {rec.time_s:.0f} s")

        first = len(done)
        start = tuple(done[-1]["end_pose"]) if done else seeded_start(office, plan[0], seeds)
        with memory.provenance("own-run", seed):  # teach() marks its demonstrations itself
            drive_legs(noisy_simulation(office, seeds), office, legs, agent, agent.by_id, start,
                       errand_noise_seeds(seeds, len(legs)), first_leg=first, before_leg=teach, after_leg=commit)
        bar.close()
        summary = _errands_summary(command, done, len(plan) - 1, len(memory))
    atomic_write_json(summary_path, summary)
    errands_png(out / "errands.png", office, legs[first:], records, title=_title(summary))
    return summary


def _errands_summary(command: dict[str, Any], legs: list[dict[str, Any]], planned: int,
                     episodes: int) -> dict[str, Any]:
    ok = sum(1 for leg in legs if leg["success"])
    return {"legs": legs, "legs_planned": planned, "success_rate": ok / len(legs) if legs else 0.0,
            "episodes_in_memory": episodes, "command": dict(command)}


def _title(summary: dict[str, Any]) -> str:
    legs = summary["legs"]
    ok = sum(1 for leg in legs if leg["success"])
    return f"errands: {ok} of {len(legs)} legs reached their goal"
