"""What ``demo``, ``train`` and ``run`` drive: a plan checked before any file is touched, then the drive.

:func:`plan_drive` turns the command's choices (a route file, or a map with start and goal rooms;
an optional start pose) into a :class:`DrivePlan`, and raises a one-line ``ValueError`` naming the
option for every problem, before any file or folder is created. :func:`record_demo`,
:func:`train` and :func:`run` then drive it in the noisy office (:mod:`episodic_air.world.noisy`),
each from one run seed: the seed reproduces the drive exactly.

Poses are in the map's frame: metres, x to the right (east) and y up (north) of the map's drawing,
yaw in degrees counter-clockwise from +x on the command line (radians inside).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from episodic_air.agent import AIRAgent, air_config_for_pioneer, behavior_table, with_fallback_behavior
from episodic_air.behavior.subsystem import default_library
from episodic_air.config import AIRConfig, ConfigError
from episodic_air.demonstration import Demonstrator, Route, load_route
from episodic_air.episodes import RunRecord
from episodic_air.errands import RouteLedger
from episodic_air.logs.bag_writer import write_agent_bag
from episodic_air.memory import Episode, EpisodicMemory, MemoryFileError, inspect_memory
from episodic_air.outputs import out_dir
from episodic_air.pictures import belief_frame, run_gif, trajectory_png
from episodic_air.planner import check_room, plan_route
from episodic_air.progress import Progress, TimedSimulation
from episodic_air.robot import OBS_DIM
from episodic_air.seeding import Seeds
from episodic_air.task import DEFAULT_TIME_LIMIT_S, room_goal_name
from episodic_air.world.maps import MAPS, OfficeMap, load_map
from episodic_air.world.noisy import noisy_simulation, seeded_start
from episodic_air.world.shortest_path import shortest_path, shortest_path_from
from episodic_air.world.simulation import Pose

__all__ = ["REMEMBER", "DrivePlan", "Remember", "check_agent_config", "check_memory_file", "drive_summary",
           "keeps", "open_run_memory", "parse_pose", "plan_drive", "record_demo", "run", "train", "write_drive_outputs"]

Remember = Literal["all", "reached", "none"]
REMEMBER: tuple[Remember, ...] = ("all", "reached", "none")
"""What ``run`` keeps of its drive in the memory file: every drive, only drives that reached the goal, none."""


@dataclass(frozen=True)
class DrivePlan:
    """What a command drives, checked before any file is opened or created.

    ``route`` is ``None`` only for ``run --start`` without ``--from``; ``pose`` is the ``--start`` pose
    (radians); ``floor_m`` the shortest path from the start (room centre or ``--start`` pose) to the goal
    room."""

    route: Route | None
    office: OfficeMap
    config: AIRConfig
    goal_room: int
    pose: Pose | None
    floor_m: float

    def start(self, seeds: Seeds) -> Pose:
        """The start pose: ``--start``, or the seeded pose in the route's start room."""
        if self.pose is not None:
            return self.pose
        assert self.route is not None  # plan_drive requires a route without a pose
        return seeded_start(self.office, self.route.start_room, seeds)


def parse_pose(text: str, option: str = "--start") -> Pose:
    """``"X,Y,YAW_DEG"`` (m, m, degrees) -> ``(x, y, yaw_rad)``; anything else is a one-line ValueError."""
    parts = text.split(",")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise ValueError(f"{option}: expected X,Y,YAW_DEG (m, m, degrees), got {text!r}")
    return (values[0], values[1], math.radians(values[2]))


def plan_drive(config: AIRConfig, *, route: str | None = None, map_name: str | None = None,
               from_room: int | None = None, to_room: int | None = None, start: str | None = None) -> DrivePlan:
    """The route (a file, or planned from ``map_name``/``from_room``/``to_room``), map and start pose,
    all checked before any file is opened or created; every problem is a one-line ``ValueError``."""
    planned = map_name is not None or from_room is not None or to_room is not None
    if route is not None and planned:
        raise ValueError("--route names its own map and rooms: give either --route or --map/--from/--to")
    the_route: Route | None
    if planned:
        if to_room is None:
            raise ValueError("--to: the goal room is required with --map/--from")
        if from_room is None and start is None:
            raise ValueError("--from: the start room is required (or, for run, --start X,Y,YAW_DEG)")
        name = map_name or "office"
        if name not in MAPS and not Path(name).is_file():
            raise ValueError(f"--map: {name!r} is neither a shipped map ({', '.join(MAPS.names())}) nor a map file")
        office = load_map(name)
        if from_room is None:
            the_route = None
            check_room(office, to_room)
        else:
            the_route = plan_route(office, from_room, to_room)
    else:
        the_route = load_route(route or "room8_to_room2", default_library())
        office = load_map(the_route.map)
        Demonstrator(the_route, office)  # raises if the route's rooms are not on its map
    goal_room = to_room if the_route is None else the_route.goal_room
    assert goal_room is not None
    pose = None
    if start is not None:
        pose = parse_pose(start)
        x, y = pose[0], pose[1]
        if office.room_at(x, y) is None and not office.in_hallway(x, y):
            raise ValueError(f"--start: ({x:g}, {y:g}) is not on the floor of map '{office.name}' "
                             f"(see 'episodic-air map {office.name}')")
        if office.rooms[goal_room].contains(x, y, 1.0):
            raise ValueError(f"--start: ({x:g}, {y:g}) is already in the goal room {goal_room}")
        try:
            floor = shortest_path_from(office, (x, y), goal_room).length
        except ValueError as exc:
            raise ValueError(f"--start: ({x:g}, {y:g}): {exc}") from None
    else:
        assert the_route is not None  # without --start, --from (or --route) is required above
        floor = shortest_path(office, the_route.start_room, the_route.goal_room).length
    return DrivePlan(the_route, office, config, goal_room, pose, floor)


