"""The ``episodic-air`` command line: demo, train, run, inspect, import, replay, ...

Every subcommand has ``--help``. A user's mistake (a bad file, a bad value) ends with a one-line
``episodic-air: error: ...`` on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from episodic_air.config import load_air_config
from episodic_air.outputs import out_dir
from episodic_air.robot import OBS_DIM

__all__ = ["build_parser", "main"]


@dataclass(frozen=True)
class _Plan:
    """What a command drives, checked before any file is opened or created.

    ``route`` is ``None`` only for ``run --start`` without ``--from``; ``pose`` is the ``--start`` pose;
    ``floor_m`` the shortest path from the start (room centre or ``--start`` pose) to the goal room."""

    route: Any
    office: Any
    config: Any
    goal_room: int
    pose: tuple[float, float, float] | None
    floor_m: float


def _parse_pose(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise ValueError(f"--start: expected X,Y,YAW_DEG (m, m, degrees), got {text!r}")
    return (values[0], values[1], math.radians(values[2]))


def _plan(args: argparse.Namespace) -> _Plan:
    """Route (a file, or planned from ``--map/--from/--to``), map, config and start pose, all checked
    before any file is opened or created; every problem is a one-line ``ValueError``."""
    from episodic_air.behavior.subsystem import default_library
    from episodic_air.demonstration import Demonstrator, load_route
    from episodic_air.planner import check_room, plan_route
    from episodic_air.world.maps import MAPS, load_map
    from episodic_air.world.shortest_path import shortest_path, shortest_path_from

    start_text = getattr(args, "start", None)
    planned = args.map is not None or args.from_room is not None or args.to_room is not None
    if args.route is not None and planned:
        raise ValueError("--route names its own map and rooms: give either --route or --map/--from/--to")
    if planned:
        if args.to_room is None:
            raise ValueError("--to: the goal room is required with --map/--from")
        if args.from_room is None and start_text is None:
            raise ValueError("--from: the start room is required (or, for run, --start X,Y,YAW_DEG)")
        map_name = args.map or "office"
        if map_name not in MAPS and not Path(map_name).is_file():
            raise ValueError(f"--map: {map_name!r} is neither a shipped map ({', '.join(MAPS.names())}) nor a map file")
        office = load_map(map_name)
        if args.from_room is None:
            route = None
            check_room(office, args.to_room)
        else:
            route = plan_route(office, args.from_room, args.to_room)
    else:
        route = load_route(args.route or "room8_to_room2", default_library())
        office = load_map(route.map)
        Demonstrator(route, office)  # raises if the route's rooms are not on its map
    goal_room = args.to_room if route is None else route.goal_room
    pose = None
    if start_text is not None:
        pose = _parse_pose(start_text)
        x, y = pose[0], pose[1]
        if office.room_at(x, y) is None and not office.in_hallway(x, y):
            raise ValueError(f"--start: ({x:g}, {y:g}) is not on the floor of map '{office.name}'")
        if office.rooms[goal_room].contains(x, y, 1.0):
            raise ValueError(f"--start: ({x:g}, {y:g}) is already in the goal room {goal_room}")
        try:
            floor = shortest_path_from(office, (x, y), goal_room).length
        except ValueError as exc:
            raise ValueError(f"--start: ({x:g}, {y:g}): {exc}") from None
    else:
        assert route is not None  # without --start, --from (or --route) is required above
        floor = shortest_path(office, route.start_room, route.goal_room).length
    return _Plan(route, office, load_air_config(args.config), goal_room, pose, floor)


def _setup(memory: Any, plan: _Plan) -> Any:
    from episodic_air.agent import AIRAgent

    return AIRAgent(memory, plan.office, plan.goal_room, plan.config)


def _start(plan: _Plan, seeds: Any) -> Any:
    from episodic_air.world.noisy import seeded_start

    """The start pose: ``--start``, or the seeded pose in the route's start room."""
    return plan.pose if plan.pose is not None else seeded_start(plan.office, plan.route.start_room, seeds)


def _summary(run: Any, plan: _Plan, memory: Any, demos: list[Any]) -> dict[str, Any]:
    floor = plan.floor_m
    return {
        "success": bool(run.success),
        "path_length_m": round(run.path_length_m, 3),
        "shortest_path_m": round(floor, 3),
        "path_ratio": round(run.path_length_m / floor, 3),
        "time_s": round(run.time_s, 2),
        "collisions": run.collisions,
        "events": run.events,
        "events_per_demonstration": [d.events for d in demos],
        "demonstrations_reached_goal": sum(bool(d.success) for d in demos),
        "episodes_in_memory": len(memory),
    }


