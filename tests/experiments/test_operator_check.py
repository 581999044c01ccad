"""The operator's check on generated buildings: the first wrong leg, the draws, the rows and the command."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from episodic_air.behavior.status import Status
from episodic_air.evaluation.building_trials import building, building_rng, room_pairs
from episodic_air.experiments import operator_check
from episodic_air.experiments.operator_check import CheckSettings, check_building, first_wrong, main, summarise
from episodic_air.planner import plan_route
from episodic_air.world.maps import load_map

R, D, F = Status.RUNNING, Status.DONE, Status.FAILED
OUT = (32.0, 0.4, -math.pi / 2)  # office: just out of Room 8's door (y = 1), facing south
WEST = (31.0, 0.0, math.pi)  # on the main hallway's centre line, facing west (the way to Room 2)


def _route():  # office 8 -> 2: exit_room, turn_right, follow_hallway until x < 8, take_door_right
    office = load_map("office")
    return office, plan_route(office, 8, 2)


def test_a_clean_run_has_no_wrong_leg() -> None:
    office, route = _route()
    trace = [(0, 0, (32.0, 3.0, -math.pi / 2), R), (0, 1, OUT, D), (1, 2, WEST, D), (2, 3, (7.9, 0.0, math.pi), R),
             (3, 3, (6.0, 2.5, math.pi / 2), R)]
    assert first_wrong(office, route, trace, (32.0, 3.0, -math.pi / 2), reached=True) is None


def test_a_turn_that_ends_off_the_hallway_axis_is_the_first_wrong_leg() -> None:
    office, route = _route()
    off = (31.0, 0.0, math.radians(-150.0))  # 30 deg off west: over the 25 deg tolerance
    trace = [(0, 1, OUT, D), (1, 2, off, D), (2, 2, (29.0, 0.0, math.pi), R)]
    w = first_wrong(office, route, trace, (32.0, 3.0, -math.pi / 2), reached=False)
    assert w is not None and (w["leg"], w["behavior"], w["kind"]) == (1, "turn_right", "off heading")
    assert w["heading_error_deg"] == pytest.approx(30.0, abs=0.1)
    assert w["leg_start_pose"] == [32.0, 0.4, -90.0] and w["pose"] == [31.0, 0.0, -150.0] and w["tick"] == 1


def test_a_failed_report_an_exit_short_of_the_door_a_wrong_room_and_a_time_out() -> None:
    office, route = _route()
    start = (32.0, 3.0, -math.pi / 2)
    w = first_wrong(office, route, [(0, 0, start, R), (0, 0, start, F)], start, reached=False)
    assert w is not None and (w["leg"], w["kind"], w["tick"]) == (0, "failed", 1)
    w = first_wrong(office, route, [(0, 1, (32.0, 2.0, -math.pi / 2), D)], start, reached=False)
    assert w is not None and w["kind"] == "inside the door" and "1.00 m short" in w["reason"]
    into_7 = (28.0, 3.0, math.pi / 2)  # Room 7 (x 26-30, y 1-5): neither the start nor the goal
    w = first_wrong(office, route, [(0, 1, OUT, D), (1, 2, WEST, D), (2, 2, into_7, R)], start, reached=False)
    assert w is not None and (w["leg"], w["kind"], w["reason"]) == (2, "wrong room", "entered room 7")
    w = first_wrong(office, route, [(0, 1, OUT, D), (1, 2, WEST, D), (2, 2, (20.0, 0.0, math.pi), R)], start,
                    reached=False)
    assert w is not None and (w["leg"], w["behavior"], w["kind"]) == (2, "follow_hallway", "timed out")


def test_room_pairs_are_distinct_ordered_pairs_drawn_from_the_building_seed() -> None:
    office = load_map("office")
    every = room_pairs(office, building_rng(0, "pairs"), None)
    assert len(every) == 10 * 9 == len(set(every)) and all(a != b for a, b in every)
    a = room_pairs(office, building_rng(3, "pairs"), 6)
    assert a == room_pairs(office, building_rng(3, "pairs"), 6)
    assert len(set(a)) == 6 and set(a) <= set(every)
    assert a != room_pairs(office, building_rng(4, "pairs"), 6)
    with pytest.raises(ValueError, match="unknown 'nope'"):
        building_rng(0, "nope")


def test_summary_counts_and_wilson_intervals_match_a_hand_count() -> None:
    rows = [{"topology": "L", "start_kind": "centre", "reached": True, "within_1p5": True, "ratio": 1.2,
             "first_wrong": None},
            {"topology": "L", "start_kind": "arrival", "reached": True, "within_1p5": False, "ratio": 2.0,
             "first_wrong": {"behavior": "turn_left", "kind": "off heading"}},
            {"topology": "T", "start_kind": "centre", "reached": False, "within_1p5": False, "ratio": None,
             "first_wrong": {"behavior": "exit_room", "kind": "failed"}}]
    s = summarise(rows)
    assert (s["overall"]["runs"], s["overall"]["reached"], s["overall"]["within_1p5"]) == (3, 2, 1)
    # Wilson 95 % for 2 of 3: centre (p + z^2/2n) / (1 + z^2/n), by hand
    z, n, p = 1.959963984540054, 3, 2 / 3
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    np.testing.assert_allclose(s["overall"]["reach_ci95"], [centre - half, centre + half], atol=1e-4)
    assert s["by_topology"]["L"]["reached"] == 2 and s["by_topology"]["T"]["reached"] == 0
    assert s["overall"]["ratio_median"] == 1.6
    assert s["first_wrong_by_reason"] == {"turn_left: off heading": 1, "exit_room: failed": 1}


def test_rows_name_their_building_and_one_seed_reproduces_them() -> None:
    settings = CheckSettings(pairs=1, time_limit_s=40.0, start_kinds=("centre",))
    rows = check_building((3, settings))
    assert len(rows) == 1 and rows[0]["building"] == 3 and rows[0]["map"] == "building-3"
    assert rows[0]["start_kind"] == "centre" and rows[0]["shortest_path_m"] > 0
    assert rows == check_building((3, settings))
    other = check_building((4, settings))
    assert other[0]["building"] == 4
    assert (other[0]["start_room"], other[0]["goal_room"], other[0]["facts"]) != (
        rows[0]["start_room"], rows[0]["goal_room"], rows[0]["facts"])
    assert building(3).walls.shape != building(4).walls.shape or not np.array_equal(building(3).walls,
                                                                                    building(4).walls)


def test_the_command_writes_rows_and_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "oc.json"
    assert main(["--buildings", "1", "--first-building", "5", "--pairs", "1", "--start", "centre",
                 "--time-limit", "30", "--workers", "1", "--trace", "--out", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["buildings"] == [5] and len(data["rows"]) == 1 and data["summary"]["overall"]["runs"] == 1
    assert "operator: reached" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [["--buildings", "0"], ["--buildings", "1", "--pair", "3,3"],
                                  ["--buildings", "1", "--topology", "Z"]])
def test_bad_options_exit_2_and_write_nothing(tmp_path: Path, argv: list[str]) -> None:
    out = tmp_path / "oc.json"
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--out", str(out)])
    assert exc.value.code == 2 and not out.exists()


@pytest.mark.parametrize("strict", [False, True])
def test_quick_runs_stop_at_the_same_first_wrong_leg_as_full_runs(monkeypatch: pytest.MonkeyPatch,
                                                                  strict: bool) -> None:
    if strict:  # every turn and exit ends "off heading": a stop is certain, whatever the manoeuvres do
        for name in ("TURN_TOL_DEG", "EXIT_TOL_DEG", "FOLLOW_TOL_DEG"):
            monkeypatch.setattr(operator_check, name, 0.0)
    full = CheckSettings(pairs=3, time_limit_s=40.0, start_kinds=("centre",))
    quick = full._replace(stop_at_wrong=True)
    stopped = 0
    for seed in (3, 4):
        for f, q in zip(check_building((seed, full)), check_building((seed, quick)), strict=True):
            stopped += bool(q["stopped_at_first_wrong"])
            assert (f["start_room"], f["goal_room"]) == (q["start_room"], q["goal_room"])
            assert f["first_wrong"] == q["first_wrong"]  # the same streams drive the same ticks up to it
            if q["first_wrong"] is None or q["first_wrong"]["kind"] == "timed out":  # nothing to stop at
                assert not q["stopped_at_first_wrong"]
                assert {k: v for k, v in f.items() if k != "stopped_at_first_wrong"} == {
                    k: v for k, v in q.items() if k != "stopped_at_first_wrong"}
            else:
                assert q["stopped_at_first_wrong"] and not q["reached"] and q["time_s"] <= f["time_s"]
    assert stopped > 0 or not strict
