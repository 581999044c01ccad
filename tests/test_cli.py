import json
from pathlib import Path

from episodic_air.cli import main
from episodic_air.memory import inspect_memory


def test_demo_writes_summary_and_grows_memory(tmp_path: Path) -> None:
    main(["demo", "--out", str(tmp_path), "--demos", "2", "--seed", "3"])
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("success", "path_length_m", "shortest_path_m", "time_s", "events_per_demonstration",
                "episodes_in_memory"):
        assert key in summary
    assert summary["episodes_in_memory"] == 3  # two demonstrations + AIR's own run
    info = inspect_memory(tmp_path / "memory.sqlite")
    assert [e["events"] for e in info["episodes"][:2]] == summary["events_per_demonstration"]
    assert all(e["reached"] for e in info["episodes"][:2])  # the demonstrator reaches Room 2
    assert summary["shortest_path_m"] > 20.0  # the route is at least 20 m through the hallway
    assert summary["path_length_m"] >= summary["shortest_path_m"] * 0.99 or not summary["success"]
    assert (tmp_path / "trajectory.png").stat().st_size > 1000


def test_no_command_prints_help() -> None:
    assert main([]) == 0
