"""The project's error types and the command line's three endings: a refusal (2), a bug (1), a system error (1)."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from episodic_air.behavior.schemata import SchemaError
from episodic_air.cli import PLAIN_ERROR_COMMANDS, main
from episodic_air.commands import inspect, map_view
from episodic_air.config import ConfigError
from episodic_air.episodic.subsystem import ObservationError
from episodic_air.errors import EpisodicAirError, OptionError, PathError, PlanError, bad_input, one_line
from episodic_air.logs.topics import LogError
from episodic_air.memory import MemoryFileError, MemoryFormatError
from episodic_air.routes import RouteError
from episodic_air.task import TaskError
from episodic_air.world.office_map import MapError

SRC = str(Path(__file__).resolve().parents[1] / "src")


@pytest.mark.parametrize("cls", [ConfigError, MapError, RouteError, TaskError, SchemaError, LogError, ObservationError,
                                 MemoryFileError, MemoryFormatError, OptionError, PathError, PlanError])
def test_every_error_type_is_the_projects_and_a_value_error(cls: type[Exception]) -> None:
    assert issubclass(cls, EpisodicAirError) and issubclass(cls, ValueError)


def test_bad_input_turns_plain_value_errors_and_named_os_errors_into_the_projects() -> None:
    with pytest.raises(PlanError, match="^--plan: two lines$") as info, bad_input(PlanError):
        raise ValueError("--plan: two\nlines")
    assert type(info.value.__cause__) is ValueError
    with pytest.raises(PathError, match="^/no/such.csv: No such file or directory$"), bad_input():
        open("/no/such.csv")  # noqa: SIM115 - the OSError a missing file raises
    with pytest.raises(EpisodicAirError) as generic, bad_input():
        raise ValueError("x")
    assert type(generic.value) is EpisodicAirError
    with pytest.raises(ConfigError, match="kept"), bad_input(PlanError):  # the project's own pass unchanged
        raise ConfigError("kept")


@pytest.mark.parametrize("exc", [KeyError("k"), ZeroDivisionError("z"), OSError("no file named"),
                                 UnicodeDecodeError("utf-8", b"\xff", 0, 1, "invalid start byte")])
def test_bad_input_lets_bugs_through(exc: Exception) -> None:
    with pytest.raises(type(exc)) as info, bad_input(OptionError):
        raise exc
    assert not isinstance(info.value, EpisodicAirError)


def test_one_line() -> None:
    assert one_line("a\n  b\x1dc\r\nd") == "a b c d"


def _raising(exc: BaseException) -> object:
    def run(args: argparse.Namespace) -> int:
        raise exc
    return run


@pytest.mark.parametrize("exc", [KeyError("episodes"), ZeroDivisionError("division by zero"), ValueError("oops")])
def test_an_injected_bug_exits_1_with_one_line_naming_it_and_the_traceback_flag(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], exc: Exception
) -> None:
    monkeypatch.setattr(inspect, "run", _raising(exc))
    assert main(["inspect", "m.sqlite"]) == 1
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1 and out == "", err
    assert lines[0].startswith("episodic-air: internal error (a bug, not your input): " + type(exc).__name__)
    assert "--traceback" in lines[0] and str(exc) in lines[0]


@pytest.mark.parametrize("argv", [["--traceback", "inspect", "m.sqlite"], ["inspect", "m.sqlite", "--traceback"]])
def test_traceback_before_or_after_the_command_raises_the_bug(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], argv: list[str]
) -> None:
    monkeypatch.setattr(inspect, "run", _raising(ZeroDivisionError("division by zero")))
    with pytest.raises(ZeroDivisionError, match="division by zero"):
        main(argv)
    assert capsys.readouterr().err == ""


def test_traceback_shows_where_a_bug_happened_in_a_fresh_interpreter(tmp_path: Path) -> None:
    probe = ("import sys\nfrom episodic_air import cli\nfrom episodic_air.commands import inspect\n"
             "def run(args):\n    return {}['no such key']\n"
             "inspect.run = run\nsys.exit(cli.main(sys.argv[1:]))\n")
    (tmp_path / "probe.py").write_text(probe)
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    plain = subprocess.run([sys.executable, "probe.py", "inspect", "m.sqlite"], capture_output=True, text=True,
                           env=env, cwd=tmp_path, timeout=120)
    assert plain.returncode == 1 and len(plain.stderr.strip().splitlines()) == 1, plain.stderr
    assert "KeyError: 'no such key'" in plain.stderr and "Traceback" not in plain.stderr
    shown = subprocess.run([sys.executable, "probe.py", "inspect", "m.sqlite", "--traceback"], capture_output=True,
                           text=True, env=env, cwd=tmp_path, timeout=120)
    assert shown.returncode == 1, shown.stderr
    assert "Traceback (most recent call last)" in shown.stderr and "return {}['no such key']" in shown.stderr


def test_a_refusal_exits_2_even_with_traceback(monkeypatch: pytest.MonkeyPatch,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(inspect, "run", _raising(MemoryFileError("m.sqlite: not a memory\n(second line)")))
    assert main(["--traceback", "inspect", "m.sqlite"]) == 2
    assert capsys.readouterr().err == "episodic-air: error: m.sqlite: not a memory (second line)\n"


def test_an_os_error_after_the_checks_is_a_system_error(monkeypatch: pytest.MonkeyPatch,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(inspect, "run", _raising(OSError(28, "No space left on device", "out/summary.json")))
    assert main(["inspect", "m.sqlite"]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("episodic-air: system error: OSError: [Errno 28] No space left on device") and \
        "--traceback" in err and "a bug" not in err and len(err.splitlines()) == 1, err


def test_plain_value_errors_are_refusals_only_for_the_commands_that_still_raise_them(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    assert PLAIN_ERROR_COMMANDS == ("map", "evaluate")
    monkeypatch.setattr(map_view, "run", _raising(ValueError("'x' is neither a shipped map nor a file")))
    assert main(["map", "x"]) == 2
    assert capsys.readouterr().err == "episodic-air: error: 'x' is neither a shipped map nor a file\n"


def test_a_real_refusal_and_a_real_run_are_unchanged(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["inspect", str(tmp_path / "none.sqlite")]) == 2
    assert capsys.readouterr().err.startswith("episodic-air: error: ")
    assert main(["errands", "--memory", str(tmp_path / "m.sqlite"), "--map", "tiny", "--plan", "1,two", "--out",
                 str(tmp_path / "o")]) == 2  # a PlanError from a plain ValueError of the plan's check
    assert capsys.readouterr().err.startswith("episodic-air: error: --plan: expected room numbers")
    assert main(["map", "tiny", "--json"]) == 0
    assert "rooms" in json.loads(capsys.readouterr().out)
