"""`episodic-air errands`: plans, bad input, one memory for many goals, and a kill that loses no leg."""

import json
from pathlib import Path

import pytest

from episodic_air import errands
from episodic_air.cli import main
from episodic_air.errand_plan import check_plan, parse_plan, repeat_plan, seed_to_resume
from episodic_air.memory import inspect_memory
from episodic_air.routes import RouteError
from episodic_air.world.maps import load_map


def test_parse_plan() -> None:
    assert parse_plan("8,2,9,5,8") == (8, 2, 9, 5, 8)
    assert parse_plan(" 1 , 2 ") == (1, 2)
    for bad, why in (("8", "at least two rooms"), ("8,x", "room numbers"), ("8,8,2", "goes nowhere"), ("", "room")):
        with pytest.raises(ValueError, match=why):
            parse_plan(bad)


def test_repeat_plan() -> None:
    assert repeat_plan((8, 2, 9, 5, 8), 2) == (8, 2, 9, 5, 8, 2, 9, 5, 8)  # a round trip goes round again
    assert repeat_plan((1, 2), 3) == (1, 2, 1, 2, 1, 2)  # an open plan drives back to its start
    assert repeat_plan((1, 2, 3), 1) == (1, 2, 3)
    with pytest.raises(ValueError, match="--repeat"):
        repeat_plan((1, 2), 0)


def test_check_plan_names_the_leg() -> None:
    office = load_map("office")
    routes = check_plan(office, (8, 2, 9))
    assert [(r.start_room, r.goal_room) for r in routes] == [(8, 2), (2, 9)]
    with pytest.raises(RouteError, match="leg 2 -> 11"):
        check_plan(office, (8, 2, 11))


@pytest.mark.parametrize("argv, message", [
    (["--plan", "1,3"], "leg 1 -> 3"),
    (["--plan", "1,two"], "--plan"),
    (["--plan", "1,2", "--repeat", "0"], "--repeat"),
    (["--plan", "1,2", "--map", "nowhere"], "nowhere"),
])
def test_bad_input_creates_no_memory(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                                     message: str) -> None:
    mem = tmp_path / "m.sqlite"
    code = main(["errands", "--memory", str(mem), "--map", "tiny", "--out", str(tmp_path / "out"), *argv])
    err = capsys.readouterr().err.strip()
    assert code == 2 and message in err and len(err.splitlines()) == 1
    assert not mem.exists() and not (tmp_path / "out").exists()


def _errand(tmp: Path, out: str) -> list[str]:
    return ["errands", "--memory", str(tmp / f"{out}.sqlite"), "--map", "tiny", "--plan", "1,2,1", "--demos", "1",
            "--seed", "4", "--out", str(tmp / out)]


def test_errand_on_tiny_and_a_kill_loses_no_leg(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    main(_errand(tmp_path, "whole"))
    whole = json.loads((tmp_path / "whole" / "summary.json").read_text())
    assert [(leg["from"], leg["to"]) for leg in whole["legs"]] == [(1, 2), (2, 1)]
    for leg in whole["legs"]:
        assert {"success", "path_length_m", "shortest_path_m", "time_s", "events"} <= set(leg)
    # Two routes taught once each (one demonstration), and each leg is an episode of its own goal.
    assert whole["episodes_in_memory"] == 4
    info = inspect_memory(tmp_path / "whole.sqlite")
    assert [e["goal_name"] for e in info["episodes"]] == ["room2", "room2", "room1", "room1"]
    # Leg 2 starts where leg 1 ended.
    assert whole["legs"][1]["start_pose"] == pytest.approx(whole["legs"][0]["end_pose"], abs=1e-5)
    assert (tmp_path / "whole" / "errands.png").stat().st_size > 1000

    # The same errand killed right after its first leg, then run again: it continues, and ends as the whole one.
    real = errands.atomic_write_json
    calls = {"n": 0}

    def killed(path: Path, data: dict) -> None:  # type: ignore[type-arg]
        real(path, data)
        if path.name == "summary.json":
            calls["n"] += 1
            if calls["n"] == 1:
                raise KeyboardInterrupt

    monkeypatch.setattr(errands, "atomic_write_json", killed)
    with pytest.raises(KeyboardInterrupt):
        main(_errand(tmp_path, "killed"))
    half = json.loads((tmp_path / "killed" / "summary.json").read_text())
    assert len(half["legs"]) == 1
    monkeypatch.setattr(errands, "atomic_write_json", real)
    main(_errand(tmp_path, "killed"))
    resumed = json.loads((tmp_path / "killed" / "summary.json").read_text())
    strip = [{k: v for k, v in leg.items() if k != "episode_id"} for leg in resumed["legs"]]
    assert strip == [{k: v for k, v in leg.items() if k != "episode_id"} for leg in whole["legs"]]
    assert resumed["episodes_in_memory"] == 4
    # Nothing is taught twice: the ledger knows the first route.
    ledger = json.loads(Path(str(tmp_path / "killed.sqlite") + ".routes.json").read_text())
    assert {k: len(v) for k, v in ledger["routes"].items()} == {"1->2": 1, "2->1": 1}


def test_a_rerun_without_a_seed_resumes_with_the_seed_of_the_run_it_finds() -> None:
    command = {"map": "tiny", "plan": [1, 2, 1], "demos": 1, "seed": None, "memory": "/m.sqlite", "config": None}
    found = {"legs": [{}], "command": {**command, "seed": 4321}}
    assert seed_to_resume(found, command) == 4321
    assert seed_to_resume({"legs": [], "command": {**command, "seed": 4321, "plan": [1, 2]}}, command) is None
    assert seed_to_resume({"legs": [], "command": {**command, "demos": 2, "seed": 4321}}, command) is None
    assert seed_to_resume({}, command) is None
    assert seed_to_resume({"command": {**command, "seed": "4321"}}, command) is None  # not a seed
