"""Replay over folds (every episode held out in turn) and the anticipation rule of the replay."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from episodic_air.cli import main
from episodic_air.episodic.matching import Match
from episodic_air.episodic.selection import Selection
from episodic_air.logs.anticipation import Plan, plan_at_event
from episodic_air.logs.fixtures import fixture_path
from episodic_air.logs.importer import read_log
from episodic_air.logs.replay import AIR, replay_log
from episodic_air.logs.replay_folds import Fold, across_folds, fold_units, folds, memory_of, replay_folds
from episodic_air.logs.robot_log import RobotLog
from episodic_air.logs.topics import LogError, load_spec
from episodic_air.memory import Episode

TINY = [str(fixture_path(f"tiny_demo_seed{s}.csv")) for s in (1, 2, 3)]
TINY_SPEC = str(fixture_path("tiny.toml"))
LAPS, LAP4, WF_SPEC = (str(fixture_path(n)) for n in ("wall_following_laps1-3.csv", "wall_following_lap4.csv",
                                                      "wall_following.toml"))


@pytest.fixture(scope="module")
def tiny_report() -> dict[str, Any]:
    logs = [read_log(None, p, TINY_SPEC) for p in TINY]
    return replay_folds(logs, labels=load_spec(TINY_SPEC).labels)


def test_fold_split_by_hand() -> None:
    assert folds(3) == [Fold(0, 0, (1, 2)), Fold(1, 1, (0, 2)), Fold(2, 2, (0, 1))]


def test_each_tiny_log_is_held_out_once_and_the_others_taught(tiny_report: dict[str, Any]) -> None:
    got = [(f["held_out"], f["taught"]) for f in tiny_report["folds"]]
    assert got == [(TINY[0], [TINY[1], TINY[2]]), (TINY[1], [TINY[0], TINY[2]]), (TINY[2], [TINY[0], TINY[1]])]
    assert [f["ticks"] for f in tiny_report["folds"]] == [len(read_log(None, p, TINY_SPEC)) for p in TINY]


def test_a_log_with_goal_markers_gives_one_unit_per_episode() -> None:
    laps, lap4 = read_log(None, LAPS, WF_SPEC), read_log(None, LAP4, WF_SPEC)
    units = fold_units([laps, lap4])
    marks = sorted(laps.ends)
    assert len(marks) == 3 and len(units) == 4
    bounds = [(0, marks[0]), (marks[0] + 1, marks[1]), (marks[1] + 1, marks[2])]
    for unit, (a, b) in zip(units[:3], bounds, strict=True):
        assert np.array_equal(unit.readings, laps.readings[a: b + 1]) and unit.labels == laps.labels[a: b + 1]
        assert unit.ends == {b - a: True}
    assert units[3] is lap4


def test_the_fold_memory_is_the_imported_one(tmp_path: Path) -> None:
    """Fold 3 of the tiny logs (seed 3 held out) scores AIR as a replay over the file import builds."""
    mem = tmp_path / "m.sqlite"
    for p in TINY[:2]:
        assert main(["import", "--memory", str(mem), "--csv", p, "--topics", TINY_SPEC]) == 0
    from episodic_air.logs.importer import memory_in_ram

    logs = [read_log(None, p, TINY_SPEC) for p in TINY]
    labels = load_spec(TINY_SPEC).labels
    ram = memory_of(logs[:2], labels=labels)
    disk = memory_in_ram(mem)
    assert len(ram) == len(disk) and all(ram.episode(i) == disk.episode(i) for i in range(len(ram)))


def test_the_mean_over_folds_is_the_naive_mean(tiny_report: dict[str, Any]) -> None:
    for name, row in tiny_report["across"].items():
        for metric in ("all", "switch"):
            accs = []
            correct = n = 0
            for f in tiny_report["folds"]:
                c = f["controllers"][name][metric]
                correct, n = correct + c["correct"], n + c["n"]
                if c["n"]:
                    accs.append(c["correct"] / c["n"])
            assert row[metric]["mean"] == pytest.approx(sum(accs) / len(accs), abs=1e-12)
            assert row[metric]["pooled"] == pytest.approx(correct / n, abs=1e-12)


def _fold(acc: dict[str, float], n: int = 100) -> dict[str, Any]:
    return {name: {"kind": "AIR", "all": {"correct": round(a * n), "n": n, "accuracy": round(a * n) / n},
                   "switch": {"correct": 0, "n": 0, "accuracy": None}} for name, a in acc.items()}


def test_the_bootstrap_interval_holds_the_mean_and_moves_with_the_seed() -> None:
    per_fold = [_fold({"x": a}) for a in (0.61, 0.72, 0.80, 0.93, 0.55)]
    one = across_folds(per_fold, np.random.default_rng(0), b=200)["x"]["all"]
    two = across_folds(per_fold, np.random.default_rng(1), b=200)["x"]["all"]
    assert one["mean"] == pytest.approx(np.mean([0.61, 0.72, 0.80, 0.93, 0.55]))
    assert one["bootstrap_ci95"][0] <= one["mean"] <= one["bootstrap_ci95"][1]
    assert min(per_fold_acc := one["per_fold"]) <= one["bootstrap_ci95"][0] < one["bootstrap_ci95"][1] \
        <= max(per_fold_acc)
    assert one["bootstrap_ci95"] != two["bootstrap_ci95"]
    again = across_folds(per_fold, np.random.default_rng(0), b=200)["x"]["all"]
    assert again == one
    no_switch = across_folds(per_fold, np.random.default_rng(0), b=200)["x"]["switch"]
    assert no_switch["mean"] is None and no_switch["bootstrap_ci95"] is None


# --- anticipation -------------------------------------------------------------------------------------------------

def test_the_plan_of_a_hand_built_episode() -> None:
    """Events at ticks 0, 5, 7, 12, 20 storing A A B B A (the behavior that ran up to each): believed at
    event 1 (tick 5), E ran B (event 2's) from tick 5 and A (event 4's) from tick 12, 7 ticks on."""
    e = Episode(observations=np.zeros((5, 2)), behaviors=[0, 0, 1, 1, 0], rewards=[0, 0, 0, 0, 1.0],
                goal=np.zeros(2), ticks=[0, 5, 7, 12, 20], reached=True)
    sel = Selection(1, {1: 1.0}, {1: [9]})
    plan = plan_at_event([Match(9, 1, 1, 0.1, 0.9)], sel, 1, {9: e})
    assert plan == Plan(1, ((7, 0),))
    assert [plan.behavior(d) for d in range(10)] == [1] * 7 + [0] * 3
    # no plan: Eq 20 fell back, the choice is not Eq 20's (a manoeuvre goes on), the episode has no ticks
    assert plan_at_event([Match(9, 1, 1, 0.1, 0.9)], Selection(1, fallback=True), 1, {9: e}) is None
    assert plan_at_event([Match(9, 1, 1, 0.1, 0.9)], sel, 0, {9: e}) is None
    bare = Episode(observations=np.zeros((5, 2)), behaviors=[0, 0, 1, 1, 0], rewards=[0, 0, 0, 0, 1.0],
                   goal=np.zeros(2), reached=True)
    assert plan_at_event([Match(9, 1, 1, 0.1, 0.9)], sel, 1, {9: bare}) is None


def _route(seed: int, t_len: int = 60, switch: tuple[int, int] = (13, 38)) -> RobotLog:
    """A smooth drive of 4 readings, label A, then B from tick 13 (between the clock's events), A from 38."""
    rng = np.random.default_rng(seed)
    t = np.arange(t_len)
    x = np.stack([0.2 + 0.6 * t / t_len, 0.8 - 0.6 * t / t_len, 0.5 + 0.3 * np.sin(t / 6), 0.5 + 0.3 * np.cos(t / 6)],
                 axis=1) + rng.normal(0, 0.005, (t_len, 4))
    labels = ["B" if switch[0] <= k < switch[1] else "A" for k in t]
    return RobotLog(f"route{seed}", x, labels, sensor_max=(1.0,))


def test_anticipation_switches_between_events_and_off_holds() -> None:
    memory = memory_of([_route(1), _route(2)])
    held = _route(3)
    off = replay_log(held, memory)
    on = replay_log(held, memory, anticipate=True)
    events = [r["tick"] for r in off["trace"]]
    assert 13 not in events and events == [r["tick"] for r in on["trace"]]
    # off: the choice at every tick is the one of the last event (held), the fallback before the first
    air = off["chosen"][AIR]
    last = None
    for t, b in enumerate(air):
        if t in events:
            last = b
        assert last is None or b == last
    assert off["settings"]["anticipate"] is False and on["settings"]["anticipate"] is True
    # on: at least one choice differs, and the switch to B lands on the recorded switch tick, not at an event
    diff = [t for t, (a, b) in enumerate(zip(air, on["chosen"][AIR], strict=True)) if a != b]
    assert diff
    b_id = off["recorded"][13]
    first_b = on["chosen"][AIR].index(b_id)
    assert first_b == 13 and air.index(b_id) in events
    assert on["controllers"][AIR]["all"]["correct"] > off["controllers"][AIR]["all"]["correct"]


# --- refusals -------------------------------------------------------------------------------------------------------

@pytest.mark.parametrize(("argv", "needle"), [
    (["--folds", TINY[0]], "expected at least 2 episodes"),
    (["--folds", TINY[0], LAP4], "has 24 readings per tick, the first log"),
    (["--folds", TINY[0], TINY[1], "--memory", "m.sqlite"], "--memory: not taken with --folds"),
    (["--folds", TINY[0], TINY[1], "--train", TINY[2]], "--train: not taken with --folds"),
    (["--folds", TINY[0], TINY[1], "--peers", "hal"], "unknown peer 'hal'"),
    (["--folds", TINY[0], "none.csv"], "no such CSV log"),
])
def test_refusals_are_one_line_exit_2_and_write_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                         argv: list[str], needle: str) -> None:
    out = tmp_path / "out"
    spec = WF_SPEC if LAP4 in argv else TINY_SPEC
    code = main(["replay", *argv, "--topics", spec, "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and needle in err[0], err
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_fold_units_refuse_in_the_library() -> None:
    tiny = read_log(None, TINY[0], TINY_SPEC)
    with pytest.raises(LogError, match="expected at least 2 episodes"):
        fold_units([tiny])
    with pytest.raises(LogError, match="no log given"):
        fold_units([])


def test_replay_folds_writes_its_report(tmp_path: Path) -> None:
    out = tmp_path / "f"
    assert main(["replay", "--folds", *TINY, "--topics", TINY_SPEC, "--anticipate", "--out", str(out)]) == 0
    import json

    report = json.loads((out / "replay_folds.json").read_text())
    assert report["anticipate"] is True and report["command"].startswith("episodic-air replay --folds")
    assert "--anticipate" in report["command"] and (out / "replay_folds.png").stat().st_size > 0
    assert set(report["across"]) == {AIR, "persistence", "majority"} and len(report["folds"]) == 3
