"""A log with foreign labels and 24 sonars: imported, replayed and scored; nobody's defaults assumed."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from episodic_air.cli import main
from episodic_air.logs.csv_log import read_csv, write_csv
from episodic_air.logs.fixtures import fixture_path
from episodic_air.logs.importer import opaque_label
from episodic_air.logs.replay import AIR, sensors_for
from episodic_air.logs.topics import load_spec
from episodic_air.logs.wall_following import LABELS, N_SONARS, rule, sonar_ranges, write_wall_following
from episodic_air.memory import inspect_memory

TRAIN, HELD, SPEC = "wall_following_laps1-3.csv", "wall_following_lap4.csv", "wall_following.toml"


def test_the_committed_logs_are_what_their_command_writes(tmp_path: Path) -> None:
    written = write_wall_following(tmp_path)
    assert [p.name for p in written] == [TRAIN, HELD, SPEC]
    for p in written:
        assert p.read_bytes() == fixture_path(p.name).read_bytes(), p.name
    other = write_wall_following(tmp_path / "other", seed=24)
    assert other[1].read_bytes() != written[1].read_bytes()  # another seed, another lap


def test_the_sonar_and_the_rule_by_hand() -> None:
    # at (2, 1) heading east in the L-shaped room: ahead the wall x = 8 (6 m: beyond the 5 m range), on the
    # left (north) y = 6 (the cut-out corner starts at x = 4), on the right y = 0, behind x = 0; minus the body
    r = sonar_ranges((2.0, 1.0, 0.0))
    np.testing.assert_allclose([r[0], r[18], r[6], r[12]], [5.0, 5.0 - 0.25, 1.0 - 0.25, 2.0 - 0.25])
    assert rule(r) == "Slight-Left-Turn"  # the wall on the left is 4.75 m away
    r = sonar_ranges((6.0, 3.0, 0.0))  # north of x > 4 is the cut-out's wall y = 4
    np.testing.assert_allclose([r[0], r[18]], [2.0 - 0.25, 1.0 - 0.25])
    assert rule(r) == "Move-Forward"
    assert rule(sonar_ranges((7.3, 1.0, 0.0))) == "Sharp-Right-Turn"  # a wall 0.45 m ahead


def test_import_and_replay_with_the_logs_own_labels_and_sensors(tmp_path: Path, capsys: Any) -> None:
    spec = str(fixture_path(SPEC))
    mem = tmp_path / "wall.sqlite"
    assert main(["import", "--memory", str(mem), "--csv", str(fixture_path(TRAIN)), "--topics", spec]) == 0
    info = inspect_memory(mem)
    assert info["m"] == N_SONARS and len(info["episodes"]) == 3
    assert sorted(opaque_label(s) for s in info["behaviors"].values()) == sorted(LABELS)  # only the log's labels
    log = read_csv(fixture_path(HELD), load_spec(spec))
    sensors = sensors_for(log)
    assert sensors.m == 24 and set(sensors.sensor_max) == {5.0} and sensors.bumpers == ()
    out = tmp_path / "out"
    before = mem.read_bytes()
    assert main(["replay", "--memory", str(mem), "--csv", str(fixture_path(HELD)), "--topics", spec, "--out", str(out),
                 "--peers", "bc-gbt,pfoe", "--train", str(fixture_path(TRAIN)), "--no-tune"]) == 0
    assert mem.read_bytes() == before
    report = json.loads((out / "replay.json").read_text())
    assert set(report["names"].values()) == set(LABELS) and report["ticks"] == len(log)
    assert report["peers"]["bc-gbt"]["readings"] == 24 and report["peers"]["pfoe"]["range_readings"] == 24
    ctl = report["controllers"]
    assert ctl["persistence"]["switch"]["accuracy"] == 0.0
    # the labels are a reactive rule of the (noise-free) readings: the memoryless trees nearly get it
    assert ctl["bc-gbt"]["all"]["accuracy"] > ctl["majority"]["all"]["accuracy"] + 0.3
    assert ctl[AIR]["all"]["n"] == len(log)
    capsys.readouterr()


def _refused(argv: list[str], capsys: Any, *needles: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith("episodic-air: error: "), err
    for needle in needles:
        assert needle in err, err


def test_replay_refuses_bad_held_out_logs(tmp_path: Path, capsys: Any) -> None:
    spec = str(fixture_path(SPEC))
    mem = tmp_path / "wall.sqlite"
    assert main(["import", "--memory", str(mem), "--csv", str(fixture_path(TRAIN)), "--topics", spec]) == 0
    before = mem.read_bytes()
    rng = np.random.default_rng(0)
    same = write_csv(tmp_path / "same.csv", rng.uniform(0.1, 5, (30, 24)), ["Move-Forward"] * 30)
    _refused(["replay", "--memory", str(mem), "--csv", str(same), "--topics", spec], capsys,
             "same.csv", "30 ticks", "'Move-Forward'", "no behavior change to score")
    narrow = write_csv(tmp_path / "narrow.csv", rng.uniform(0.1, 5, (30, 16)),
                       ["Move-Forward", "Sharp-Right-Turn"] * 15)
    _refused(["replay", "--memory", str(mem), "--csv", str(narrow), "--topics", spec], capsys,
             "narrow.csv", "16 readings", "m = 24")
    nolabel = tmp_path / "nolabel.csv"
    nolabel.write_text("a,b\n1,2\n")
    _refused(["replay", "--memory", str(mem), "--csv", str(nolabel), "--topics", spec], capsys,
             "nolabel.csv", "no behavior column 'behavior'")
    _refused(["replay", "--memory", str(mem), "--csv", str(fixture_path(HELD)), "--topics", spec, "--peers", "bc-rnn",
              "--train", str(fixture_path(TRAIN))], capsys, "unknown peer 'bc-rnn'")
    assert mem.read_bytes() == before


def test_run_refuses_a_memory_of_labels_that_name_no_schema(tmp_path: Path, capsys: Any) -> None:
    rng = np.random.default_rng(1)
    readings = np.hstack([rng.uniform(0.3, 5.0, (40, 16)), np.zeros((40, 16))])  # the Pioneer's 32 readings
    log = write_csv(tmp_path / "odd.csv", readings, ["follow_hallway"] * 20 + ["Slight-Left-Turn"] * 20, reached_at=39)
    mem = tmp_path / "odd.sqlite"
    assert main(["import", "--memory", str(mem), "--csv", str(log)]) == 0
    before = mem.read_bytes()
    _refused(["run", "--memory", str(mem), "--out", str(tmp_path / "run")], capsys,
             "odd.sqlite", "name no motor schema", "'Slight-Left-Turn'")
    assert mem.read_bytes() == before and not (tmp_path / "run").exists()
