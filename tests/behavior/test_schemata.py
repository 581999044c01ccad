import math

import numpy as np
import pytest

from episodic_air.behavior.schemata import SchemaError, make_schema
from episodic_air.behavior.sensor_check import SensorCheck
from episodic_air.behavior.subsystem import Behavior, BehaviorSubsystem, default_library
from episodic_air.robot import SONAR_ANGLES

FREE = np.full(16, 5.0)
NO_BUMP = np.zeros(16)


def test_constant_schemata() -> None:
    np.testing.assert_allclose(make_schema("MoveForward", gain=2.0)(FREE, NO_BUMP), [2.0, 0.0])
    np.testing.assert_allclose(make_schema("TurnLeft")(FREE, NO_BUMP), [0.0, 1.0])
    np.testing.assert_allclose(make_schema("TurnRight", gain=0.5)(FREE, NO_BUMP), [0.0, -0.5])


def test_avoid_pushes_away_linearly() -> None:
    sonar = FREE.copy()
    sonar[3] = 0.5  # the +10 deg sonar sees something at 0.5 m; influence 0.9, safety 0.3
    vec = make_schema("AvoidObstacle", gain=1.0, safety=0.3, influence=0.9)(sonar, NO_BUMP)
    mag = (0.9 - 0.5) / (0.9 - 0.3)
    np.testing.assert_allclose(vec, [-mag * math.cos(SONAR_ANGLES[3]), -mag * math.sin(SONAR_ANGLES[3])])
    assert np.all(make_schema("AvoidObstacle")(FREE, NO_BUMP) == 0.0)


def test_avoid_bumper_pushes_back() -> None:
    bump = NO_BUMP.copy()
    bump[0] = 1.0  # the front sector
    np.testing.assert_allclose(make_schema("AvoidObstacle")(FREE, bump), [-2.0, 0.0], atol=1e-12)


def test_diagonal_sector_centres_between_walls() -> None:
    sonar = FREE.copy()
    sonar[[1, 2]] = 1.0  # closer on the left diagonals
    sonar[[5, 6]] = 1.6
    vec = make_schema("AvoidObstacle", gain=1.0, influence=2.0, safety=0.3, sector="diagonal")(sonar, NO_BUMP)
    assert vec[1] < 0  # pushed right, away from the nearer wall
    sonar[0] = 0.2  # the side sonar is ignored by the diagonal sector
    vec2 = make_schema("AvoidObstacle", gain=1.0, influence=2.0, safety=0.3, sector="diagonal")(sonar, NO_BUMP)
    np.testing.assert_allclose(vec, vec2)


def test_enter_opening_points_at_the_gap_on_its_side_only() -> None:
    sonar = np.full(16, 1.0)
    sonar[7] = 4.0  # a door on the right (-90 deg)
    vec = make_schema("EnterOpening", side="right", depth=1.0)(sonar, NO_BUMP)
    np.testing.assert_allclose(vec, [0.0, -1.0], atol=1e-12)
    sonar_hall = np.full(16, 1.0)
    sonar_hall[[3, 4]] = 5.0  # the view down the hallway ahead is not a door on the right
    assert np.all(make_schema("EnterOpening", side="right")(sonar_hall, NO_BUMP) == 0.0)
    front = make_schema("EnterOpening", side="front")(sonar_hall, NO_BUMP)
    np.testing.assert_allclose(front, [1.0, 0.0], atol=1e-12)


def test_swirl_is_tangential() -> None:
    sonar = FREE.copy()
    sonar[3] = 0.6
    sonar[[6, 7]] = 0.5  # right side closed: swirl to the left
    vec = make_schema("SwirlObstacle", gain=1.0, influence=1.2)(sonar, NO_BUMP)
    a = SONAR_ANGLES[3] + math.pi / 2
    np.testing.assert_allclose(vec, 0.5 * np.array([math.cos(a), math.sin(a)]))


def test_blending_sums_vectors_into_wheels() -> None:
    b = Behavior.from_spec("b", [["MoveForward", {"gain": 1.0}], ["TurnLeft", {"gain": 1.0}]])
    np.testing.assert_allclose(b.vector(FREE, NO_BUMP), [1.0, 1.0])
    bs = BehaviorSubsystem(k_omega=1.0)
    v, w = bs.command(b, np.concatenate([FREE, NO_BUMP]))
    assert w == pytest.approx(math.pi / 4)
    assert v == pytest.approx(0.5 * math.cos(math.pi / 4))
    v, w = bs.blend(np.array([0.0, -3.0]))  # pure sideways: turn in place, clipped
    assert v == pytest.approx(0.0, abs=1e-12) and w == pytest.approx(-math.pi / 2 * 1.0)
    assert bs.blend(np.zeros(2)) == (0.0, 0.0)


