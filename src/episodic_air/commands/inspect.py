"""``episodic-air inspect``: what a memory file holds, episode by episode (read-only)."""

from __future__ import annotations

import argparse
import textwrap

__all__ = ["COLUMNS", "add_parser", "run"]

COLUMNS = (
    ("id", "the episode's id in the file (1, 2, ... in the order the episodes were stored)"),
    ("kind", "where it came from: demonstration (the operator drove it), own-run (AIR drove it) or imported "
             "(a robot log)"),
    ("goal", "the goal it was recorded for (room2: Room 2)"),
    ("events", "how many events e_1..e_n (Eq 1) it holds"),
    ("reached", "whether it ended with its goal reached"),
    ("seed", "the run seed of the command that recorded it; the demonstrations of one 'demo' or 'errands' run "
             "share it, each drawing from its own stream of it (see 'reproduced by')"),
    ("reward", "the sum of its events' rewards (Eq 22-23)"),
    ("last tick", "the tick of its last event from the episode's start (10 ticks a second); - if stored "
                  "without times"),
    ("reproduced by", "the command line that recorded it and the episode's number among the episodes of its "
                      "kind that the command stored: 'demo --seed 0 --demos 5, demonstration 4' is the fourth "
                      "demonstration of that demo (from the stream Seeds(0).demonstration(3)), which running "
                      "the command again records again (an own run: on the memory as it was before it); - if "
                      "unknown (stored by an older episodic-air, or by a library call outside a command)"),
)
"""The columns of the table, each with what it shows (``inspect --help`` lists them)."""


def _columns_help() -> str:
    lines = ["columns:"]
    for name, text in COLUMNS:
        lines += textwrap.wrap(text, width=78, initial_indent=f"  {name:14s} ", subsequent_indent=" " * 17)
    return "\n".join(lines)


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``inspect``."""
    description = ("List a memory file's episodes, one a line, with what recorded each and how to record it "
                   "again. The file is opened read-only and left as it was (no -wal or -shm files).")
    epilog = ("Exit status: 0 listed, 1 an internal error (a bug: one line on stderr; --traceback shows where), "
              "2 refused (not a memory file: one line on stderr, the file left as it was).")
    p = sub.add_parser("inspect", help="list the episodes of a memory file: kind, goal, events, reached, seed, "
                                       "the command that reproduces each",
                       description=textwrap.fill(description, 79) + "\n\n" + _columns_help(),
                       epilog=textwrap.fill(epilog, 79), formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", metavar="FILE", help="the SQLite memory file")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table (the same fields; "
                                                       "'origin' is 'reproduced by')")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """:func:`episodic_air.memory.inspect_memory`, printed."""
    # Imported here, not at the top: --help and argument errors load no numpy.
    import json
    from pathlib import Path

    from episodic_air.memory import MemoryFileError, inspect_memory

    if not Path(args.file).exists():
        raise MemoryFileError(f"{args.file}: no such memory file")
    info = inspect_memory(args.file)
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print(f"{info['path']}: m={info['m']}, {len(info['episodes'])} episodes, {len(info['behaviors'])} behaviors")
    print(f"  {'id':>4s}  {'kind':13s} {'goal':8s} {'events':>6s}  {'reached':7s}  {'seed':>7s}  {'reward':>7s}  "
          f"{'last tick':9s}  reproduced by")
    for e in info["episodes"]:
        seed = "-" if e.get("seed") is None else str(e["seed"])
        last = "-" if e["last_tick"] is None else str(e["last_tick"])
        print(f"  {e['id']:4d}  {e.get('kind') or '-':13s} {e['goal_name'] or '-':8s} {e['events']:6d}  "
              f"{'yes' if e['reached'] else 'no':7s}  {seed:>7s}  {e['total_reward']:7.3f}  {last:9s}  "
              f"{e.get('origin') or '-'}")
    return 0
