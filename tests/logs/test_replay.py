"""Offline replay: AIR's choices on a held-out log, scored against the log."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from episodic_air.behavior.status import Status
from episodic_air.cli import main
from episodic_air.logs.csv_log import read_csv, write_csv
from episodic_air.logs.fixtures import SPEC, fixture_path
from episodic_air.logs.importer import memory_in_ram
from episodic_air.logs.replay import AIR, replay_log
from episodic_air.logs.topics import load_spec
from episodic_air.memory import EpisodicMemory
from tests.logs.conftest import episode_of


def _memory_with(runs: Any, *records: Any) -> EpisodicMemory:
    mem = EpisodicMemory(32)
    for i in range(len(runs.memory.behaviors_table())):
        mem.behavior_id(runs.memory.behavior_spec(i))
    for r in records:
        mem.append_episode(episode_of(runs, r))
    return mem


def test_replaying_airs_own_drive_reproduces_its_choices(runs: Any, tmp_path: Path) -> None:
    """AIR drove with the demonstration alone in memory: replayed over the same memory, it chooses the same."""
    rec = runs.drive
    names = {i: b.name for i, b in runs.agent.by_id.items()}
    path = write_csv(tmp_path / "drive.csv", np.array(rec.readings), [*(names[b] for b in rec.behaviors),
                     names[rec.behaviors[-1]]], reached_at=len(rec.readings) - 1, digits=0)
    spec = tmp_path / "air.toml"
    spec.write_text('convention = "air"\ngoal = "room2"\nsampling_sensors = [0, 7, 8, 15]\n'
                    "sensor_max = [" + ", ".join(["5.0"] * 16 + ["1.0"] * 16) + "]\n")
    mem = _memory_with(runs, runs.demo)
    report = replay_log(read_csv(path, load_spec(spec)), mem)
    selected = [(step, d) for step, d in rec.log.decisions if d.selection is not None]
    assert [r["tick"] for r in report["trace"]] == [step for step, _ in selected]
    for row, (_, d) in zip(report["trace"], selected, strict=True):
        assert row["chosen"][AIR].split("/")[0] == names[d.behavior]
        assert [(m["episode"], m["event"]) for m in row["matches"]] == [(m.episode_id, m.event) for m in d.matches]
    # told no label, AIR's b_tau is its own previous choice, as when it drove: every tick is its drive's
    assert report["chosen"][AIR][:-1] == [int(b) for b in rec.behaviors]
    assert report["controllers"][AIR]["all"]["accuracy"] == 1.0 and report["controllers"][AIR]["macro_f1"] == 1.0
    assert len(mem) == 1  # nothing remembered


class _Constant:
    """A peer that always says the same behavior (an extra column)."""

    def __init__(self, b: int) -> None:
        self.b, self.begun, self.acts = b, 0, 0

    def begin(self, goal: str) -> None:
        self.begun += 1

    def act(self, observation: Any, status: Status = Status.RUNNING) -> int:
        self.acts += 1
        return self.b

    def end(self, reached: bool, observation: Any = None) -> None:
        pass


def test_the_shipped_logs_replay_with_a_peer_column(tmp_path: Path) -> None:
    spec = fixture_path(SPEC)
    mem = tmp_path / "m.sqlite"
    for seed in (1, 2):
        assert main(["import", "--memory", str(mem), "--csv", str(fixture_path(f"tiny_demo_seed{seed}.csv")),
                     "--topics", str(spec)]) == 0
    before = mem.read_bytes()
    log = read_csv(fixture_path("tiny_demo_seed3.csv"), load_spec(spec))
    from episodic_air.behavior.subsystem import default_library

    ram = memory_in_ram(mem)
    hallway = [ram.behavior_spec(i) for i in range(len(ram.behaviors_table()))].index(
        default_library()["follow_hallway"].spec)
    peer = _Constant(hallway)
    report = replay_log(log, memory_in_ram(mem), peers={"constant": peer})
    assert peer.begun == 1 and peer.acts == len(log)
    recorded = report["recorded"]
    assert len(recorded) == len(log) == report["ticks"]
    for name in (AIR, "constant", "persistence", "majority"):
        col = report["controllers"][name]
        naive = sum(r == c for r, c in zip(recorded, report["chosen"][name], strict=True))
        assert col["all"]["correct"] == naive and col["all"]["accuracy"] == naive / len(log)
        assert sum(sum(v.values()) for v in col["confusion"].values()) == len(log)
    assert report["chosen"]["constant"] == [hallway] * len(log)
    assert report["controllers"]["constant"]["all"]["correct"] == recorded.count(hallway)
    assert report["controllers"][AIR]["all"]["accuracy"] > report["controllers"]["constant"]["all"]["accuracy"]
    assert report["controllers"]["persistence"]["switch"]["correct"] == 0 < report["switch_ticks"]
    # the CLI writes the same report and a picture, and leaves the memory as it was
    out = tmp_path / "out"
    assert main(["replay", "--memory", str(mem), "--csv", str(fixture_path("tiny_demo_seed3.csv")),
                 "--topics", str(spec), "--out", str(out)]) == 0
    written = json.loads((out / "replay.json").read_text())
    assert written["controllers"][AIR] == report["controllers"][AIR] and (out / "replay.png").stat().st_size > 0
    assert mem.read_bytes() == before
    # another held-out log, another trace
    other = replay_log(read_csv(fixture_path("tiny_demo_seed2.csv"), load_spec(spec)), memory_in_ram(mem))
    assert [r["matches"] for r in other["trace"]] != [r["matches"] for r in report["trace"]]


def test_replay_refuses_a_log_of_another_size(tmp_path: Path, capsys: Any) -> None:
    mem = tmp_path / "m.sqlite"
    assert main(["import", "--memory", str(mem), "--csv", str(fixture_path("tiny_demo_seed1.csv")),
                 "--topics", str(fixture_path(SPEC))]) == 0
    (tmp_path / "two.csv").write_text("a,b,behavior\n1,2,exit_room\n1,2,exit_room\n")
    assert main(["replay", "--memory", str(mem), "--csv", str(tmp_path / "two.csv")]) == 2
    assert "2 readings" in capsys.readouterr().err


def test_the_shipped_logs_are_what_their_command_writes(tmp_path: Path) -> None:
    from episodic_air.logs.fixtures import SEEDS, write_fixtures

    written = write_fixtures(tmp_path)
    assert [p.name for p in written] == [f"tiny_demo_seed{s}.csv" for s in SEEDS] + [SPEC]
    for p in written:
        assert p.read_bytes() == fixture_path(p.name).read_bytes(), p.name


def test_replay_scores_the_peers_trained_on_logs(tmp_path: Path, capsys: Any) -> None:
    """`replay --peers ... --train LOG...`: the peers learn the training logs tick by tick. The kNN replaying
    one of its own training logs finds each reading itself (distance 0), so it agrees at every tick."""
    spec = fixture_path(SPEC)
    mem = tmp_path / "m.sqlite"
    train = [str(fixture_path(f"tiny_demo_seed{s}.csv")) for s in (1, 2)]
    for t in train:
        assert main(["import", "--memory", str(mem), "--csv", t, "--topics", str(spec)]) == 0
    for held_out, own in ((train[0], True), (str(fixture_path("tiny_demo_seed3.csv")), False)):
        out = tmp_path / ("own" if own else "held_out")
        assert main(["replay", "--memory", str(mem), "--csv", held_out, "--topics", str(spec), "--out", str(out),
                     "--peers", "bc-knn-memoryless,pfoe", "--train", *train, "--no-tune"]) == 0
        report = json.loads((out / "replay.json").read_text())
        assert set(report["controllers"]) == {AIR, "bc-knn-memoryless", "pfoe", "persistence", "majority"}
        for name, col in report["controllers"].items():
            naive = sum(r == c for r, c in zip(report["recorded"], report["chosen"][name], strict=True))
            assert col["all"]["correct"] == naive
        assert report["peers"]["pfoe"]["redraw_prob"] == 0.1
        if own:
            assert report["controllers"]["bc-knn-memoryless"]["all"]["accuracy"] == 1.0
    capsys.readouterr()
    code = main(["replay", "--memory", str(mem), "--csv", train[0], "--topics", str(spec), "--peers", "pfoe"])
    assert code == 2 and "--train" in capsys.readouterr().err
