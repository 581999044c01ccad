"""The demonstrator: routes as data, and switching by ground truth, leg by leg (hand-made poses)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from episodic_air.behavior.status import Status
from episodic_air.behavior.subsystem import default_library
from episodic_air.demonstration import Demonstrator
from episodic_air.routes import Leg, RouteError, load_route, shipped_routes
from episodic_air.world.maps import load_map
from episodic_air.world.simulation import GroundTruth


def truth(x: float, y: float, yaw_deg: float) -> GroundTruth:
    return GroundTruth(x=x, y=y, yaw=math.radians(yaw_deg), room=None, distance=0.0, time=0.0, collisions=0,
                       bumped=False)


def test_shipped_routes_load_and_name_known_behaviors(tmp_path: Path) -> None:
    assert {"room8_to_room2", "tiny_room1_to_room2"} <= set(shipped_routes())
    lib = default_library()
    for name in shipped_routes():
        route = load_route(name, lib)
        assert route.name == name and route.legs and all(leg.behavior in lib for leg in route.legs)
    tiny = load_route("tiny_room1_to_room2")
    assert (tiny.map, tiny.start_room, tiny.goal_room, tiny.goal_depth) == ("tiny", 1, 2, 1.0)
    assert tiny.legs[0] == Leg("exit_room", (("done", True),))
    assert [leg.behavior for leg in tiny.legs] == ["exit_room", "turn_left", "follow_hallway", "take_door_left"]
    copy = tmp_path / "r.toml"  # the same route from a file path
    copy.write_text(
        'name = "tiny_room1_to_room2"\nmap = "tiny"\nstart_room = 1\ngoal_room = 2\n'
        '[[legs]]\nbehavior = "exit_room"\nuntil = { done = true }\n', encoding="utf-8")
    assert load_route(copy).legs == tiny.legs[:1]


def test_unknown_behavior_and_bad_condition_are_named(tmp_path: Path) -> None:
    p = tmp_path / "r.toml"
    p.write_text('name = "x"\nstart_room = 1\ngoal_room = 2\n[[legs]]\nbehavior = "fly"\nuntil = { x_above = 1 }\n',
                 encoding="utf-8")
    with pytest.raises(RouteError, match=r"r.toml: route key 'legs\[0\].behavior': unknown behavior 'fly'"):
        load_route(p, default_library())
    load_route(p)  # without a library the name is not checked
    head = 'name = "x"\nstart_room = 1\ngoal_room = 2\n[[legs]]\n'
    p.write_text(head + 'behavior = "wander"\nuntil = { in_room = 1.5 }\n', encoding="utf-8")
    with pytest.raises(RouteError, match=r"legs\[0\].until.in_room': expected int, got 1.5"):
        load_route(p)


def test_switches_leg_by_leg_on_the_tiny_route() -> None:
    """Room 1's door is at (2, 1), facing -y; Room 2 spans x 6..10, y 1..5 (tiny.toml)."""
    dem = Demonstrator(load_route("tiny_room1_to_room2"), load_map("tiny"))
    steps = [
        (truth(2.0, 3.0, -90), Status.RUNNING, ("exit_room", False)),  # in Room 1, the manoeuvre running
        (truth(2.0, 0.5, -90), Status.RUNNING, ("exit_room", False)),  # out of the door: only `done` ends it
        (truth(2.0, 0.5, -90), Status.DONE, ("turn_left", True)),  # its trigger fired: the next leg
        (truth(2.0, 0.5, -30), Status.RUNNING, ("turn_left", False)),
        (truth(2.5, 0.0, 0), Status.DONE, ("follow_hallway", True)),
        (truth(5.9, 0.0, 0), Status.RUNNING, ("follow_hallway", False)),  # x not yet above 6.0
        (truth(6.1, 0.0, 0), Status.RUNNING, ("take_door_left", True)),
        (truth(8.0, 3.0, 90), Status.DONE, ("take_door_left", False)),  # the last leg never ends; arrival is separate
    ]
    for t, status, want in steps:
        assert dem.behavior(t, status) == want, t
    assert dem.arrived(truth(8.0, 3.0, 90))  # 1 m (goal_depth) inside Room 2 on every side
    assert not dem.arrived(truth(8.0, 1.5, 90)) and not dem.arrived(truth(2.0, 3.0, 90))


def test_several_legs_can_end_on_one_tick_and_reset_starts_over() -> None:
    dem = Demonstrator(load_route("tiny_room1_to_room2"), load_map("tiny"))
    # A report of done ends only the leg it is about: the turn that follows is not ended by it.
    assert dem.behavior(truth(2.0, 0.5, -90), Status.DONE) == ("turn_left", True)
    # Beyond x = 6.0 a follow leg ends at once after the turn's done: two legs on one tick.
    dem.reset()
    assert dem.behavior(truth(6.5, 0.0, 0), Status.DONE) == ("turn_left", True)
    assert dem.behavior(truth(6.5, 0.0, 0), Status.DONE) == ("take_door_left", True)
    dem.reset()
    assert dem.behavior(truth(2.0, 3.0, -90)) == ("exit_room", False)


def test_rooms_not_on_the_map_are_refused() -> None:
    route = load_route("room8_to_room2")
    with pytest.raises(RouteError, match="room 8 is not on map 'tiny'"):
        Demonstrator(route, load_map("tiny"))
