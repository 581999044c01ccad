"""``episodic-air map MAP``: where the rooms, doors and hallways are, and a drawing with the frame.

``episodic-air map generate --seed S [--topology T] --out F.toml`` writes a generated building's map
TOML instead (:func:`episodic_air.buildings.write_building`): ``generate`` is a reserved word
in the MAP position (a map file of that name is given as ``./generate``)."""

from __future__ import annotations

import argparse

from episodic_air.arg_types import nonneg_int
from episodic_air.commands.common import SHIPPED_MAPS

__all__ = ["GENERATE", "TOPOLOGY_NAMES", "add_parser", "run"]

GENERATE = "generate"
TOPOLOGY_NAMES = ("straight", "L", "T", "plus", "U", "H")
"""The generator's topologies (:data:`episodic_air.buildings.TOPOLOGIES`), here so that parsing loads no numpy."""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``map``."""
    p = sub.add_parser("map", help="print a map's rooms, doors and hallways with their coordinates; draw it; "
                                   "or generate a building",
                       description="Print every room (its rectangle, centre and door), every hallway and the "
                                   "map's bounds, in the map's frame: metres, x east (right), y north (up), yaw "
                                   "in degrees counter-clockwise from east. With --out, draw the map with that "
                                   "frame (a 1 m grid). 'map generate --seed S [--topology T] --out F.toml' "
                                   "writes the map TOML of generated building S instead (building seeds below "
                                   "10000 are for tuning, 10000 and up for reported figures).",
                       epilog="Exit status: 0 printed (or written), 2 refused (an unknown map or a bad map file; "
                              "for generate: a bad seed or topology, --out not a .toml file in an existing "
                              "folder: one line on stderr, nothing written).")
    p.add_argument("map", metavar="MAP", help=f"a shipped map ({', '.join(SHIPPED_MAPS)}), a map TOML file, or "
                                              f"'{GENERATE}' to write a generated building")
    p.add_argument("--out", default=None, metavar="FILE",
                   help="also draw the map into this PNG; with generate: the TOML file to write (required)")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.add_argument("--seed", type=nonneg_int, default=None, metavar="S",
                   help="with generate: the building seed (an integer >= 0; required)")
    p.add_argument("--topology", choices=TOPOLOGY_NAMES, default=None,
                   help="with generate: the hallway layout (default: drawn from the seed)")
    p.set_defaults(run=run)


def _generate(args: argparse.Namespace) -> int:
    """Check every argument before anything is imported or written, then write the building."""
    from pathlib import Path

    if args.seed is None:
        raise ValueError("map generate: --seed is required")
    if args.out is None:
        raise ValueError("map generate: --out FILE.toml is required")
    if args.json:
        raise ValueError("map generate: --json applies to viewing a map, not to generate")
    out = Path(args.out)
    if out.suffix.lower() != ".toml":
        raise ValueError(f"--out: expected a .toml file, got {args.out!r}")
    if not out.parent.is_dir():
        raise ValueError(f"--out: no folder {out.parent}")
    if out.is_dir():
        raise ValueError(f"--out: {args.out!r} is a folder")

    from episodic_air.buildings import building_facts, generate_building, write_building

    path = write_building(args.seed, out, args.topology)
    facts = building_facts(generate_building(args.seed, args.topology))
    print(f"wrote {path}: building {args.seed}, {facts['topology']}, {len(facts['hallway_widths_m'])} hallways, "
          f"{facts['rooms']} rooms")
    return 0


def run(args: argparse.Namespace) -> int:
    """:func:`episodic_air.world.map_info.describe_map`, printed, and :func:`~episodic_air.world.map_info.map_png`;
    for ``generate``, :func:`episodic_air.buildings.write_building`."""
    if args.map == GENERATE:
        return _generate(args)
    if args.seed is not None or args.topology is not None:
        raise ValueError(f"--seed and --topology apply to 'map {GENERATE}' only, not to viewing map {args.map!r}")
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
