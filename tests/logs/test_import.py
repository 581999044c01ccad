"""Logs in: bags and CSV logs become episodes; bad input is refused with the memory untouched."""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from episodic_air.cli import main
from episodic_air.logs.bag_reader import read_bag
from episodic_air.logs.csv_log import read_csv, write_csv
from episodic_air.logs.importer import episodes_equal, import_log
from episodic_air.memory import Episode, EpisodicMemory, inspect_memory
from tests.logs.conftest import episode_of

TS = get_typestore(Stores.ROS2_HUMBLE)


@pytest.mark.parametrize("which", ["demo", "drive"])
def test_a_bag_imports_back_to_the_episode_the_run_recorded(runs: Any, which: str, tmp_path: Path) -> None:
    rec = getattr(runs, which)
    res = import_log(read_bag(getattr(runs, f"{which}_bag")), tmp_path / "m.sqlite")
    with EpisodicMemory.open(tmp_path / "m.sqlite") as mem:
        got = mem.episode(0)
        assert mem.behaviors_table() == runs.memory.behaviors_table()  # the same behavior ids
    want = episode_of(runs, rec)
    assert res.events == [len(want)]
    assert episodes_equal(want, got, atol=1e-6)  # readings travel as float32 in sensor_msgs/Range
    # each event's time: the tick the live run sampled it at, counted from the start of the run
    assert want.ticks is not None and got.ticks is not None and want.ticks[-1] == len(rec.readings) - 1
    np.testing.assert_array_equal(got.ticks, want.ticks)
    assert not episodes_equal(want, Episode(observations=got.observations, behaviors=got.behaviors,
                                            rewards=got.rewards, goal=got.goal, goal_name=got.goal_name,
                                            reached=got.reached, ticks=got.ticks + 1), atol=1e-6)
    assert not episodes_equal(episode_of(runs, runs.demo if which == "drive" else runs.drive), got, atol=1e-6)


def test_a_csv_log_at_full_precision_imports_to_the_same_episode(runs: Any, tmp_path: Path) -> None:
    rec = runs.demo
    names = {i: b.name for i, b in runs.agent.by_id.items()}
    path = write_csv(tmp_path / "demo.csv", np.array(rec.readings), [names[b] for b in rec.log.executed],
                     reached_at=len(rec.readings) - 1, digits=0)
    toml = tmp_path / "spec.toml"
    toml.write_text("sensor_max = [" + ", ".join(["5.0"] * 16 + ["1.0"] * 16) + "]\n"
                    "sampling_sensors = [0, 7, 8, 15]\ngoal = \"room2\"\n")
    assert main(["import", "--memory", str(tmp_path / "m.sqlite"), "--csv", str(path), "--topics", str(toml)]) == 0
    with EpisodicMemory.open(tmp_path / "m.sqlite") as mem:
        got = mem.episode(0)
    want = episode_of(runs, rec)
    # The CSV names no goal vector: the goal is the arrival reading, the rest is the same.
    np.testing.assert_array_equal(got.goal, rec.readings[-1])
    assert len(got) == len(want) and got.reached
    np.testing.assert_array_equal(got.observations, want.observations)
    np.testing.assert_array_equal(got.behaviors, want.behaviors)
    assert got.ticks is not None and want.ticks is not None
    np.testing.assert_array_equal(got.ticks, want.ticks)


