"""``episodic-air train``: one demonstration into a memory file (created if needed)."""

from __future__ import annotations

import argparse

from episodic_air.commands.common import (
    EXIT_CODES,
    ROUTE_OPTIONS,
    add_route_options,
    add_seed,
    check_drive_config,
    command_line,
    seed_of,
)

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``train``."""
    p = sub.add_parser("train", help="record one demonstration into a memory file (created if needed)",
                       description="The ground-truth operator drives the route once in the noisy office; the "
                                   "run becomes an episode of the memory file (kind 'demonstration', with its "
                                   "seed), and the route ledger FILE.routes.json learns the route.",
                       epilog=EXIT_CODES)
    p.add_argument("--memory", required=True, metavar="FILE", help="the SQLite memory file (created if needed)")
    add_seed(p, "the sonar noise and the start pose")
    add_route_options(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Plan and check the memory file (every check first), then :func:`episodic_air.drives.train`."""
    # Imported here, not at the top: --help and argument errors load no numpy.
    from pathlib import Path

    from episodic_air.config import load_air_config
    from episodic_air.drive_plan import check_memory_file, plan_drive
    from episodic_air.errors import OptionError, bad_input

    with bad_input(OptionError):
        plan = plan_drive(load_air_config(args.config), route=args.route, map_name=args.map,
                          from_room=args.from_room, to_room=args.to_room)
    memory = Path(args.memory)
    with bad_input():  # the memory file and its route ledger
        specs = check_memory_file(memory, create=True)
    check_drive_config(plan.config, specs, args.config)
    # Imported only now: a refusal above loads no simulator, numba or matplotlib.
    from episodic_air.drives import train
    from episodic_air.memory.origin import recorded_by

    seed = seed_of(args)
    print(f"seed {seed} (give --seed {seed} to record this demonstration again)", flush=True)
    with recorded_by(command_line("train", seed, args, ROUTE_OPTIONS), numbered=False):
        rec, episodes = train(plan, memory, seed)
    verdict = "reached" if rec.success else "not reached"
    print(f"recorded episode {rec.log.episode_id} (demonstration, seed {seed}): {rec.log.events} events, "
          f"goal {verdict} in {rec.time_s:.1f} s; {episodes} episodes in {memory}")
    return 0 if rec.success else 1
