"""The ``episodic-air`` command line: demo, train, run, errands, inspect, map, evaluate, reproduce, import, replay.

Each command is a thin module of :mod:`episodic_air.commands` over a library function. Every
command has ``--help``. A refusal (a bad option, file, field or row: one of the project's error
types, :class:`~episodic_air.errors.EpisodicAirError`) is one line ``episodic-air: error: ...`` on
stderr with exit status 2, before any file or folder is created or changed; a command that ran
exits 0, or 1 when a drive did not reach its goal. An :class:`OSError` the checks did not turn into
a refusal (a disk that is full, a file another program removed while the command ran) is one line
``episodic-air: system error: ...``, exit status 1. Any other exception is a bug: one line saying so
and how to see it (``--traceback``, before or after the command, lets it raise with its traceback),
exit status 1. The commands ``map`` and ``evaluate`` still refuse bad input with a plain
:class:`ValueError` or :class:`OSError` (:data:`PLAIN_ERROR_COMMANDS`): for them, both are refusals too.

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
from episodic_air.errors import EpisodicAirError, one_line

__all__ = ["PLAIN_ERROR_COMMANDS", "build_parser", "main"]

_COMMANDS = (demo, train, run, errands, inspect, map_view, evaluate, reproduce, import_log, replay)
PLAIN_ERROR_COMMANDS = ("map", "evaluate")
"""The commands whose checks raise a plain ``ValueError`` (or let an ``OSError`` through) for bad input: either,
from them, is a refusal."""
_TRACEBACK_HELP = "on an internal error (a bug), raise it with its traceback instead of the one line"


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``PROG: error: MESSAGE`` (no usage block), exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message.splitlines()[0] if message else message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command (:mod:`episodic_air.commands`: argparse only)."""
    parser = _Parser(prog="episodic-air", description="AIR: episodic-memory-based anticipatory robot control "
                     "(Endo & Arkin, ICRA 2008) on a simulated Pioneer 2-DX. " + FRAME, epilog=EXIT_CODES)
    parser.add_argument("--traceback", action="store_true", help=_TRACEBACK_HELP)
    sub: argparse._SubParsersAction[argparse.ArgumentParser] = parser.add_subparsers(
        dest="command", metavar="COMMAND", parser_class=_Parser)
    for module in _COMMANDS:
        module.add_parser(sub)
    for command in sub.choices.values():  # also after the command; SUPPRESS keeps a --traceback given before it
        command.add_argument("--traceback", action="store_true", default=argparse.SUPPRESS, help=_TRACEBACK_HELP)
    return parser


def _refused(exc: Exception) -> int:
    """A refusal: ``episodic-air: error: MESSAGE`` (one line), exit status 2."""
    print(f"episodic-air: error: {one_line(str(exc)) or type(exc).__name__}", file=sys.stderr)
    return 2


def _bug(exc: Exception) -> int:
    """An internal error: one line that says it is a bug (or, for an OSError, that the system refused) and how to
    see where, exit status 1."""
    what = f"{type(exc).__name__}: {one_line(str(exc))}" if str(exc) else type(exc).__name__
    if isinstance(exc, OSError):
        print(f"episodic-air: system error: {what}; run again with --traceback to see where", file=sys.stderr)
    else:
        print(f"episodic-air: internal error (a bug, not your input): {what}; run again with --traceback to see "
              "where, and please report it", file=sys.stderr)
    return 1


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
    except EpisodicAirError as exc:
        return _refused(exc)
    except Exception as exc:
        if isinstance(exc, ValueError | OSError) and args.command in PLAIN_ERROR_COMMANDS:
            return _refused(exc)
        if args.traceback:
            raise
        return _bug(exc)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
