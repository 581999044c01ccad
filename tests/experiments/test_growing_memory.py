"""The growing-memory experiment: real drives appended to memory, tallied per configuration."""

import json
from pathlib import Path

import pytest

from episodic_air.experiments import growing_memory as gm


def test_longest_failure_run_by_hand() -> None:
    drives = [{"success": s} for s in (True, False, False, True, False, False, False, True)]
    assert gm._longest_failure_run(drives) == 3
    assert gm._longest_failure_run([{"success": True}]) == 0


def test_two_configurations_on_the_same_seeds(tmp_path: Path) -> None:
    out = tmp_path / "g.json"
    assert gm.main(["--repeats", "1", "--drives", "6", "--workers", "1", "--variant", "air-paper=paper",
                    "--out", str(out)]) == 0
    res = json.loads(out.read_text())
    rows = res["drives"]
    for name in ("air", "air-paper"):
        mine = [r for r in rows if r["variant"] == name]
        assert [r["history"] for r in mine] == list(range(5, 11))  # the memory grows by one per drive
        row = res["variants"][name]
        assert row["all"]["successes"] == sum(r["success"] for r in mine)  # recounted from the rows
        assert row["from_own_runs"]["drives"] == 1  # only the drive made with 10 episodes in memory
        assert row["per_repeat"] == ["".join("1" if r["success"] else "0" for r in mine)]
    # paired design: both configurations drive from the same seeds; the paper's drives differ in outcome
    seeds = {name: [r["seed"] for r in rows if r["variant"] == name] for name in ("air", "air-paper")}
    assert seeds["air"] == seeds["air-paper"]
    assert res["variants"]["air"]["all"]["successes"] > res["variants"]["air-paper"]["all"]["successes"]


@pytest.mark.parametrize("argv, message", [
    (["--variant", "x"], "NAME=CONFIG"),
    (["--variant", "x=/no/such.toml"], "neither a preset nor a file"),
    (["--drives", "3"], "--drives"),
])
def test_bad_arguments_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                              message: str) -> None:
    assert gm.main([*argv, "--out", str(tmp_path / "g.json")]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "g.json").exists()
