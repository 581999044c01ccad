"""``episodic-air import``: a recorded robot log (a ROS 2 bag or a CSV file) into episodes of a memory."""

from __future__ import annotations

import argparse

from episodic_air.commands.common import add_log_arguments

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``import``."""
    p = sub.add_parser("import", help="turn a recorded robot log (ROS 2 bag or CSV) into episodes of a memory")
    p.add_argument("--memory", required=True, help="the SQLite memory file (created if needed)")
    add_log_arguments(p)
    p.add_argument("--end", choices=("reached", "given-up"), default="reached",
                   help="how an episode that ends with the log (no goal marker) is stored (default reached)")
    p.add_argument("--config", default=None, help="'paper', 'default' (the default) or an AIR config TOML")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Read the log and the config (every check first), then :func:`episodic_air.logs.importer.import_log`."""
    # Imported here, not at the top: --help and argument errors load no numpy. The importer checks the log,
    # its labels and the memory before it loads the episodic subsystem (numba).
    import shlex

    from episodic_air.config import load_air_config
    from episodic_air.errors import bad_input
    from episodic_air.logs.importer import import_log, read_log
    from episodic_air.logs.topics import load_spec
    from episodic_air.memory.origin import recorded_by

    with bad_input():
        log = read_log(args.bag, args.csv, args.topics, args.behavior_column)
        labels = load_spec(args.topics).labels
    given = (("--bag", args.bag), ("--csv", args.csv), ("--topics", args.topics),
             ("--behavior-column", args.behavior_column), ("--end", args.end), ("--config", args.config))
    line = " ".join(["import", *(f"{flag} {shlex.quote(str(v))}" for flag, v in given if v is not None)])
    with recorded_by(line):  # what inspect names each imported episode by
        res = import_log(log, args.memory, load_air_config(args.config), labels=labels,
                         end_reached=args.end == "reached")
    s = res.config.sampling
    sensors = ", ".join(str(i) for i in s.sensors) if s.sensors else f"all {log.m}"
    print(f"imported {len(res.episode_ids)} episode(s) from {log.source} into {args.memory}: "
          f"ids {res.episode_ids}, events {res.events}; {log.m} readings, sampling sensors {sensors}, "
          f"full scales {sorted(set(s.sensor_max))}")
    return 0
