"""``episodic-air inspect``: what a memory file holds, episode by episode (read-only)."""

from __future__ import annotations

import argparse

from episodic_air.commands.common import EXIT_CODES

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``inspect``."""
    p = sub.add_parser("inspect", help="list the episodes of a memory file: kind, goal, events, reached, seed",
                       description="List a memory file's episodes: id, kind (demonstration, own run or "
                                   "imported), goal, events, whether it reached its goal, its seed, total "
                                   "reward. The file is opened read-only and left as it was (no -wal or "
                                   "-shm files).", epilog=EXIT_CODES.replace("every drive reached its goal", "listed"))
    p.add_argument("file", metavar="FILE", help="the SQLite memory file")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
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
          "last tick")
    for e in info["episodes"]:
        seed = "-" if e.get("seed") is None else str(e["seed"])
        last = "-" if e["last_tick"] is None else str(e["last_tick"])
        print(f"  {e['id']:4d}  {e.get('kind') or '-':13s} {e['goal_name'] or '-':8s} {e['events']:6d}  "
              f"{'yes' if e['reached'] else 'no':7s}  {seed:>7s}  {e['total_reward']:7.3f}  {last}")
    return 0