def check_memory_file(path: Path, *, create: bool) -> list[str]:
    """Check the memory file a command will write, before anything is written: an existing file must be a
    memory of the Pioneer's 32 readings (opened read-only), a new one (``create``) needs its folder. Returns
    the behavior specs it registers, in id order. Every problem is a one-line :class:`MemoryFileError`."""
    if not path.exists():
        if not create:
            raise MemoryFileError(f"{path}: no such memory file (record one with 'episodic-air train')")
        if not path.parent.is_dir():
            raise MemoryFileError(f"{path}: cannot create a memory file (no directory {path.parent})")
        RouteLedger(path)  # a stray ledger beside it must be one
        return []
    with EpisodicMemory.open(path, readonly=True, snapshot=True) as disk:
        if disk.m != OBS_DIM:
            raise MemoryFileError(f"{path}: stores m = {disk.m} readings, the Pioneer gives {OBS_DIM}")
        specs = [disk.behavior_spec(i) for i in range(len(disk.behaviors_table()))]
    RouteLedger(path)
    return specs


def check_agent_config(config: AIRConfig, specs: Sequence[str] = (), source: str | None = None) -> None:
    """Refuse a configuration the Pioneer cannot take (``sampling.sensor_max``, ``selection.fallback_behavior``
    for a memory whose behaviors are ``specs``), as :class:`AIRAgent` would, before any file is touched; the
    one-line :class:`ConfigError` names ``source`` (the ``--config`` file) when given."""
    ram = EpisodicMemory(OBS_DIM)
    for spec in specs:
        ram.behavior_id(spec)
    ids, _ = behavior_table(ram, default_library())
    try:
        with_fallback_behavior(air_config_for_pioneer(config), ids, "wander")
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}" if source else str(exc)) from None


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
        "events": run.events,
    }
    if demos is not None:
        out["events_per_demonstration"] = [d.events for d in demos]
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
    if any(run.beliefs) and run.poses:
        demo_of = {int(d.episode_id): d for d in demos if d.episode_id is not None}
        belief_frame(office, run, len(run.poses) // 2, names, demo_of).savefig(out / "belief.png")
        files.append(out / "belief.png")
    if gif:
        files.append(run_gif(out / "run.gif", office, run, names=names, demonstrations=demos))
    return files


def _timed(sim: Any, progress: Progress) -> Any:
    return TimedSimulation(sim, progress)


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
            run_rec = agent.drive(_timed(noisy_simulation(office, seeds), bar), plan.start(seeds))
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
            rec = agent.demonstrate(_timed(noisy_simulation(plan.office, seeds), bar), plan.route, plan.start(seeds))
        if rec.episode_id is not None:  # errands know which routes the memory has been taught
            ledger = RouteLedger(memory_path, {int(i) for i in memory.episode_ids})
            ledger.add(plan.route.start_room, plan.route.goal_room, rec.episode_id)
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


def open_run_memory(path: Path) -> EpisodicMemory:
    """A copy in RAM of the memory file that ``run`` drives with (read-only: the file is not touched), or a
    one-line :class:`MemoryFileError` (no such file, not a memory, not the Pioneer's 32 readings)."""
    if not path.exists():
        raise MemoryFileError(f"{path}: no such memory file (record one with 'episodic-air train')")
    ram = EpisodicMemory.copy_in_ram(path)
    if ram.m != OBS_DIM:
        raise MemoryFileError(f"{path}: stores m = {ram.m} readings, the Pioneer gives {OBS_DIM}")
    from episodic_air.logs.importer import refuse_opaque  # a log's labels that name no schema cannot be driven

    refuse_opaque([ram.behavior_spec(i) for i in range(len(ram.behaviors_table()))], str(path))
    return ram


def run(plan: DrivePlan, memory_path: Path, memory: EpisodicMemory, out: Path, seed: int, *,
        remember: Remember = "all", gif: bool = False, progress: bool = True
        ) -> tuple[dict[str, Any], list[Path], RunRecord, bool]:
    """``run``: AIR drives with ``memory`` (:func:`open_run_memory`) from ``Seeds(seed)``; its episode is
    appended to the memory file if ``remember`` keeps it. Returns summary, files, record, remembered."""
    seeds = Seeds(seed)
    kinds = _kinds_in(memory_path, room_goal_name(plan.goal_room))
    agent = AIRAgent(memory, plan.office, plan.goal_room, plan.config)
    with Progress(DEFAULT_TIME_LIMIT_S, "AIR's drive", "s simulated", enabled=progress) as bar:
        rec = agent.drive(_timed(noisy_simulation(plan.office, seeds), bar), plan.start(seeds))
    keep = keeps(remember, rec.success)
    stored = None
    if keep and rec.episode_id is not None:
        episode: Episode = memory.episode(len(memory) - 1)
        with EpisodicMemory.open(memory_path, OBS_DIM) as disk, disk.provenance("own-run", seed):
            for i in range(len(memory.behaviors_table())):
                disk.behavior_id(memory.behavior_spec(i))
            stored = disk.append_episode(episode)
            total = len(disk)
    else:
        total = len(memory) - (1 if rec.episode_id is not None else 0)
    summary = drive_summary(rec, plan, memory)
    summary.update(episodes_in_memory=total, **kinds, seed=seed, remember=remember, episode_id=stored)
    files = write_drive_outputs(out_dir(out), summary, agent, plan.office, rec, [], gif)
    return summary, files, rec, keep
