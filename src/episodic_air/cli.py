"""The ``episodic-air`` command line: demo, train, run, errands, inspect, map, evaluate, reproduce, import, replay.

Each command is a thin module of :mod:`episodic_air.commands` over a library function. Every
command has ``--help``. A refusal (a bad option, file, field or row) is one line ``episodic-air:
error: ...`` on stderr with exit status 2, before any file or folder is created or changed; a
command that ran exits 0, or 1 when a drive did not reach its goal.

Start-up: building the parser loads the standard library only (argparse), so that ``--help`` and
argument errors answer at once; the library behind a command is imported when it runs. Its checks
(rooms, maps, routes, configs, memory files, logs, names) use light modules and come first, so that a
refusal loads numpy at most: no simulator (MuJoCo), episodic subsystem (numba), peer (scikit-learn),
picture (matplotlib) or Ray.
"""

from __future__ import annotations

import argparse
import sys

from episodic_air.commands import demo, errands, evaluate, import_log, inspect, map_view, replay, reproduce, run, train
from episodic_air.commands.common import EXIT_CODES, FRAME

__all__ = ["build_parser", "main"]

_COMMANDS = (demo, train, run, errands, inspect, map_view, evaluate, reproduce, import_log, replay)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``PROG: error: MESSAGE`` (no usage block), exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message.splitlines()[0] if message else message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command (:mod:`episodic_air.commands`: argparse only)."""
    parser = _Parser(prog="episodic-air", description="AIR: episodic-memory-based anticipatory robot control "
                     "(Endo & Arkin, ICRA 2008) on a simulated Pioneer 2-DX. " + FRAME, epilog=EXIT_CODES)
    sub: argparse._SubParsersAction[argparse.ArgumentParser] = parser.add_subparsers(
        dest="command", metavar="COMMAND", parser_class=_Parser)
    for module in _COMMANDS:
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), run the command; the exit status (see the module doc)."""
    parser = build_parser()
    try:
        args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    except SystemExit as exc:  # --help (0) or an argparse error (2, its one line already printed)
        return 0 if exc.code is None else int(exc.code)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return int(args.run(args))
    except (ValueError, OSError) as exc:
        print(f"episodic-air: error: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}",
              file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