def test_behavior_spec_is_canonical_and_errors_named() -> None:
    a = Behavior.from_spec("a", [["MoveForward", {"gain": 1.0}], ["TurnLeft", {}]])
    b = Behavior.from_spec("b", [["TurnLeft", {}], ["MoveForward", {"gain": 1.0}]])
    assert a.spec == b.spec
    with pytest.raises(SchemaError, match="unknown schema 'Fly'"):
        make_schema("Fly")
    with pytest.raises(SchemaError, match="'gain'"):
        make_schema("MoveForward", gain=-1.0)
    with pytest.raises(SchemaError, match="'side'"):
        make_schema("EnterOpening", side="up")
    lib = default_library()
    with pytest.raises(SchemaError, match="already registered"):
        lib.register(lib["wander"])
    assert len({x.spec for x in lib}) == len(lib.names())  # every behavior and manoeuvre is its own set


def test_stuck_bumper_is_masked_only_when_nothing_is_near() -> None:
    bs = BehaviorSubsystem(check=SensorCheck(stuck_ticks=3))
    bump = NO_BUMP.copy()
    bump[0] = 1.0  # the front sector reads pressed
    fwd = Behavior.from_spec("f", [["MoveForward", {"gain": 1.0}], ["AvoidObstacle", {}]])
    free = np.concatenate([FREE, bump])
    cmds = [bs.command(fwd, free) for _ in range(5)]
    assert cmds[0][0] == 0.0  # believed at first: the avoid push (-2, 0) beats forward (1, 0)
    assert bs.check.masked_bumpers[0] and cmds[-1][0] > 0.4  # after 3 ticks with open sonar ahead: masked, drives on
    wall = FREE.copy()
    wall[[3, 4]] = 0.2  # a real wall ahead: the bumper is plausible and is never masked
    bs.reset()
    for _ in range(5):
        bs.command(fwd, np.concatenate([wall, bump]))
    assert not bs.check.masked_bumpers.any()
    bs2 = BehaviorSubsystem(check=SensorCheck(stuck_ticks=3))
    for _ in range(4):
        bs2.command(fwd, free)
    bs2.command(fwd, np.concatenate([FREE, NO_BUMP]))  # released: the mask clears
    assert not bs2.check.masked_bumpers.any()


def test_dead_sonar_is_replaced_by_its_neighbours() -> None:
    check = SensorCheck(dead_ticks=4, dead_neighbour_range=1.5)
    hall = np.full(16, 1.0)
    hall[3] = 5.0  # sonar 3 hears nothing while 2 and 4 see walls at 1.0 and 1.2 m
    hall[4] = 1.2
    obs = np.concatenate([hall, NO_BUMP])
    outs = [check(obs) for _ in range(5)]
    np.testing.assert_array_equal(outs[0], obs)  # believed at first
    assert check.masked_sonars[3] and outs[-1][3] == pytest.approx(1.1)  # 20 deg from each: their mean
    assert np.all(np.delete(outs[-1], 3) == np.delete(obs, 3))
    assert obs[3] == 5.0  # the input is not modified
    view = np.full(16, 1.0)
    view[[2, 3, 4]] = 5.0  # the view down a long hallway: neighbours far too, never masked
    check.reset()
    for _ in range(30):
        check(np.concatenate([view, NO_BUMP]))
    assert not check.masked_sonars[[2, 3, 4]].any()
    echo = hall.copy()
    echo[3] = 2.0
    check.reset()
    for _ in range(5):
        check(obs)
    check(np.concatenate([echo, NO_BUMP]))  # it hears an echo again: unmasked
    assert not check.masked_sonars.any()


def test_schema_registry_refuses_a_second_registration() -> None:
    from episodic_air.behavior.schemata import SCHEMATA, register_schema

    before = SCHEMATA.names()
    with pytest.raises(SchemaError, match="schema 'MoveForward' is already registered"):
        register_schema("MoveForward")(lambda: None)
    assert SCHEMATA.names() == before and "MoveForward" in SCHEMATA


