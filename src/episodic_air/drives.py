"""What ``demo``, ``train`` and ``run`` drive: a checked plan, driven, and its outputs.

:func:`~episodic_air.drive_plan.plan_drive` checks the command's choices before any file is touched
(a :class:`~episodic_air.drive_plan.DrivePlan`); :func:`record_demo`, :func:`train` and :func:`run`
then drive it in the noisy office (:mod:`episodic_air.world.noisy`), each from one run seed: the seed
reproduces the drive exactly.

Poses are in the map's frame: metres, x to the right (east) and y up (north) of the map's drawing,
yaw in degrees counter-clockwise from +x on the command line (radians inside).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

from episodic_air.agent import AIRAgent
from episodic_air.drive_plan import DrivePlan
from episodic_air.episodes import RunRecord
from episodic_air.errand_plan import RouteLedger
from episodic_air.logs.bag_writer import write_agent_bag
from episodic_air.memory import Episode, EpisodicMemory, inspect_memory
from episodic_air.outputs import out_dir
from episodic_air.pictures import belief_frame, run_gif, trajectory_png
from episodic_air.progress import Progress, TimedSimulation
from episodic_air.robot import OBS_DIM
from episodic_air.seeding import Seeds
from episodic_air.task import DEFAULT_TIME_LIMIT_S, room_goal_name
from episodic_air.world.maps import OfficeMap
from episodic_air.world.noisy import noisy_simulation, seeded_start
from episodic_air.world.simulation import Pose

__all__ = ["REMEMBER", "Remember", "drive_summary", "keeps", "record_demo", "run", "train", "write_drive_outputs"]

Remember = Literal["all", "reached", "none"]
REMEMBER: tuple[Remember, ...] = ("all", "reached", "none")
"""What ``run`` keeps of its drive in the memory file: every drive, only drives that reached the goal, none."""


def drive_summary(run: RunRecord, plan: DrivePlan, memory: EpisodicMemory,
                  demos: Sequence[RunRecord] | None = None) -> dict[str, Any]:
    """The figures of ``summary.json``: the drive's outcome, and (``demo``) its demonstrations'."""
    floor = plan.floor_m
    out: dict[str, Any] = {
        "success": bool(run.success),
        "path_length_m": round(run.path_length_m, 3),
        "shortest_path_m": round(floor, 3),
        "path_ratio": round(run.path_length_m / floor, 3),
        "time_s": round(run.time_s, 2),
        "collisions": run.collisions,
        "events": run.log.events,
    }
    if demos is not None:
        out["events_per_demonstration"] = [d.log.events for d in demos]
        out["demonstrations_reached_goal"] = sum(bool(d.success) for d in demos)
    out["episodes_in_memory"] = len(memory)
    return out


def _names(agent: AIRAgent) -> dict[int, str]:
    names: dict[int, str] = {}
    for name, i in agent.ids.items():  # behaviors with equal schema sets share an id
        names[i] = f"{names[i]}/{name}" if i in names else name
    return names


def write_drive_outputs(out: Path, summary: Mapping[str, Any], agent: AIRAgent, office: OfficeMap, run: RunRecord,
                        demos: Sequence[RunRecord], gif: bool) -> list[Path]:
    """``summary.json``, ``trajectory.png``, ``run_bag/`` (the run as a ROS 2 bag), ``belief.png`` (one
    frame of what AIR believes, halfway along its run) and, with ``gif``, ``run.gif`` into ``out``."""
    names = _names(agent)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    verdict = "reached" if run.success else "did not reach"
    title = (f"AIR {verdict} the goal: {summary['path_length_m']:.1f} m "
             f"(shortest {summary['shortest_path_m']:.1f} m), {summary['time_s']:.0f} s")
    files = [out / "summary.json", trajectory_png(out / "trajectory.png", office, run, names, demos, title)]
    files.append(write_agent_bag(out / "run_bag", agent, run))
    if any(run.log.beliefs) and run.poses:
        demo_of = {int(d.log.episode_id): d for d in demos if d.log.episode_id is not None}
        belief_frame(office, run, len(run.poses) // 2, names, demo_of).savefig(out / "belief.png")
        files.append(out / "belief.png")
    if gif:
        files.append(run_gif(out / "run.gif", office, run, names=names, demonstrations=demos))
    return files


def _timed(sim: Any, progress: Progress) -> Any:
    return TimedSimulation(sim, progress)


def _start(plan: DrivePlan, seeds: Seeds) -> Pose:
    """The start pose: ``--start``, or the seeded pose in the route's start room."""
    if plan.pose is not None:
        return plan.pose
    assert plan.route is not None  # plan_drive requires a route without a pose
    return seeded_start(plan.office, plan.route.start_room, seeds)