def _write_outputs(out: Path, summary: dict[str, Any], agent: Any, office: Any, run: Any, demos: list[Any],
                   gif: bool) -> list[Path]:
    from episodic_air.pictures import belief_frame, run_gif, trajectory_png

    names: dict[int, str] = {}
    for name, i in agent.ids.items():  # behaviors with equal schema sets share an id
        names[i] = f"{names[i]}/{name}" if i in names else name
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    verdict = "reached" if run.success else "did not reach"
    title = (f"AIR {verdict} the goal: {summary['path_length_m']:.1f} m "
             f"(shortest {summary['shortest_path_m']:.1f} m), {summary['time_s']:.0f} s")
    files = [out / "summary.json", trajectory_png(out / "trajectory.png", office, run, names, demos, title)]
    from episodic_air.logs.bag_writer import write_agent_bag

    files.append(write_agent_bag(out / "run_bag", agent, run))  # the run as a ROS 2 bag (MCAP)
    if any(run.beliefs) and run.poses:  # one frame of what AIR believes, halfway along its run
        demo_of = {int(d.episode_id): d for d in demos if d.episode_id is not None}
        belief_frame(office, run, len(run.poses) // 2, names, demo_of).savefig(out / "belief.png")
        files.append(out / "belief.png")
    if gif:
        files.append(run_gif(out / "run.gif", office, run, names=names, demonstrations=demos))
    return files


def _demo(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from episodic_air.memory import EpisodicMemory
    from episodic_air.seeding import Seeds
    from episodic_air.world.noisy import noisy_simulation, seeded_start

    plan = _plan(args)
    out = out_dir(args.out)
    mem_path = out / "memory.sqlite"
    for suffix in ("", "-wal", "-shm"):
        Path(str(mem_path) + suffix).unlink(missing_ok=True)
    with EpisodicMemory.open(mem_path, OBS_DIM) as memory:
        agent = _setup(memory, plan)
        route, office = plan.route, plan.office
        demos = []
        seeds = Seeds(args.seed)
        for k in tqdm(range(args.demos), desc="demonstrations", disable=None):
            s = seeds.demonstration(k)  # each demonstration has its own noise and start streams
            start = seeded_start(office, route.start_room, s)
            demos.append(agent.demonstrate(noisy_simulation(office, s), route, start))
        run = agent.drive(noisy_simulation(office, seeds), seeded_start(office, route.start_room, seeds))
        summary = _summary(run, plan, memory, demos)
    files = _write_outputs(out, summary, agent, office, run, demos, gif=not args.no_gif)
    print(json.dumps(summary, indent=2))
    print("wrote " + ", ".join(str(f) for f in files + [mem_path]))
    return 0 if run.success else 1


def _train(args: argparse.Namespace) -> int:
    from episodic_air.errands import RouteLedger
    from episodic_air.memory import EpisodicMemory
    from episodic_air.seeding import Seeds
    from episodic_air.world.noisy import noisy_simulation

    plan = _plan(args)
    with EpisodicMemory.open(args.memory, OBS_DIM) as memory:
        agent = _setup(memory, plan)
        seeds = Seeds(args.seed)
        rec = agent.demonstrate(noisy_simulation(plan.office, seeds), plan.route, _start(plan, seeds))
        if rec.episode_id is not None:  # errands know which routes the memory has been taught
            ledger = RouteLedger(Path(args.memory), {int(i) for i in memory.episode_ids})
            ledger.add(plan.route.start_room, plan.route.goal_room, rec.episode_id)
        verdict = "reached" if rec.success else "not reached"
        print(f"recorded episode {rec.episode_id}: {rec.events} events, goal {verdict} in {rec.time_s:.1f} s; "
              f"{len(memory)} episodes in {args.memory}")
    return 0 if rec.success else 1


def _run(args: argparse.Namespace) -> int:
    from episodic_air.memory import EpisodicMemory, MemoryFileError
    from episodic_air.seeding import Seeds
    from episodic_air.world.noisy import noisy_simulation

    if not Path(args.memory).exists():
        raise MemoryFileError(f"{args.memory}: no such memory file (record one with 'episodic-air train')")
    plan = _plan(args)
    out = out_dir(args.out)
    with EpisodicMemory.open(args.memory) as memory:
        if memory.m != OBS_DIM:
            raise MemoryFileError(f"{args.memory}: stores m={memory.m} readings, the Pioneer gives {OBS_DIM}")
        agent = _setup(memory, plan)
        seeds = Seeds(args.seed)
        run = agent.drive(noisy_simulation(plan.office, seeds), _start(plan, seeds))
        summary = _summary(run, plan, memory, [])
    files = _write_outputs(out, summary, agent, plan.office, run, [], gif=args.gif)
    print(json.dumps(summary, indent=2))
    print("wrote " + ", ".join(str(f) for f in files))
    return 0 if run.success else 1


def _inspect(args: argparse.Namespace) -> int:
    from episodic_air.memory import MemoryFileError, inspect_memory

    if not Path(args.file).exists():
        raise MemoryFileError(f"{args.file}: no such memory file")
    info = inspect_memory(args.file)
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print(f"{info['path']}: m={info['m']}, {len(info['episodes'])} episodes, {len(info['behaviors'])} behaviors")
    for e in info["episodes"]:
        print(f"  episode {e['id']:4d}  goal {e['goal_name'] or '-':8s} events {e['events']:5d}  "
              f"reached {'yes' if e['reached'] else 'no ':3s}  total reward {e['total_reward']:.3f}  "
              f"last tick {'-' if e['last_tick'] is None else e['last_tick']}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="episodic-air", description="AIR: episodic-memory-based robot control")
    sub = parser.add_subparsers(dest="command")

    def common(p: argparse.ArgumentParser) -> None:
        p.add_argument("--route", default=None,
                       help="a shipped route name or a route TOML file (default room8_to_room2)")
        p.add_argument("--map", default=None,
                       help="with --from/--to: a shipped map name or a map TOML file (default office)")
        p.add_argument("--from", dest="from_room", type=int, default=None, metavar="A",
                       help="start room: the route is planned from the map's hallways")
        p.add_argument("--to", dest="to_room", type=int, default=None, metavar="B", help="goal room (with --from)")
        p.add_argument("--config", default=None, help="'paper', 'default' (the default) or an AIR config TOML")

    demo = sub.add_parser("demo", help="demonstrate Room 8 -> Room 2, then let AIR drive it (the main job)")
    demo.add_argument("--out", default="runs/demo", help="output folder (default runs/demo)")
    demo.add_argument("--demos", type=int, default=5, help="number of demonstrations (default 5)")
    demo.add_argument("--seed", type=int, default=0, help="seed of AIR's run; the demonstrations derive theirs")
    demo.add_argument("--no-gif", action="store_true", help="skip the animated GIF")
    common(demo)
    demo.set_defaults(func=_demo)

    train = sub.add_parser("train", help="record one demonstration into a memory file (created if needed)")
    train.add_argument("--memory", required=True, help="the SQLite memory file")
    train.add_argument("--seed", type=int, default=1, help="noise and start-pose seed")
    common(train)
    train.set_defaults(func=_train)

    run = sub.add_parser("run", help="let AIR drive with a memory file; the run is remembered")
    run.add_argument("--memory", required=True, help="the SQLite memory file")
    run.add_argument("--out", default="runs/run", help="output folder (default runs/run)")
    run.add_argument("--seed", type=int, default=0, help="noise and start-pose seed")
    run.add_argument("--gif", action="store_true", help="also write an animated GIF")
    run.add_argument("--start", default=None, metavar="X,Y,YAW_DEG",
                     help="start at this pose (m, m, degrees) instead of in the start room")
    common(run)
    run.set_defaults(func=_run)

    insp = sub.add_parser("inspect", help="list the episodes, events and goals of a memory file")
    insp.add_argument("file", help="the SQLite memory file")
    insp.add_argument("--json", action="store_true", help="print JSON")
    insp.set_defaults(func=_inspect)

    from episodic_air.experiments.reproduce import add_parser as add_reproduce

    add_reproduce(sub)

    from episodic_air.evaluation.evaluate import add_parser as add_evaluate

    add_evaluate(sub)

    from episodic_air.errands import add_parser as add_errands

    add_errands(sub)

    from episodic_air.logs.importer import add_parser as add_import

    add_import(sub)

    from episodic_air.logs.replay import add_parser as add_replay

    add_replay(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    if getattr(args, "demos", 1) < 1:
        parser.error("--demos: expected an integer >= 1")
    try:
        for opt in ("seed", "first_seed"):
            value = getattr(args, opt, 0)
            if value < 0:
                raise ValueError(f"--{opt.replace('_', '-')}: expected an integer >= 0, got {value}")
        return int(args.func(args))
    except (ValueError, OSError) as exc:
        print(f"episodic-air: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
