"""The ``episodic-air`` command line."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

__all__ = ["main"]


def _demo(args: argparse.Namespace) -> int:
    import numpy as np
    from tqdm import tqdm

    from episodic_air.agent import AIRAgent
    from episodic_air.config import default_config, load_config
    from episodic_air.demonstration import load_route
    from episodic_air.memory import EpisodicMemory
    from episodic_air.world.maps import load_map
    from episodic_air.world.render import draw_map, draw_path, new_figure
    from episodic_air.world.shortest_path import shortest_path
    from episodic_air.world.simulation import OfficeSimulation, start_pose

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    office = load_map("office")
    route = load_route("room8_to_room2")
    config = load_config(args.config) if args.config else default_config()
    mem_path = out / "memory.sqlite"
    if mem_path.exists():
        mem_path.unlink()
    sigma, dropout = 0.05, 0.02  # sonar noise (m) and dropout probability of every run
    with EpisodicMemory.open(mem_path, 32) as memory:
        agent = AIRAgent(memory, office, route.goal_room, config)
        demos = []
        for k in tqdm(range(args.demos), desc="demonstrations", disable=None):
            seed = args.seed * 1000 + k + 1
            sim = OfficeSimulation(office, seed=seed, sonar_noise_sigma=sigma, dropout_prob=dropout)
            pose = start_pose(office, route.start_room, np.random.default_rng(seed))
            demos.append(agent.demonstrate(sim, route, pose))
        sim = OfficeSimulation(office, seed=args.seed, sonar_noise_sigma=sigma, dropout_prob=dropout)
        run = agent.drive(sim, start_pose(office, route.start_room, np.random.default_rng(args.seed)))
        floor = shortest_path(office, route.start_room, route.goal_room).length
        summary = {
            "success": run.success,
            "path_length_m": round(run.path_length_m, 3),
            "shortest_path_m": round(floor, 3),
            "time_s": round(run.time_s, 2),
            "events_per_demonstration": [d.events for d in demos],
            "demonstrations_succeeded": sum(d.success for d in demos),
            "episodes_in_memory": len(memory),
            "config": "default" if not args.config else str(args.config),
        }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    fig, ax = new_figure(office)
    draw_map(ax, office)
    for d in demos:
        draw_path(ax, np.array(d.poses)[:, :2], color="#999999", linewidth=1.0)
    if run.poses:
        draw_path(ax, np.array(run.poses)[:, :2], labels=run.behaviors, label="AIR")
    if run.event_poses:
        ev = np.array(run.event_poses)
        ax.plot(ev[:, 0], ev[:, 1], ".", color="k", markersize=3)
    fig.savefig(out / "trajectory.png")
    print(json.dumps(summary, indent=2))
    print(f"wrote {out / 'summary.json'}, {out / 'trajectory.png'}, {mem_path}")
    return 0 if run.success else 1


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="episodic-air", description=__doc__)
    sub = parser.add_subparsers(dest="command")
    demo = sub.add_parser("demo", help="demonstrate Room 8 -> Room 2, then let AIR drive it")
    demo.add_argument("--out", default="runs/demo", help="output folder (default runs/demo)")
    demo.add_argument("--demos", type=int, default=5, help="number of demonstrations (default 5)")
    demo.add_argument("--seed", type=int, default=0, help="seed of AIR's run; demonstrations derive theirs")
    demo.add_argument("--config", default=None, help="an AIR config TOML (default: the default preset)")
    demo.set_defaults(func=_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return int(args.func(args))
    except (ValueError, OSError) as exc:
        print(f"episodic-air: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