def record_demo(plan: DrivePlan, out: Path, demos: int, seed: int, *, gif: bool = True,
                progress: bool = True) -> tuple[dict[str, Any], list[Path], RunRecord]:
    """``demo``: a fresh ``out/memory.sqlite``, ``demos`` demonstrations of the plan's route (each with its
    own streams, ``Seeds(seed).demonstration(k)``), then AIR's drive (``Seeds(seed)``); writes the outputs."""
    assert plan.route is not None
    route, office = plan.route, plan.office
    out = out_dir(out)
    mem_path = out / "memory.sqlite"
    for suffix in ("", "-wal", "-shm"):
        Path(str(mem_path) + suffix).unlink(missing_ok=True)
    seeds = Seeds(seed)
    with EpisodicMemory.open(mem_path, OBS_DIM) as memory:
        agent = AIRAgent(memory, office, plan.goal_room, plan.config)
        recs = []
        with Progress(demos, "demonstrations", enabled=progress) as bar, memory.provenance("demonstration", seed):
            for k in range(demos):
                s = seeds.demonstration(k)  # each demonstration has its own noise and start streams
                start = seeded_start(office, route.start_room, s)
                recs.append(agent.demonstrate(noisy_simulation(office, s), route, start))
                bar.update(1)
        with Progress(DEFAULT_TIME_LIMIT_S, "AIR's drive", "s simulated", enabled=progress) as bar, \
                memory.provenance("own-run", seed):
            run_rec = agent.drive(_timed(noisy_simulation(office, seeds), bar), _start(plan, seeds))
        summary = drive_summary(run_rec, plan, memory, recs)
    files = write_drive_outputs(out, summary, agent, office, run_rec, recs, gif)
    return summary, files + [mem_path], run_rec


def train(plan: DrivePlan, memory_path: Path, seed: int, *, progress: bool = True) -> tuple[RunRecord, int]:
    """``train``: one demonstration of the plan's route from ``Seeds(seed)`` into the memory file (created if
    needed; the route ledger beside it learns the route). Returns the record and the episodes in memory."""
    assert plan.route is not None
    seeds = Seeds(seed)
    with EpisodicMemory.open(memory_path, OBS_DIM) as memory:
        agent = AIRAgent(memory, plan.office, plan.goal_room, plan.config)
        with Progress(DEFAULT_TIME_LIMIT_S, "demonstration", "s simulated", enabled=progress) as bar, \
                memory.provenance("demonstration", seed):
            rec = agent.demonstrate(_timed(noisy_simulation(plan.office, seeds), bar), plan.route, _start(plan, seeds))
        if rec.log.episode_id is not None:  # errands know which routes the memory has been taught
            ledger = RouteLedger(memory_path, {int(i) for i in memory.episode_ids})
            ledger.add(plan.route.start_room, plan.route.goal_room, rec.log.episode_id)
        return rec, len(memory)


def _kinds_in(path: Path, goal: str) -> dict[str, int]:
    """How many episodes of the goal the memory held before the drive, by kind, and how many reached it
    (read as a snapshot: the file is left as it was)."""
    episodes = [e for e in inspect_memory(path)["episodes"] if e["goal_name"] == goal]
    return {"goal_episodes_in_memory": len(episodes),
            "goal_demonstrations_in_memory": sum(e["kind"] == "demonstration" for e in episodes),
            "goal_own_runs_in_memory": sum(e["kind"] == "own-run" for e in episodes),
            "goal_episodes_reached": sum(bool(e["reached"]) for e in episodes)}


def keeps(remember: Remember, success: bool) -> bool:
    """Whether ``run --remember REMEMBER`` appends a drive that did (``success``) or did not reach its goal."""
    return remember == "all" or (remember == "reached" and success)


def run(plan: DrivePlan, memory_path: Path, memory: EpisodicMemory, out: Path, seed: int, *,
        remember: Remember = "all", gif: bool = False, progress: bool = True
        ) -> tuple[dict[str, Any], list[Path], RunRecord, bool]:
    """``run``: AIR drives with ``memory`` (:func:`open_run_memory`) from ``Seeds(seed)``; its episode is
    appended to the memory file if ``remember`` keeps it. Returns summary, files, record, remembered."""
    seeds = Seeds(seed)
    kinds = _kinds_in(memory_path, room_goal_name(plan.goal_room))
    agent = AIRAgent(memory, plan.office, plan.goal_room, plan.config)
    with Progress(DEFAULT_TIME_LIMIT_S, "AIR's drive", "s simulated", enabled=progress) as bar:
        rec = agent.drive(_timed(noisy_simulation(plan.office, seeds), bar), _start(plan, seeds))
    keep = keeps(remember, rec.success)
    stored = None
    if keep and rec.log.episode_id is not None:
        episode: Episode = memory.episode(len(memory) - 1)
        with EpisodicMemory.open(memory_path, OBS_DIM) as disk, disk.provenance("own-run", seed):
            for i in range(len(memory.behaviors_table())):
                disk.behavior_id(memory.behavior_spec(i))
            stored = disk.append_episode(episode)
            total = len(disk)
    else:
        total = len(memory) - (1 if rec.log.episode_id is not None else 0)
    summary = drive_summary(rec, plan, memory)
    summary.update(episodes_in_memory=total, **kinds, seed=seed, remember=remember, episode_id=stored)
    files = write_drive_outputs(out_dir(out), summary, agent, plan.office, rec, [], gif)
    return summary, files, rec, keep
