import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from episodic_air.cli import main
from episodic_air.memory import inspect_memory

TINY = ["--route", "tiny_room1_to_room2"]


def sha(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


def test_demo_office_writes_summary_and_grows_memory(tmp_path: Path) -> None:
    main(["demo", "--out", str(tmp_path), "--demos", "2", "--seed", "3", "--no-gif"])
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("success", "path_length_m", "shortest_path_m", "time_s", "events_per_demonstration",
                "episodes_in_memory"):
        assert key in summary
    assert summary["episodes_in_memory"] == 3  # two demonstrations + AIR's own run
    info = inspect_memory(tmp_path / "memory.sqlite")
    assert [e["events"] for e in info["episodes"][:2]] == summary["events_per_demonstration"]
    assert all(e["reached"] for e in info["episodes"][:2])  # the demonstrator reaches Room 2
    assert all(20 <= n <= 200 for n in summary["events_per_demonstration"])  # the paper's episode sizes
    assert summary["shortest_path_m"] > 20.0  # the route is at least 20 m through the hallway
    assert (tmp_path / "trajectory.png").stat().st_size > 1000


def test_air_reaches_goal_on_short_route_after_one_demonstration(tmp_path: Path) -> None:
    code = main(["demo", "--out", str(tmp_path), "--demos", "1", "--seed", "3", *TINY])
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert code == 0 and summary["success"]
    assert summary["path_ratio"] < 1.5
    assert (tmp_path / "run.gif").stat().st_size > 1000


def test_train_inspect_run_grow_memory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mem = tmp_path / "m.sqlite"
    assert main(["train", "--memory", str(mem), "--seed", "1", *TINY]) == 0
    assert main(["train", "--memory", str(mem), "--seed", "2", *TINY]) == 0
    capsys.readouterr()
    assert main(["inspect", str(mem), "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert len(listed["episodes"]) == 2
    for e in listed["episodes"]:
        assert {"id", "goal", "events"} <= set(e) and e["events"] > 0 and e["goal_name"] == "room2"
        assert len(e["goal"]) == 32
    main(["run", "--memory", str(mem), "--out", str(tmp_path / "r"), "--seed", "5", *TINY])
    assert len(inspect_memory(mem)["episodes"]) == 3  # the run became an episode
    assert main(["inspect", str(mem)]) == 0
    assert "3 episodes" in capsys.readouterr().out


RANDOM = bytes(np.random.default_rng(0).integers(0, 256, 4096, dtype=np.uint8))


@pytest.mark.parametrize("content", [b"", b"not a database at all" * 50, RANDOM])
def test_run_with_corrupt_memory_fails_cleanly(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes
) -> None:
    mem = tmp_path / "bad.sqlite"
    mem.write_bytes(content)
    before = sha(mem)
    assert main(["run", "--memory", str(mem), "--out", str(tmp_path / "o"), *TINY]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("episodic-air: error:") and "bad.sqlite" in err and len(err.splitlines()) == 1
    assert sha(mem) == before


def test_user_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--memory", str(tmp_path / "missing.sqlite")]) == 2
    assert "no such memory file" in capsys.readouterr().err
    route = tmp_path / "r.toml"
    route.write_text('name = "x"\nstart_room = 1\ngoal_room = 2\nlegs = []\n')
    assert main(["train", "--memory", str(tmp_path / "m.sqlite"), "--route", str(route)]) == 2
    err = capsys.readouterr().err
    assert "r.toml" in err and "legs" in err and len(err.strip().splitlines()) == 1
    cfg = tmp_path / "c.toml"
    cfg.write_text("[matching]\nkappa_m = 7\n")
    assert main(["train", "--memory", str(tmp_path / "m.sqlite"), "--config", str(cfg), *TINY]) == 2
    assert "matching.kappa_m" in capsys.readouterr().err


def test_no_command_prints_help() -> None:
    assert main([]) == 0
