import json
from pathlib import Path

import pytest

from episodic_air.evaluation.conditions import make_trial
from episodic_air.evaluation.controllers import CONTROLLERS, register_controller
from episodic_air.evaluation.evaluate import evaluate
from episodic_air.evaluation.spec import SPEED_CONDITIONS, EvaluationSpec
from episodic_air.world.maps import load_map

FIELDS = {"success_rate", "path_ratio_mean", "path_ratio_ci95", "time_s_mean", "matching_us_median"}


def test_trials_share_the_world_across_controllers() -> None:
    office = load_map("office")
    a, b = make_trial(office, 8, 2, 3, "perturbed"), make_trial(office, 8, 2, 3, "perturbed")
    assert a == b  # a pure function of the seed
    nominal = make_trial(office, 8, 2, 3, "nominal")
    assert nominal.pose == a.pose and nominal.obstacles == () and nominal.speed_scale == 1.0
    assert 0.7 <= a.speed_scale <= 1.3
    (box,) = a.obstacles
    assert office.in_hallway(*box.center) and abs(box.center[1]) == pytest.approx(0.6)  # off-centre
    assert office.room_at(*box.center) is None
    with pytest.raises(ValueError, match="condition"):
        make_trial(office, 8, 2, 0, "stormy")


def test_registry_rejects_duplicates() -> None:
    with pytest.raises(ValueError, match="already registered"):
        register_controller("air")(lambda ctx: None)  # type: ignore[arg-type,return-value]


def test_evaluate_two_trials_every_field(tmp_path: Path) -> None:
    spec = EvaluationSpec(tuple(CONTROLLERS.names()), ("nominal", "perturbed"), trials=2, demos=1,
                          route="tiny_room1_to_room2", time_limit_s=120.0)
    res = evaluate(spec, tmp_path, workers=1, progress=False)
    data = json.loads((tmp_path / "evaluation.json").read_text())
    assert data == json.loads(json.dumps(res))
    assert set(data["conditions"]) == {"nominal", "perturbed"}
    # The effective configuration of every AIR controller is recorded, not just a file name.
    assert data["settings"]["controllers"]["air-paper"]["matching"]["epsilon_m"] == 1e-3
    assert data["settings"]["controllers"]["air"]["recollection"]["key"] == "name"
    assert data["settings"]["controllers"]["replay"] is None
    for cname, cond in data["conditions"].items():
        assert set(cond["controllers"]) == set(CONTROLLERS.names())
        for name, row in cond["controllers"].items():
            assert FIELDS <= set(row)
            assert row["trials"] == 2
            # The summary row is the mean of its own trial rows, recomputed here.
            mine = [t for t in data["trials"] if t["condition"] == cname and t["controller"] == name]
            assert len(mine) == 2
            assert row["success_rate"] == pytest.approx(sum(t["success"] for t in mine) / 2)
            won = [t["time_s"] for t in mine if t["success"]]
            if won:
                assert row["time_s_mean"] == pytest.approx(sum(won) / len(won))
            else:
                assert row["time_s_mean"] is None and row["path_ratio_mean"] is None
            if name.startswith("air"):
                assert row["matching_us_median"] is not None and row["matching_us_median"] > 0
            else:
                assert row["matching_us_median"] is None
    assert len(data["trials"]) == 2 * 2 * len(CONTROLLERS)
    # The schemata alone reach the goal on this short route.
    assert data["conditions"]["nominal"]["controllers"]["switching"]["success_rate"] == 1.0
    assert (tmp_path / "evaluation.png").stat().st_size > 1000


def test_fault_conditions_corrupt_only_the_readings() -> None:
    office = load_map("office")
    t = make_trial(office, 8, 2, 4, "fault-stuck_bumper")
    assert t.fault == "stuck_bumper" and t.obstacles == () and t.speed_scale == 1.0
    assert t.pose == make_trial(office, 8, 2, 4, "nominal").pose
    sim = t.simulation(office)
    obs = sim.reset(t.pose)
    assert obs[16:].sum() == 1.0  # one bumper sector pressed, in open space
    assert not sim.truth.bumped


def test_speed_conditions_change_only_the_drive() -> None:
    office = load_map("office")
    nominal = make_trial(office, 8, 2, 5, "nominal")
    for cond in SPEED_CONDITIONS:
        t = make_trial(office, 8, 2, 5, cond)
        assert t.pose == nominal.pose and t.obstacles == () and t.fault is None
        assert t.speed_scale == pytest.approx(float(cond.split("-")[1]))
    assert make_trial(office, 8, 2, 5, "speed-1.0").speed_scale == 1.0
    with pytest.raises(ValueError, match="speed-0.5"):
        make_trial(office, 8, 2, 5, "speed-0.5")


def test_speed_one_is_the_nominal_trial_and_slow_takes_longer(tmp_path: Path) -> None:
    """speed-1.0 must reproduce the nominal run exactly (same pose, noise and drive); at x0.7 the
    schemata cover the same route more slowly."""
    spec = EvaluationSpec(("switching",), ("nominal", "speed-1.0", "speed-0.7"), trials=1, demos=1,
                          route="tiny_room1_to_room2", time_limit_s=120.0)
    res = evaluate(spec, tmp_path, workers=1, progress=False)
    timing = ("matching_us_median", "act_us_median")
    rows = {r["condition"]: {k: v for k, v in r.items() if k not in timing} for r in res["trials"]}
    assert rows["speed-1.0"] == {**rows["nominal"], "condition": "speed-1.0"}
    assert rows["nominal"]["success"] and rows["speed-0.7"]["success"]
    assert rows["speed-0.7"]["time_s"] > rows["nominal"]["time_s"] * 1.2


def test_evaluate_record_writes_a_bag_per_leg(tmp_path: Path) -> None:
    from rosbags.rosbag2 import Reader

    spec = EvaluationSpec(("air", "switching"), ("nominal",), trials=1, demos=1, route="tiny_room1_to_room2",
                          time_limit_s=60.0, record=str(tmp_path / "bags"))
    res = evaluate(spec, tmp_path / "eval", workers=1, progress=False)
    for row in res["trials"]:
        bag = tmp_path / "bags" / row["controller"] / "nominal" / f"seed{row['seed']}"
        with Reader(bag) as reader:
            counts = {c.topic: c.msgcount for c in reader.connections}
        ticks = round(row["time_s"] / 0.1)
        assert counts["/cmd_vel"] == ticks  # one command per driven tick
        assert counts["/sonar/00"] == ticks + (1 if row["success"] else 0)  # and the arrival's readings
        assert ("/air/belief" in counts) == (row["controller"] == "air")