def test_readings_of_any_count_and_range_come_from_the_log(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    x = np.linspace(0, 1, 120)
    readings = np.stack([8.0 * x, 8.0 * (1 - x), 3.0 + rng.normal(0, 0.1, 120), (x > 0.5) * 1.0, 2 + x], axis=1)
    labels = ["follow_hallway"] * 80 + ["turn_left"] * 40
    path = write_csv(tmp_path / "five.csv", readings, labels, columns=["a", "b", "c", "bump", "e"])
    log = read_csv(path)
    assert log.m == 5 and log.sampling_sensors is None
    np.testing.assert_allclose(log.sensor_max, readings.max(axis=0), atol=1e-4)  # each column's largest value
    res = import_log(log, tmp_path / "five.sqlite")
    assert res.config.sampling.sensors == () and res.config.sampling.sensor_max == log.sensor_max
    info = inspect_memory(tmp_path / "five.sqlite")
    assert info["m"] == 5 and info["episodes"][0]["reached"] and info["episodes"][0]["events"] == res.events[0]
    with EpisodicMemory.open(tmp_path / "five.sqlite") as mem:
        ep = mem.episode(0)
    rows = log.readings
    # every event is a row of the log, in order, and the last one is the arrival (the final row)
    at = [int(np.flatnonzero((rows == o).all(axis=1))[0]) for o in ep.observations]
    assert at == sorted(at) and at[-1] == len(rows) - 1
    assert 79 in at  # the operator's switch at row 80 forces an event on the reading before it


def _sha(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


@pytest.fixture()
def existing(runs: Any, tmp_path: Path) -> Path:
    mem = tmp_path / "memory.sqlite"
    assert main(["import", "--memory", str(mem), "--bag", str(runs.demo_bag)]) == 0
    return mem


def _refused(argv: list[str], mem: Path, capsys: Any, *needles: str) -> None:
    before = _sha(mem) if mem.exists() else None
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith("episodic-air: error: ")
    for needle in needles:
        assert needle in err, err
    assert (_sha(mem) if mem.exists() else None) == before


def test_a_bag_without_the_named_topics(runs: Any, existing: Path, tmp_path: Path, capsys: Any) -> None:
    spec = tmp_path / "spec.toml"
    spec.write_text('ranges = ["/sonar/00", "/front_sonar"]\n')
    _refused(["import", "--memory", str(existing), "--bag", str(runs.demo_bag), "--topics", str(spec)],
             existing, capsys, str(runs.demo_bag), "/front_sonar", "not in the bag")
    fresh = tmp_path / "fresh.sqlite"
    _refused(["import", "--memory", str(fresh), "--bag", str(runs.demo_bag), "--topics", str(spec)],
             fresh, capsys, "/front_sonar")
    assert not fresh.exists()  # created only after the whole log parsed


def _scan_bag(path: Path, lengths: list[int]) -> Path:
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as w:
        scan = w.add_connection("/scan", "sensor_msgs/msg/LaserScan", typestore=TS)
        beh = w.add_connection("/air/behavior", "std_msgs/msg/String", typestore=TS)
        for k, n in enumerate(lengths):
            h = TS.types["std_msgs/msg/Header"](stamp=TS.types["builtin_interfaces/msg/Time"](sec=k, nanosec=0),
                                                frame_id="laser")
            msg = TS.types["sensor_msgs/msg/LaserScan"](
                header=h, angle_min=-1.0, angle_max=1.0, angle_increment=0.1, time_increment=0.0, scan_time=0.1,
                range_min=0.1, range_max=8.0, ranges=np.full(n, 2.0, np.float32), intensities=np.zeros(0, np.float32))
            w.write(scan, k * 10**9, TS.serialize_cdr(msg, "sensor_msgs/msg/LaserScan"))
            w.write(beh, k * 10**9, TS.serialize_cdr(TS.types["std_msgs/msg/String"](data="follow_hallway"),
                                                     "std_msgs/msg/String"))
    return path


def test_laser_scans_import_and_mismatched_lengths_are_refused(existing: Path, tmp_path: Path, capsys: Any) -> None:
    spec = tmp_path / "scan.toml"
    spec.write_text('scan = "/scan"\n')
    good = _scan_bag(tmp_path / "good", [32] * 30)
    log = read_bag(good, __import__("episodic_air.logs.topics", fromlist=["load_spec"]).load_spec(spec))
    assert log.m == 32 and log.sensor_max == (8.0,) * 32 and log.sampling_sensors is None
    bad = _scan_bag(tmp_path / "bad", [32] * 10 + [31] + [32] * 5)
    _refused(["import", "--memory", str(existing), "--bag", str(bad), "--topics", str(spec)],
             existing, capsys, str(bad), "/scan", "message 10", "31 ranges")


def test_a_csv_with_a_non_numeric_reading(existing: Path, tmp_path: Path, capsys: Any) -> None:
    rows = ["time,s0,s1,behavior", "0.0,1.0,2.0,exit_room", "0.1,1.1,abc,exit_room"]
    (tmp_path / "bad.csv").write_text("\n".join(rows) + "\n")
    _refused(["import", "--memory", str(existing), "--csv", str(tmp_path / "bad.csv")], existing, capsys,
             "bad.csv", "row 3", "column 's1'", "'abc'")


def test_a_label_naming_no_behavior_is_opaque_and_a_missing_column_is_refused(
        existing: Path, tmp_path: Path, capsys: Any) -> None:
    rows = ["s0,s1,act", "1.0,2.0,exit_room", "1.1,2.2,moonwalk", "1.2,2.4,moonwalk"]
    (tmp_path / "odd.csv").write_text("\n".join(rows) + "\n")
    mem = tmp_path / "two.sqlite"
    assert main(["import", "--memory", str(mem), "--csv", str(tmp_path / "odd.csv"), "--behavior-column", "act"]) == 0
    from episodic_air.logs.importer import opaque_label

    specs = inspect_memory(mem)["behaviors"]
    assert sorted(lb for lb in (opaque_label(s) for s in specs.values()) if lb) == ["moonwalk"]
    # the right column name is required
    _refused(["import", "--memory", str(existing), "--csv", str(tmp_path / "odd.csv")], existing, capsys,
             "odd.csv", "row 1", "no behavior column 'behavior'")


def test_a_label_mapped_onto_no_behavior(
        existing: Path, tmp_path: Path, capsys: Any) -> None:
    rows = ["s0,s1,behavior", "1.0,2.0,exit_room", "1.1,2.2,fwd"]
    (tmp_path / "m.csv").write_text("\n".join(rows) + "\n")
    (tmp_path / "m.toml").write_text('[labels]\nfwd = "flying"\n')
    _refused(["import", "--memory", str(existing), "--csv", str(tmp_path / "m.csv"), "--topics",
              str(tmp_path / "m.toml")], existing, capsys, "row 3", "'fwd' is mapped to 'flying'")


def test_a_log_of_another_size_than_the_memory(existing: Path, tmp_path: Path, capsys: Any) -> None:
    rows = ["s0,s1,behavior", "1.0,2.0,exit_room", "1.1,2.2,exit_room"]
    (tmp_path / "two.csv").write_text("\n".join(rows) + "\n")
    _refused(["import", "--memory", str(existing), "--csv", str(tmp_path / "two.csv")], existing, capsys,
             "m = 32", "has 2")


def test_a_run_given_up_imports_as_given_up(runs: Any, tmp_path: Path) -> None:
    from episodic_air.logs.bag_writer import write_agent_bag
    from episodic_air.routes import load_route
    from episodic_air.world.noisy import noisy_simulation as _sim
    from episodic_air.world.noisy import seeded_start as _pose

    route = load_route("tiny_room1_to_room2")
    rec = runs.agent.drive(_sim(runs.office, 5), _pose(runs.office, route.start_room, 5), time_limit_s=4.0)
    assert not rec.success and len(rec.readings) == len(rec.commands) == 40
    bag = write_agent_bag(tmp_path / "short", runs.agent, rec)
    res = import_log(read_bag(bag), tmp_path / "m.sqlite")
    with EpisodicMemory.open(tmp_path / "m.sqlite") as mem:
        got = mem.episode(0)
    want = episode_of(runs, rec)
    assert not got.reached and res.events == [len(want)] and episodes_equal(want, got, atol=1e-6)


def test_an_unknown_label_in_a_bag_names_the_topic_and_message(runs: Any, tmp_path: Path, capsys: Any) -> None:
    bag = _scan_bag(tmp_path / "scan", [8] * 3)
    (tmp_path / "s.toml").write_text('scan = "/scan"\n[labels]\nfollow_hallway = "flying"\n')
    mem = tmp_path / "m.sqlite"
    argv = ["import", "--memory", str(mem), "--bag", str(bag), "--topics", str(tmp_path / "s.toml")]
    _refused(argv, mem, capsys, "topic /air/behavior, message 0", "'follow_hallway' is mapped to 'flying'")
