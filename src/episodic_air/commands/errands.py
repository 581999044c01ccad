"""``episodic-air errands``: a plan of errands between rooms in one memory; untaught legs are taught first."""

from __future__ import annotations

import argparse

from episodic_air.commands.common import (
    EXIT_CODES,
    SHIPPED_MAPS,
    add_config,
    add_seed,
    check_drive_config,
    command_line,
    positive_int,
)

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``errands``."""
    p = sub.add_parser("errands", help="run a plan of errands between rooms; untaught legs are demonstrated first",
                       description="Each consecutive pair of rooms of --plan is a leg and an episode, driven from "
                                   "where the last one ended; a leg the memory was not taught is first "
                                   "demonstrated --demos times. A rerun of the same command resumes at the first "
                                   "unfinished leg (without --seed: with the seed of the run it resumes).",
                       epilog=EXIT_CODES)
    p.add_argument("--memory", required=True, metavar="FILE", help="the SQLite memory file (created if needed)")
    p.add_argument("--map", default="office", metavar="MAP",
                   help=f"a shipped map ({', '.join(SHIPPED_MAPS)}) or a map TOML (default office)")
    p.add_argument("--plan", required=True, metavar="A,B,...", help="rooms to visit in order, e.g. 8,2,9,5,8")
    p.add_argument("--repeat", type=positive_int, default=1, metavar="N", help="run the plan N times (default 1)")
    p.add_argument("--demos", type=positive_int, default=5, metavar="K",
                   help="demonstrations for a leg the memory does not know (default 5)")
    add_seed(p, "the noise, the start and the demonstrations")
    add_config(p)
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output folder: summary.json, errands.png, bags/ (one ROS 2 bag a leg)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Check the map, plan, config, memory and folder (every check first), then
    :func:`episodic_air.errands.run_errands`."""
    # Imported here, not at the top: --help and argument errors load no numpy.
    import json
    from pathlib import Path

    from episodic_air.commands.common import fresh_seed
    from episodic_air.config import load_air_config
    from episodic_air.drive_plan import check_memory_file
    from episodic_air.errand_plan import check_plan, parse_plan, previous_errands, repeat_plan, seed_to_resume
    from episodic_air.errors import PathError, PlanError, bad_input
    from episodic_air.outputs import check_out_dir
    from episodic_air.world.maps import load_map

    office = load_map(args.map)
    with bad_input(PlanError):
        plan = repeat_plan(parse_plan(args.plan), args.repeat)
    legs = check_plan(office, plan)
    config = load_air_config(args.config)
    memory = Path(args.memory)
    with bad_input():  # the memory file and its route ledger
        specs = check_memory_file(memory, create=True)
    check_drive_config(config, specs, args.config)
    with bad_input(PathError):
        out = check_out_dir(args.out)
    command = {"map": office.name, "plan": list(plan), "demos": args.demos, "seed": args.seed,
               "memory": str(memory.resolve()), "config": args.config}
    with bad_input(PathError):  # the summary an earlier run left in --out
        previous = previous_errands(out)
    if args.seed is None:  # a rerun without --seed resumes the run it finds, with that run's seed
        resumed = seed_to_resume(previous, command)
        command["seed"] = fresh_seed() if resumed is None else resumed
    # Imported only now: a refusal above loads no simulator, numba or matplotlib.
    from episodic_air.errands import run_errands
    from episodic_air.memory.origin import recorded_by

    seed = int(command["seed"])
    print(f"seed {seed} (give --seed {seed} to drive these errands again)", flush=True)
    line = command_line("errands", seed, args, (("--map", "map"), ("--plan", "plan"), ("--repeat", "repeat"),
                                                  ("--demos", "demos"), ("--config", "config")))
    with recorded_by(line):
        summary = run_errands(office, plan, legs, memory, out, config, command, demos=args.demos, seed=seed)
    print(json.dumps({k: v for k, v in summary.items() if k != "command"}, indent=2))
    print(f"wrote {out / 'summary.json'}, {out / 'errands.png'}, {memory}")
    return 0 if summary["success_rate"] == 1.0 else 1
