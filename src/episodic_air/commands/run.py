"""``episodic-air run``: AIR drives with a memory file, from the start room or a given pose."""

from __future__ import annotations

import argparse

from episodic_air.commands.common import (
    EXIT_CODES,
    FRAME,
    ROUTE_OPTIONS,
    add_gif,
    add_route_options,
    add_seed,
    check_drive_config,
    command_line,
    seed_of,
)

__all__ = ["REMEMBER_CHOICES", "add_parser", "run"]

REMEMBER_CHOICES = ("all", "reached", "none")
"""The choices of ``--remember``: :data:`episodic_air.drives.REMEMBER` (a test holds the two equal)."""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``run``."""
    p = sub.add_parser("run", help="let AIR drive with a memory file; what it remembers of the run is your choice",
                       description="AIR drives from the readings alone, recalling the memory's episodes of its "
                                   "goal. The memory is read into RAM; the drive is appended to the file "
                                   "afterwards only if --remember keeps it. " + FRAME,
                       epilog=EXIT_CODES)
    p.add_argument("--memory", required=True, metavar="FILE", help="the SQLite memory file")
    p.add_argument("--out", default="runs/run", metavar="DIR", help="output folder (default runs/run)")
    add_seed(p, "the sonar noise and the start pose")
    p.add_argument("--remember", choices=REMEMBER_CHOICES, default="reached",
                   help="which drives become an episode of the memory: all, reached (the default: a failed "
                        "drive in memory steers later drives into the same failure) or none")
    add_gif(p)
    add_route_options(p, start=True)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Plan and read the memory (every check first), then :func:`episodic_air.drives.run`."""
    # Imported here, not at the top: --help and argument errors load no numpy.
    import json
    from pathlib import Path

    from episodic_air.config import load_air_config
    from episodic_air.drive_plan import open_run_memory, plan_drive
    from episodic_air.errors import OptionError, PathError, bad_input
    from episodic_air.outputs import check_out_dir

    memory_path = Path(args.memory)
    memory = open_run_memory(memory_path)
    with bad_input(OptionError):
        plan = plan_drive(load_air_config(args.config), route=args.route, map_name=args.map,
                          from_room=args.from_room, to_room=args.to_room, start=args.start)
    check_drive_config(plan.config, [memory.behavior_spec(i) for i in range(len(memory.behaviors_table()))],
                       args.config)
    with bad_input(PathError):
        check_out_dir(args.out)
    # Imported only now: a refusal above loads no simulator, numba or matplotlib.
    from episodic_air.drives import run as drive
    from episodic_air.memory.origin import recorded_by

    seed = seed_of(args)
    print(f"seed {seed} (give --seed {seed} to drive this run again)", flush=True)
    with recorded_by(command_line("run", seed, args, ROUTE_OPTIONS), numbered=False):
        summary, files, rec, kept = drive(plan, memory_path, memory, args.out, seed, remember=args.remember,
                                          gif=args.gif)
    print(json.dumps(summary, indent=2))
    kept_text = (f"remembered as episode {summary['episode_id']}" if kept
                 else f"not remembered (--remember {args.remember})")
    print(f"the drive is {kept_text}; wrote " + ", ".join(str(f) for f in files))
    return 0 if rec.success else 1
