"""The experiment scripts refuse a count below its floor in one line, exit status 2, before any work."""

from __future__ import annotations

import importlib

import pytest


@pytest.mark.parametrize(("module", "option", "value", "floor"), [
    ("ablation", "--trials", "0", 1),
    ("ablation", "--workers", "0", 1),
    ("ablation", "--first-seed", "-1", 0),
    ("goal_identity", "--demos", "0", 1),
    ("growing_memory", "--workers", "0", 1),
    ("junction_box", "--trials", "-3", 1),
    ("localisation", "--workers", "x", 1),
    ("manoeuvres", "--trials", "0", 1),
    ("planner_check", "--seeds", "0", 1),
    ("switching", "--first-seed", "-2", 0),
])
def test_a_count_below_its_floor_is_refused(module: str, option: str, value: str, floor: int,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    main = importlib.import_module(f"episodic_air.experiments.{module}").main
    with pytest.raises(SystemExit) as exc:
        main([option, value])
    err = capsys.readouterr().err.strip().splitlines()
    assert exc.value.code == 2
    assert err[-1].endswith(f"{option}: expected an integer >= {floor}, got {value!r}")