def test_a_masked_sonar_reads_its_neighbours_interpolated_by_heading() -> None:
    # in a hallway 2 m wide, facing along it, 0.4 m right of its centre line
    hall = np.array([1.4, 1.8, 2.8, 4.9, 4.9, 1.2, 0.8, 0.6, 0.6, 0.8, 1.2, 4.9, 4.9, 2.8, 1.8, 1.4])
    for dead, expected in ((7, 0.6), (0, 1.4), (4, (4.9 + 1.2) / 2), (1, (2 * 2.8 + 1.4) / 3)):
        # 7 and 0: the twin of the same heading across the axle; 4 (-10 deg): the mean of +10 and
        # -30 deg; 1 (+50 deg): 20 deg from +30 deg (2.8 m), 40 deg from +90 deg (1.4 m)
        check = SensorCheck(dead_ticks=3, dead_neighbour_range=5.1)
        readings = hall.copy()
        readings[dead] = 5.0
        for _ in range(3):
            out = check(np.concatenate([readings, NO_BUMP]))
        assert check.masked_sonars[dead] and out[dead] == pytest.approx(expected), dead
        assert np.array_equal(np.delete(out[:16], dead), np.delete(readings, dead))


def test_default_check_masks_a_dead_sonar_inside_a_room_not_a_view_along_a_hallway() -> None:
    check = SensorCheck()  # the defaults: 20 ticks, neighbours nearer than 3.5 m
    room = np.array([2.0, 2.4, 2.6, 2.9, 2.8, 2.5, 2.2, 2.0, 2.1, 2.3, 2.7, 3.1, 3.0, 2.6, 2.2, 2.0])
    room[11] = 5.0  # a dead rear sonar between walls 2.7 and 3.0 m away (a 4 m room)
    obs = np.concatenate([room, NO_BUMP])
    for _ in range(19):
        check(obs)
    assert not check.masked_sonars[11]  # 19 ticks: still believed
    out = check(obs)
    # sonar 11 (-170 deg) is 20 deg from each neighbour (-150 deg: 2.7 m; +170 deg: 3.0 m): their mean
    assert check.masked_sonars[11] and out[11] == pytest.approx(2.85)
    hall = np.array([1.0, 1.3, 2.0, 5.0, 5.0, 2.0, 1.3, 1.0, 1.0, 1.3, 2.0, 5.0, 5.0, 2.0, 1.3, 1.0])
    check.reset()
    for _ in range(100):  # along a hallway both ways: each silent sonar has a silent neighbour
        check(np.concatenate([hall, NO_BUMP]))
    assert not check.masked_sonars.any()
    # an opening seen past two walls 4 m off (a far room's corner) is no dead sonar either
    corner = room.copy()
    corner[[10, 12]] = 4.0
    check.reset()
    for _ in range(100):
        check(np.concatenate([corner, NO_BUMP]))
    assert not check.masked_sonars.any()


def test_a_behavior_that_keeps_its_course_turns_back_before_a_u_turn_twice() -> None:
    from episodic_air.behavior.course import MAX_TURN_BACKS, TURN_BACK_LIMIT_RAD, TURN_BACK_TO_RAD
    from episodic_air.robot import CONTROL_DT, MAX_OMEGA

    spec = [["TurnLeft", {"gain": 1.0}]]  # a pull straight to the left: the blend turns in place
    obs = np.concatenate([FREE, NO_BUMP])
    left = 0.8 * math.pi / 2  # omega = k_omega * 90 deg (under MAX_OMEGA)
    for keeps in (False, True):
        bs = BehaviorSubsystem()
        b = Behavior.from_spec("pull_left", spec, keeps_course=keeps)
        omegas = [bs.command(b, obs)[1] for _ in range(150)]
        if not keeps:
            assert omegas == pytest.approx([left] * 150)  # round and round
            continue
        # hand-computed: left until the commanded turns reach the limit, then right at full rate
        # until within TURN_BACK_TO_RAD, then left again
        ticks_left = math.ceil(TURN_BACK_LIMIT_RAD / (left * CONTROL_DT))
        swing = ticks_left * left * CONTROL_DT
        ticks_back = math.ceil((swing - TURN_BACK_TO_RAD) / (MAX_OMEGA * CONTROL_DT))
        expected = [left] * ticks_left + [-MAX_OMEGA] * ticks_back + [left]
        assert omegas[: len(expected)] == pytest.approx(expected)
        backs = [i for i in range(1, 150) if omegas[i] < 0 <= omegas[i - 1]]
        assert len(backs) == MAX_TURN_BACKS  # then the way on is blocked: the turn round is let be
        assert sum(omegas) * CONTROL_DT > 2 * math.pi
        kept = next(i for i in range(backs[-1], 150) if omegas[i] > 0)  # the last turn back is over
        assert max(np.cumsum(omegas[:kept])) * CONTROL_DT <= TURN_BACK_LIMIT_RAD + left * CONTROL_DT + 1e-9
    # the spec (the memory's identity of a behavior) ignores the flag
    assert Behavior.from_spec("a", spec, keeps_course=True).spec == Behavior.from_spec("a", spec).spec
    assert default_library()["follow_hallway"].keeps_course and not default_library()["wander"].keeps_course
