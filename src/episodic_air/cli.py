"""The ``episodic-air`` command line: demo, train, run, errands, inspect, map, evaluate, reproduce, import, replay.

Each command is a thin module of :mod:`episodic_air.commands` over a library function. Every
command has ``--help``. A refusal (a bad option, file, field or row) is one line ``episodic-air:
error: ...`` on stderr with exit status 2, before any file or folder is created or changed; a
command that ran exits 0, or 1 when a drive did not reach its goal.

Start-up: building the parser loads the standard library only (argparse), so that ``--help`` and
argument errors answer at once; the library behind a command is imported when it runs.
"""

from __future__ import annotations

import argparse
import sys

from episodic_air.commands import demo, errands, evaluate, inspect, map_view, run, train
from episodic_air.commands.common import EXIT_CODES, FRAME

__all__ = ["build_parser", "main"]

_COMMANDS = (demo, train, run, errands, inspect, map_view, evaluate)
_ELSEWHERE = {  # commands whose options live in their library module, registered only when chosen
    "reproduce": "reproduce the paper's figures (2, 3, 7-10): PNG + JSON + REPORT.md",
    "import": "turn a recorded robot log (ROS 2 bag or CSV) into episodes of a memory",
    "replay": "feed a held-out robot log through AIR and score every tick against the log",
}


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``PROG: error: MESSAGE`` (no usage block), exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message.splitlines()[0] if message else message}\n")


def _add_elsewhere(sub: argparse._SubParsersAction[argparse.ArgumentParser], name: str) -> None:
    """Register ``reproduce``, ``import`` or ``replay`` with its full options (the library module loads)."""
    # Imported here, not at the top: each loads numba and friends, wanted only when its command runs.
    if name == "reproduce":
        from episodic_air.experiments.reproduce import add_parser as add_reproduce

        add_reproduce(sub)
    elif name == "import":
        from episodic_air.logs.importer import add_parser as add_import

        add_import(sub)
    else:
        from episodic_air.logs.replay import add_parser as add_replay

        add_replay(sub)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of every command; ``reproduce``, ``import`` and ``replay`` carry their options only when
    ``command`` names them (else a placeholder that lists them in ``--help``)."""
    parser = _Parser(prog="episodic-air", description="AIR: episodic-memory-based anticipatory robot control "
                     "(Endo & Arkin, ICRA 2008) on a simulated Pioneer 2-DX. " + FRAME, epilog=EXIT_CODES)
    sub: argparse._SubParsersAction[argparse.ArgumentParser] = parser.add_subparsers(
        dest="command", metavar="COMMAND", parser_class=_Parser)
    for module in _COMMANDS:
        module.add_parser(sub)
    for name, text in _ELSEWHERE.items():
        if name == command:
            _add_elsewhere(sub, name)
        else:
            sub.add_parser(name, help=text, add_help=False)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), run the command; the exit status (see the module doc)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    chosen = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser(chosen)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0) or an argparse error (2, its one line already printed)
        return 0 if exc.code is None else int(exc.code)
    if args.command is None:
        parser.print_help()
        return 0
    func = getattr(args, "run", None) or getattr(args, "func", None)
    if func is None:  # a placeholder's --help: the command's own parser prints it
        return main([args.command, "--help"])
    try:
        for opt in ("seed", "first_seed"):  # the options of reproduce, import and replay, checked here
            value = getattr(args, opt, None)
            if isinstance(value, int) and value < 0:
                raise ValueError(f"--{opt.replace('_', '-')}: expected an integer >= 0, got {value}")
        return int(func(args))
    except (ValueError, OSError) as exc:
        print(f"episodic-air: error: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}",
              file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
