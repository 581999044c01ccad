"""``episodic-air demo``: demonstrations Room 8 -> Room 2 into a fresh memory, then AIR drives it alone."""

from __future__ import annotations

import argparse

from episodic_air.commands.common import (
    EXIT_CODES,
    ROUTE_OPTIONS,
    add_gif,
    add_route_options,
    add_seed,
    check_drive_config,
    command_line,
    positive_int,
    seed_of,
)

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``demo``."""
    p = sub.add_parser("demo", help="demonstrate Room 8 -> Room 2, then let AIR drive it (the main job)",
                       description="Record --demos demonstrations of the route into a fresh DIR/memory.sqlite, "
                                   "then let AIR drive it on its own; write summary.json, trajectory.png, "
                                   "belief.png and run_bag/ into DIR (and run.gif with --gif). 'make demo' is "
                                   "this with --seed 0. Demonstration k (1, 2, ...) draws its noise and start "
                                   "from its own stream of the seed, Seeds(S).demonstration(k - 1); 'inspect' "
                                   "names it 'demo --seed S ..., demonstration k'.",
                       epilog=EXIT_CODES)
    p.add_argument("--out", default="runs/demo", metavar="DIR", help="output folder (default runs/demo)")
    p.add_argument("--demos", type=positive_int, default=5, metavar="K", help="number of demonstrations (default 5)")
    add_seed(p, "AIR's run and the demonstrations (demonstration k draws from Seeds(S).demonstration(k - 1))")
    add_gif(p)
    add_route_options(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Plan (every check first), then :func:`episodic_air.drives.record_demo`."""
    # Imported here, not at the top: --help and argument errors load no numpy.
    import json

    from episodic_air.config import load_air_config
    from episodic_air.drive_plan import plan_drive
    from episodic_air.errors import OptionError, PathError, bad_input
    from episodic_air.outputs import check_out_dir

    with bad_input(OptionError):
        plan = plan_drive(load_air_config(args.config), route=args.route, map_name=args.map,
                          from_room=args.from_room, to_room=args.to_room)
    check_drive_config(plan.config, source=args.config)
    with bad_input(PathError):
        out = check_out_dir(args.out)
    # Imported only now: a refusal above loads no simulator, numba or matplotlib.
    from episodic_air.drives import record_demo
    from episodic_air.memory.origin import recorded_by

    seed = seed_of(args)
    print(f"seed {seed} (give --seed {seed} to drive this run again)", flush=True)
    with recorded_by(command_line("demo", seed, args, (("--demos", "demos"), *ROUTE_OPTIONS))):
        summary, files, rec = record_demo(plan, out, args.demos, seed, gif=args.gif)
    print(json.dumps(summary, indent=2))
    print("wrote " + ", ".join(str(f) for f in files))
    return 0 if rec.success else 1
