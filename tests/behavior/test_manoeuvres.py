"""Manoeuvres and their perceptual triggers: hand-built readings, then each manoeuvre in the simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from episodic_air.behavior.manoeuvres import Manoeuvre, TakeSideHallway, TurnOntoHallway
from episodic_air.behavior.perception import front_range, gap, openings, side_open
from episodic_air.behavior.schemata import SchemaError
from episodic_air.behavior.status import Status
from episodic_air.behavior.subsystem import BehaviorSubsystem, default_library
from episodic_air.experiments.manoeuvres import measure_map
from episodic_air.robot import SONAR_ANGLES


def test_openings_of_a_hand_built_ring() -> None:
    r = np.full(16, 1.0)
    r[[3, 4]] = 4.0  # the two forward sonars see 3 m farther than everything else
    (o,) = openings(r)
    assert o.sonars == (3, 4) or set(o.sonars) == {3, 4}
    assert o.heading == pytest.approx(0.0, abs=1e-12)  # symmetric: straight ahead
    assert o.depth == pytest.approx(3.0)
    r = np.full(16, 1.0)
    r[11] = 2.5  # one rear sonar, 1.5 m deeper: an opening at its heading
    (o,) = openings(r)
    assert o.heading == pytest.approx(math.atan2(math.sin(SONAR_ANGLES[11]), math.cos(SONAR_ANGLES[11])))
    r[11] = 1.9  # 0.9 m deeper only: not an opening at depth 1 m
    assert openings(r) == []
    assert openings(np.full(16, 5.0)) == []  # open all round: nothing to measure against


def test_gap_side_open_and_front_range_by_hand() -> None:
    r = np.full(16, 3.0)
    r[[1, 0, 15, 14]] = [0.9, 0.4, 0.5, 0.8]  # nearest left 0.4
    r[[6, 7, 8, 9]] = [0.7, 0.35, 0.6, 1.0]  # nearest right 0.35
    assert gap(r) == pytest.approx(0.75)
    assert not side_open(r, "left", wall=0.4)
    r[[0, 15]] = [2.0, 1.6]
    assert side_open(r, "left", wall=0.5) and not side_open(r, "left", wall=0.7)  # 1.6 >= 0.5 + 1 but < 0.7 + 1
    r[3], r[4] = 5.0, 1.2  # a dropout on one forward sonar does not open the wall
    assert front_range(r) == 1.2


def test_turn_reports_done_on_its_trigger_holds_and_fails_when_it_runs_out() -> None:
    near, far = np.full(16, 1.0), np.full(16, 1.0)
    far[[3, 4]] = 4.0
    far[[2, 5]] = 2.0  # along a hallway 2 m wide, the +-30 deg sonars read its sides 2 m off
    bumpers = np.zeros(16)
    run = TurnOntoHallway("left")
    statuses = [run.step(near, bumpers)[1] for _ in range(5)] + [run.step(far, bumpers)[1] for _ in range(3)]
    # the triggers see the median of 3 readings: far wins on the second far tick
    assert statuses == [Status.RUNNING] * 6 + [Status.DONE] * 2
    vec, status = run.step(near, bumpers)  # done: it holds (follows), and says done
    assert status is Status.DONE and vec[0] > 0
    run = TurnOntoHallway("right")
    out = [run.step(far, bumpers)[1] for _ in range(100)]  # never a near wall: the turn never starts ...
    assert out[79] is Status.RUNNING and out[80] is Status.FAILED  # ... and gives up after its 80 ticks
    # a door in the hallway's far side: far ahead, the wall beside it near on both +-30 deg sonars
    door = far.copy()
    door[[2, 5]] = 1.1
    run = TurnOntoHallway("left")
    statuses = [run.step(near, bumpers)[1] for _ in range(3)] + [run.step(door, bumpers)[1] for _ in range(3)]
    assert statuses == [Status.RUNNING] * 6  # not the hallway's axis: the turn goes on
    assert [run.step(far, bumpers)[1] for _ in range(2)] == [Status.RUNNING, Status.DONE]
    # a missed echo on both forward sonars (the maximum range) opens no wall
    dropout = near.copy()
    dropout[[2, 3, 4, 5]] = [2.0, 5.0, 5.0, 2.0]
    run = TurnOntoHallway("left")
    assert [run.step(r, bumpers)[1] for r in (near, near, dropout, near)] == [Status.RUNNING] * 4


def test_turn_is_done_along_a_hallway_with_a_box_on_one_forward_sonar() -> None:
    near, bumpers = np.full(16, 1.0), np.zeros(16)
    boxed = np.full(16, 1.0)
    boxed[[3, 4]] = [4.0, 1.9]  # down the hallway on the left forward sonar, a box 1.9 m off on the right
    boxed[[2, 5]] = [2.0, 0.9]  # the hallway's side 2 m off on the left +-30 deg sonar, the box on the right
    boxed[[11, 12]] = 4.5  # the hallway behind
    run = TurnOntoHallway("right")
    assert [run.step(r, bumpers)[1] for r in [near] * 3 + [boxed] * 2] == [Status.RUNNING] * 4 + [Status.DONE]
    # the same view with the near wall behind: facing across the hallway (through a door), not along it
    across = boxed.copy()
    across[[11, 12]] = 1.1
    run = TurnOntoHallway("right")
    assert all(run.step(r, bumpers)[1] is Status.RUNNING for r in [near] * 3 + [across] * 5)
    # the wall across on both +-30 deg sonars: not along
    other = boxed.copy()
    other[2] = 1.1
    run = TurnOntoHallway("right")
    assert all(run.step(r, bumpers)[1] is Status.RUNNING for r in [near] * 3 + [other] * 5)
    # a box nearer than 1.4 m (just past the door): along only with a wall beside the robot, parallel to it
    skewed = boxed.copy()
    skewed[4] = 0.8  # the box 0.8 m off on the right forward sonar
    skewed[[1, 14]] = [1.0, 1.6]  # the left wall's diagonals read 0.6 m apart: turned some 25 deg off it
    skewed[[6, 9]] = [0.7, 1.3]  # and the right side's too
    run = TurnOntoHallway("right")
    assert all(run.step(r, bumpers)[1] is Status.RUNNING for r in [near] * 3 + [skewed] * 5)
    parallel = skewed.copy()
    parallel[[1, 14]] = [1.25, 1.3]  # the left wall beside (its +-90 deg sonars read 1.0 m), its diagonals alike
    run = TurnOntoHallway("right")
    assert [run.step(r, bumpers)[1] for r in [near] * 3 + [parallel] * 2] == [Status.RUNNING] * 4 + [Status.DONE]
    # ... and not with the box under 0.6 m, nor facing across a hallway (the rear sonars on its near wall)
    for i, value in ((4, 0.5), (11, 1.0)):
        other = parallel.copy()
        other[i] = value
        run = TurnOntoHallway("right")
        assert all(run.step(r, bumpers)[1] is Status.RUNNING for r in [near] * 3 + [other] * 5), (i, value)
    # the +-90 deg sonars of the parallel side far (along the hallway: facing across it): not along
    other = parallel.copy()
    other[[0, 15]] = 2.0
    run = TurnOntoHallway("right")
    assert all(run.step(r, bumpers)[1] is Status.RUNNING for r in [near] * 3 + [other] * 5)


def test_junction_turn_goes_at_half_rate_once_its_leading_forward_sonar_reads_far() -> None:
    bumpers = np.zeros(16)
    t_end = _ring(0.9, 4.5, 4.5)  # a T: the crossing hallway's far wall within 1 m, both sides open
    leading = np.full(16, 1.0)
    leading[3] = 4.0  # turning left: the left forward sonar (+10 deg) reads along the new hallway first
    trailing = np.full(16, 1.0)
    trailing[4] = 4.0  # the right one far: the hallway being left (a turn's start at a junction)
    for ring, paused in ((leading, True), (trailing, False)):
        run = TakeSideHallway("left")
        run.step(t_end, bumpers)
        assert run.phase == "turn"
        turns = [run.step(r, bumpers)[0][1] for r in [t_end] * 2 + [ring] * 6]
        assert turns[:3] == [1.0] * 3  # full rate (the median of 3 sees the new ring from its 2nd tick)
        # run.ticks counts the turn's ticks from 1 after the tick that ended the follow: 4..8 here
        expected = [0.0 if paused and tick % 2 else 1.0 for tick in range(4, 9)]
        assert turns[3:] == expected, (paused, turns)
    run = TakeSideHallway("right")  # turning right, the right forward sonar leads
    run.step(t_end, bumpers)
    turns = [run.step(r, bumpers)[0][1] for r in [t_end] * 2 + [trailing] * 6]
    assert turns[:3] == [-1.0] * 3 and turns[3:] == [-1.0, 0.0, -1.0, 0.0, -1.0]
    # the turn out of a door onto the hallway keeps its full rate (TurnOntoHallway.SLOW_NEAR_AXIS)
    run = TurnOntoHallway("left")
    turns = [run.step(r, bumpers)[0][1] for r in [np.full(16, 1.0)] * 3 + [leading] * 6]
    assert turns == [1.0] * 9


def test_a_manoeuvre_s_triggers_start_with_the_readings_before_it() -> None:
    lib = default_library()
    room = np.concatenate([np.full(16, 2.0), np.zeros(16)])
    room[[11, 12]] = 4.0  # the doorway behind the robot (it has just come in)
    dropout = room.copy()
    dropout[[3, 4]] = 5.0  # both forward echoes missed on the tick exit_room starts: read as a doorway ahead
    primed = BehaviorSubsystem()
    for _ in range(2):
        primed.drive(lib["wander"], room)
    v, omega = primed.drive(lib["exit_room"], dropout)
    # the median with the two ticks before: no opening ahead; it turns toward the one behind
    assert v == pytest.approx(0.0, abs=1e-9) and omega > 0
    fresh = BehaviorSubsystem()  # nothing before it (the run's first tick): the dropout is taken for the doorway
    v, omega = fresh.drive(lib["exit_room"], dropout)
    assert v > 0 and omega == pytest.approx(0.0, abs=1e-9)
    primed.reset()  # a new run forgets the readings too
    v, _ = primed.drive(lib["exit_room"], dropout)
    assert v > 0


def _ring(front: float, left: float, right: float, rest: float = 1.0) -> np.ndarray:
    r = np.full(16, rest)
    r[[3, 4]] = front
    r[[0, 15]] = left
    r[[7, 8]] = right
    return r


def test_side_hallway_turns_where_it_opens_or_where_the_hallway_ends() -> None:
    bumpers = np.zeros(16)
    # a side hallway off one that goes on: the left pair opens 1 m beyond the wall (1 m), the front is far
    run = TakeSideHallway("left")
    for r in [_ring(5.0, 1.0, 1.0)] * 4 + [_ring(5.0, 4.5, 1.0)] * 3:
        run.step(r, bumpers)
    assert run.phase == "turn"  # the median of 3 sees it open on the 2nd open tick; two in a row: the 3rd
    # the same opening with a wall 1.6 m ahead (the hallway ends soon): not yet, on to the crossing's middle
    run = TakeSideHallway("left")
    for r in [_ring(2.6, 1.0, 1.0)] * 4 + [_ring(1.6, 4.5, 4.5)] * 4:
        run.step(r, bumpers)
    assert run.phase == "follow"
    for r in [_ring(0.9, 4.5, 4.5)] * 2:  # the far wall of the crossing hallway within 1 m: turn
        run.step(r, bumpers)
    assert run.phase == "turn"
    # the turn: a near wall ahead, then far along the new hallway: done, and it holds by following
    along = _ring(4.0, 1.0, 1.0, rest=2.0)  # the diagonals read the new hallway's sides 2 m off
    statuses = [run.step(_ring(0.9, 4.5, 4.5), bumpers)[1]]
    statuses += [run.step(along, bumpers)[1] for _ in range(3)]
    assert statuses == [Status.RUNNING, Status.RUNNING, Status.DONE, Status.DONE]
    vec, _ = run.step(along, bumpers)
    assert vec[0] > 0  # following, not rotating in place
    # the right-hand one never turns left: its side never opens, so it follows on
    run = TakeSideHallway("right")
    for r in [_ring(5.0, 1.0, 1.0)] * 4 + [_ring(5.0, 4.5, 1.0)] * 3:
        run.step(r, bumpers)
    assert run.phase == "follow"


def test_library_manoeuvres_and_the_subsystem_restart() -> None:
    lib = default_library()
    assert isinstance(lib["exit_room"], Manoeuvre) and not isinstance(lib["follow_hallway"], Manoeuvre)
    assert lib["exit_room"].spec != lib["enter_room"].spec
    bs = BehaviorSubsystem()
    obs = np.concatenate([np.full(16, 1.0), np.zeros(16)])
    far = obs.copy()
    far[[3, 4]] = 4.0
    far[[2, 5]] = 2.0  # along a hallway: its sides 2 m off on the diagonals
    for o in (obs, obs, far, far, far):
        bs.drive(lib["turn_left"], o)
    assert bs.status is Status.DONE
    bs.drive(lib["follow_hallway"], obs)
    assert bs.status is Status.RUNNING  # a plain behavior: always running
    bs.drive(lib["turn_left"], obs)
    assert bs.status is Status.RUNNING  # driven again after another behavior: a fresh run
    with pytest.raises(SchemaError, match="parameter 'side'"):
        from episodic_air.behavior.manoeuvres import make_manoeuvre

        make_manoeuvre("x", "TurnOntoHallway", side="up")


@pytest.mark.parametrize("map_name", ["office", "two_halls"])
def test_each_manoeuvre_from_a_spread_of_poses(map_name: str) -> None:
    rows = {r["scenario"]: r for r in measure_map(map_name, 8, seed=11)}
    # the floors sit below the rates measured on 20 starts (docs/manoeuvres.json), at 8 starts each
    # exit+turn-box: 5/6 and 8/8 here; 2/6 and 6/8 before the turn's parallel-wall trigger
    for scenario, least in (("exit+turn", 5), ("exit+turn-box", 4), ("exit-from-arrival", 5), ("take_door", 6),
                            ("take_hallway", 6)):
        row = rows[scenario]
        assert row["trials"] >= 6 and row["success"] >= min(least, row["trials"]), row
        lo, hi = row["ci95"]
        assert lo <= row["rate"] <= hi
    assert rows["take_door"]["heading_error_deg_median"] < 20.0
    other = {r["scenario"]: r for r in measure_map(map_name, 8, seed=12)}
    assert other["take_door"]["heading_error_deg_median"] != rows["take_door"]["heading_error_deg_median"]
