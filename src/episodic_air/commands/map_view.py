"""``episodic-air map MAP``: where the rooms, doors and hallways are, and a drawing with the frame."""

from __future__ import annotations

import argparse

from episodic_air.commands.common import SHIPPED_MAPS

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``map``."""
    p = sub.add_parser("map", help="print a map's rooms, doors and hallways with their coordinates; draw it",
                       description="Print every room (its rectangle, centre and door), every hallway and the "
                                   "map's bounds, in the map's frame: metres, x east (right), y north (up), yaw "
                                   "in degrees counter-clockwise from east. With --out, draw the map with that "
                                   "frame (a 1 m grid).",
                       epilog="Exit status: 0 printed, 2 refused (an unknown map or a bad map file: one line on "
                              "stderr, nothing written).")
    p.add_argument("map", metavar="MAP", help=f"a shipped map ({', '.join(SHIPPED_MAPS)}) or a map TOML file")
    p.add_argument("--out", default=None, metavar="FILE.png", help="also draw the map into this PNG")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """:func:`episodic_air.world.map_info.describe_map`, printed, and :func:`~episodic_air.world.map_info.map_png`."""
    # Imported here, not at the top: --help and argument errors load no numpy or matplotlib.
    import json
    from pathlib import Path

    from episodic_air.world.map_info import describe_map, format_map, map_png
    from episodic_air.world.maps import MAPS, load_map

    if args.map not in MAPS and not Path(args.map).is_file():
        raise ValueError(f"MAP: {args.map!r} is neither a shipped map ({', '.join(MAPS.names())}) nor a map file")
    office = load_map(args.map)
    if args.out is not None:
        out = Path(args.out)
        if out.suffix.lower() != ".png":
            raise ValueError(f"--out: expected a .png file, got {args.out!r}")
        if not out.parent.is_dir():
            raise ValueError(f"--out: no folder {out.parent}")
    info = describe_map(office)
    print(json.dumps(info, indent=2) if args.json else format_map(info))
    if args.out is not None:
        print(f"wrote {map_png(args.out, office)}")
    return 0
