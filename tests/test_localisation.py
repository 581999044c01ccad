"""The localisation experiment: where the belief says the robot is, against where it is."""

from __future__ import annotations

import math

import numpy as np
import pytest

from episodic_air.episodes import LegLog, RunRecord
from episodic_air.episodic.matching import Match
from episodic_air.episodic.sampling import SampledObservation
from episodic_air.episodic.subsystem import Decision
from episodic_air.evaluation.spec import EvaluationSpec
from episodic_air.evaluation.trial import run_trial
from episodic_air.experiments import localisation as L
from episodic_air.memory import Episode, EpisodicMemory
from episodic_air.world.route_poses import arc_length_along


def test_arc_length_along_hand_cases() -> None:
    line = [[0.0, 0.0], [4.0, 0.0], [4.0, 0.0], [4.0, 3.0]]  # a zero-length segment in the middle
    assert arc_length_along(line, [2.0, 0.5]) == pytest.approx((2.0, 0.5))
    assert arc_length_along(line, [4.5, 2.0]) == pytest.approx((6.0, 0.5))
    assert arc_length_along(line, [-1.0, 0.0]) == pytest.approx((0.0, 1.0))  # before the start: clamped
    assert arc_length_along(line, [4.0, 5.0]) == pytest.approx((7.0, 2.0))  # past the end
    # the corner: equidistant from both segments, arc length 4 either way
    s, d = arc_length_along(line, [5.0, -1.0])
    assert (s, d) == pytest.approx((4.0, math.sqrt(2.0)))


def test_arc_length_along_matches_a_dense_sampling() -> None:
    rng = np.random.default_rng(3)
    line = np.cumsum(rng.normal(size=(6, 2)), axis=0)
    seg = np.diff(line, axis=0)
    lengths = np.hypot(*seg.T)
    ts = np.linspace(0.0, 1.0, 4001)
    dense = np.concatenate([line[k] + ts[:, None] * seg[k] for k in range(seg.shape[0])])
    arcs = np.concatenate([np.concatenate(([0.0], np.cumsum(lengths)))[k] + ts * lengths[k]
                           for k in range(seg.shape[0])])
    for q in rng.normal(size=(20, 2)) * 2.0:
        dist = np.hypot(*(dense - q).T)
        s, d = arc_length_along(line, q)
        assert d == pytest.approx(dist.min(), abs=2e-3)
        # the nearest dense sample lies at the arc length found (or an equally near point)
        assert np.hypot(*(dense[np.argmin(np.abs(arcs - s))] - q)) == pytest.approx(d, abs=2e-3)


def test_pose_at_reading_start_then_after_each_tick() -> None:
    rec = RunRecord(True, 0.3, 0.0, 0, poses=[(1.0, 0.0, 0.0), (2.0, 0.0, 0.0), (3.0, 0.0, 0.0)],
                    start_pose=(0.0, 0.0, 0.5))
    assert rec.pose_at_reading(0) == (0.0, 0.0, 0.5)
    assert rec.pose_at_reading(1) == (1.0, 0.0, 0.0)
    assert rec.pose_at_reading(3) == (3.0, 0.0, 0.0)
    assert rec.pose_at_reading(4) == (3.0, 0.0, 0.0)  # the arrival reading: where the leg ended


def _event(tick: int) -> SampledObservation:
    return SampledObservation(tick, np.zeros(2), 0.0, "peak")


def test_belief_errors_hand_case() -> None:
    memory = EpisodicMemory(2)
    memory.append_episode(Episode(observations=np.zeros((3, 2)), behaviors=[0, 0, 0], rewards=[0, 0, 0],
                                  goal=np.zeros(2), goal_name="g", reached=True, ticks=[0, 2, 4]))
    eid = int(memory.episode_ids[0])
    # taught along y = 0 at 1 m per tick, from x = 0
    taught = RunRecord(True, 0.4, 4.0, 0, LegLog(events=3), poses=[(float(x), 0.0, 0.0) for x in range(1, 6)],
                       start_pose=(0.0, 0.0, 0.0))
    line = np.array([[0.0, 0.0], [10.0, 0.0]])
    live = RunRecord(True, 0.4, 4.0, 0, LegLog(events=2), start_pose=(0.0, 0.0, 0.0),
                     poses=[(0.5, 0.0, 0.0), (1.5, 0.0, 0.0), (2.5, 3.0, 0.0)])
    live.log.decisions = [
        (1, Decision(0, "g", _event(1), matches=[Match(eid, 1, 1, 0.1, 0.9)])),  # believes tick 2: x = 2
        (2, Decision(0, "g", None, matches=[Match(eid, 0, 0, 0.1, 0.9)])),  # no event: not a cycle
        (3, Decision(0, "g", _event(3), matches=[Match(eid, -1, 2, 0.95, 0.4), Match(eid + 7, 0, 0, 0.0, 1.0)])),
    ]
    got = L.belief_errors(live, memory, [taught], line)
    assert len(got) == 2  # the unknown episode (eid + 7) is not a demonstration: skipped
    assert got[0] == pytest.approx((1, 1.5, 1.5, True))  # step 1: taught x = 2 against live x = 0.5
    step, e, a, matched = got[1]  # argmax event 2 (tick 4, x = 4) against live (2.5, 3): 3 m off the line
    assert step == 3 and e == pytest.approx(math.hypot(1.5, 3.0)) and math.isnan(a) and not matched
    assert L.first_lost(got) == 3  # 1.5 m at step 1, then 3.35 m: lost from step 3
    lost = [L.BeliefError(4, 2.5, 0.0, True), L.BeliefError(4, 1.0, 0.0, True), L.BeliefError(9, 2.1, 0.0, True)]
    assert L.first_lost(lost) == 9  # every recalled belief must be off
    table = L._stats(got)
    assert table["pairs"] == 2 and table["along_pairs"] == 1 and table["slips_ahead"] == 0.0


def test_a_trial_drives_evaluates_runs_and_the_default_knows_where_it_is() -> None:
    rows = L.localisation_trial(L.LocalisationTask(3000, (("air", "default"),), ("nominal", "perturbed")))
    ref = run_trial(3000, EvaluationSpec(controllers=("air",), conditions=("nominal", "perturbed")))
    assert [(r["condition"], r["success"], r["events"]) for r in rows] == \
        [(r["condition"], r["success"], r["events"]) for r in ref]
    nominal = L.summarise(rows, {"air": "default"}, ("nominal", "perturbed"))["air"]["nominal"]
    assert nominal["runs"] == 1 and nominal["all"]["pairs"] > 100
    assert nominal["all"]["error_median_m"] < 1.0  # the sharp default stays on the right place
    assert nominal["matched"]["pairs"] <= nominal["all"]["pairs"]
    other = L.localisation_trial(L.LocalisationTask(3001, (("air", "default"),), ("nominal",)))
    # another seed, another drive (the distances: the along-route errors hold NaN, never equal)
    assert [x.error_m for x in other[0]["errors"]] != [x.error_m for x in rows[0]["errors"]]


def test_main_rejects_bad_input(capsys: pytest.CaptureFixture[str], tmp_path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "x.json"
    assert L.main(["--trials", "1", "--variant", "oops", "--out", str(out)]) == 2
    assert L.main(["--trials", "1", "--conditions", "nominal,moon", "--out", str(out)]) == 2
    assert L.main(["--trials", "0", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all(line.startswith("localisation: ") for line in err)
    assert "NAME=CONFIG" in err[0] and "moon" in err[1] and "got 0" in err[2]
    assert not out.exists()


def test_region_names_the_hallway_and_rooms() -> None:
    from episodic_air.world.maps import load_map

    office = load_map("office")
    assert L.region(office, *office.rooms[8].center) == "room 8"
    assert L.region(office, *office.door_of(2).outside(1.0)) == "hallway"
    assert L.region(office, -100.0, -100.0) == "elsewhere"
