"""The route planner: legs from the map, against the shipped route files and hand-derived legs."""

from __future__ import annotations

import numpy as np
import pytest

from episodic_air.agent import AIRAgent
from episodic_air.experiments.planner_check import demonstrate_route
from episodic_air.memory import EpisodicMemory
from episodic_air.planner import door_overlap, hallway_route, junctions, plan_route, straight_across
from episodic_air.routes import Leg, RouteError, load_route
from episodic_air.world.maps import load_map, map_from_dict
from episodic_air.world.noisy import simulation_with_noise
from episodic_air.world.simulation import start_pose

EXIT = Leg("exit_room", (("done", True),))


def turn(side: str) -> Leg:
    return Leg(f"turn_{side}", (("done", True),))


def hallway(side: str) -> Leg:
    return Leg(f"take_hallway_{side}", (("done", True),))


def door(side: str, room: int) -> Leg:
    return Leg(f"take_door_{side}", (("in_room", room),))


def follow(key: str, value: float) -> Leg:
    return Leg("follow_hallway", ((key, value),))


def enter(room: int) -> Leg:
    return Leg("enter_room", (("in_room", room),))


@pytest.mark.parametrize(("map_name", "a", "b", "route_file"),
                         [("office", 8, 2, "room8_to_room2"), ("tiny", 1, 2, "tiny_room1_to_room2")])
def test_planned_legs_equal_the_shipped_route_files(map_name: str, a: int, b: int, route_file: str) -> None:
    planned, shipped = plan_route(load_map(map_name), a, b), load_route(route_file)
    assert planned.legs == shipped.legs
    assert (planned.start_room, planned.goal_room, planned.goal_depth, planned.map) == (
        shipped.start_room, shipped.goal_room, shipped.goal_depth, shipped.map)


def test_planned_and_shipped_room8_to_room2_drive_identically() -> None:
    office = load_map("office")
    recs = []
    for route in (plan_route(office, 8, 2), load_route("room8_to_room2")):
        agent = AIRAgent(EpisodicMemory(32), office, 2)
        sim = simulation_with_noise(office, 7)
        recs.append(agent.demonstrate(sim, route, start_pose(office, 8, np.random.default_rng(7))))
    a, b = recs
    assert a.success and b.success
    assert a.poses == b.poses and a.log.events == b.log.events and a.event_poses == b.event_poses
    assert a.behaviors == b.behaviors


def test_office_junction_and_polyline() -> None:
    office = load_map("office")
    assert junctions(office) == [(0, 1, (17.0, 0.0))]  # main y-centre 0, branch x-centre 17
    np.testing.assert_array_equal(hallway_route(office, 8, 9), [[32.0, 0.0], [17.0, 0.0], [17.0, 7.0]])
    np.testing.assert_array_equal(hallway_route(office, 1, 8), [[2.0, 0.0], [32.0, 0.0]])  # Room 4's door: no corner
    assert hallway_route(office, 9, 10).shape == (1, 2)  # the two doors face each other across the branch


def test_hand_derived_legs_left_turns_and_junction_into_the_branch() -> None:
    # Room 2 (door south, x = 6) -> Room 10 (door on its west wall at (18, 7)): out facing south, left to
    # east; the branch's mouth (x 16-18) is the first opening on the left after Room 4's door (x 13.5-14.5),
    # so the side-hallway manoeuvre starts halfway between them, x = 15.25 (not more than 2 m before the
    # junction centre x = 17). Up the branch the only opening on the right before Room 10's door
    # (y 6.5-7.5) is the main hallway (up to y = 1): halfway is y = 3.75, but at most 2 m before the
    # door's centre: y = 5. Room 10 is on the right.
    assert plan_route(load_map("office"), 2, 10).legs == (
        EXIT, turn("left"), follow("x_above", 15.25), hallway("left"), follow("y_above", 5.0), door("right", 10))


def test_hand_derived_legs_out_of_the_branch_right_turns() -> None:
    # Room 9 (door on its east wall at (16, 7)) -> Room 2: out facing east, right to south; the main
    # hallway crosses the branch's end (y -1..1): its manoeuvre starts halfway from Room 9's own door
    # (y = 6.5) to the mouth (y = 1), but at most 2 m before its centre line: y = 2. West along it,
    # Room 3's door (x 9.5-10.5) is the opening before Room 2's (x 5.5-6.5): x = 8, on the right.
    assert plan_route(load_map("office"), 9, 2).legs == (
        EXIT, turn("right"), follow("y_below", 2.0), hallway("right"), follow("x_below", 8.0), door("right", 2))


def test_hand_derived_legs_doors_on_north_walls() -> None:
    halls = load_map("two_halls")
    # Room 1 (north side, door (2, 1)) -> Room 3 (south side, door on its north wall at (6, -1)):
    # halfway from the start door's edge (x = 2.5) to Room 3's (x = 5.5), x = 4; on the right going east.
    assert plan_route(halls, 1, 3).legs == (EXIT, turn("left"), follow("x_above", 4.0), door("right", 3))
    # and back: out of Room 3 facing north, left to west, Room 1's door on the right.
    assert plan_route(halls, 3, 1).legs == (EXIT, turn("left"), follow("x_below", 4.0), door("right", 1))
    # Room 6 (door on its west wall at (20, 4), branch x-centre 19) -> Room 4 (door (16, -1), north wall):
    # down the branch to the main hallway (2 m before its centre line), right to west; nothing on the
    # left between the junction (x = 19) and Room 4's door edge (x = 16.5): halfway, x = 17.75.
    assert plan_route(halls, 6, 4).legs == (
        EXIT, turn("left"), follow("y_below", 2.0), hallway("right"), follow("x_below", 17.75), door("left", 4))


def test_doors_facing_each_other_are_crossed_straight() -> None:
    assert plan_route(load_map("office"), 9, 10).legs == (EXIT, enter(10))


def _split_map() -> dict[str, object]:
    room = {"x": [0.0, 4.0], "y": [1.0, 5.0], "door": {"center": [2.0, 1.0], "width": 1.0}}
    return {
        "name": "split",
        "hallways": [{"name": "a", "x": [0.0, 10.0], "y": [-1.0, 1.0]},
                     {"name": "b", "x": [12.0, 22.0], "y": [-1.0, 1.0]}],
        "rooms": [{"number": 1, **room},
                  {"number": 2, "x": [14.0, 18.0], "y": [1.0, 5.0], "door": {"center": [16.0, 1.0], "width": 1.0}}],
    }


def test_errors_name_the_problem() -> None:
    office = load_map("office")
    with pytest.raises(RouteError, match=r"room 11 is not on map 'office' \(rooms: 1, 2, 3, 4, 5, 6, 7, 8, 9, 10\)"):
        plan_route(office, 11, 2)
    with pytest.raises(RouteError, match="room 0 is not on map"):
        hallway_route(office, 2, 0)
    with pytest.raises(RouteError, match=r"same room \(3\)"):
        plan_route(office, 3, 3)
    split = map_from_dict(_split_map())
    with pytest.raises(RouteError, match="map 'split': no hallway route from room 1 to room 2"):
        plan_route(split, 1, 2)
    joined = _split_map()
    joined["hallways"] = [{"name": "a", "x": [0.0, 12.0], "y": [-1.0, 1.0]},  # end to end: one corridor
                          {"name": "b", "x": [12.0, 22.0], "y": [-1.0, 1.0]}]
    np.testing.assert_array_equal(hallway_route(map_from_dict(joined), 1, 2), [[2.0, 0.0], [16.0, 0.0]])


@pytest.mark.parametrize(("map_name", "a", "b"), [("office", 9, 2), ("office", 2, 10), ("two_halls", 3, 1),
                                                  ("office", 10, 9)])
def test_planned_routes_drive_to_the_goal(map_name: str, a: int, b: int) -> None:
    office = load_map(map_name)
    route = plan_route(office, a, b)
    runs = [demonstrate_route(office, route, seed) for seed in (1, 2)]
    assert all(r["success"] for r in runs)
    assert all(r["last_leg"] == len(route.legs) - 1 for r in runs)
    assert runs[0]["path_length_m"] != runs[1]["path_length_m"]  # another seed, another run


def _across_map(offset: float, width: float) -> dict[str, object]:
    """Room 1 north of a 2 m hallway (door centre x = 5 on its south wall), Room 2 south of it (door centre
    x = 5 + ``offset`` on its north wall); both doors ``width`` wide."""
    return {"name": "across", "hallways": [{"name": "main", "x": [0.0, 14.0], "y": [-1.0, 1.0]}],
            "rooms": [{"number": 1, "x": [3.0, 7.0], "y": [1.0, 5.0], "door": {"center": [5.0, 1.0], "width": width}},
                      {"number": 2, "x": [3.0, 9.0], "y": [-5.0, -1.0],
                       "door": {"center": [5.0 + offset, -1.0], "width": width}}]}


@pytest.mark.parametrize(("offset", "width", "across"), [
    (0.0, 1.0, True), (0.5, 1.0, True),  # openings overlap by 1.0 and 0.5 m, at least the robot's 0.425 m
    (0.6, 1.0, False),  # 0.4 m of overlap: turned onto the hallway (a 1 m constant called this straight across)
    (1.0, 1.5, True),  # 0.5 m of overlap with the doors' centres 1 m apart (the constant said: not across)
])
def test_straight_across_is_an_overlap_of_the_openings_by_the_robots_width(
        offset: float, width: float, across: bool) -> None:
    m = map_from_dict(_across_map(offset, width))
    assert door_overlap(m, 1, 2) == pytest.approx(width - offset)
    assert straight_across(m, 1, 2) is across and straight_across(m, 2, 1) is across
    if across:
        assert plan_route(m, 1, 2).legs == (EXIT, enter(2))
    else:
        # out facing south, left to east; Room 2's door (x 5.1-6.1) on the right: halfway from the start
        # (x = 5) to its near edge, x = 5.05
        assert plan_route(m, 1, 2).legs == (EXIT, turn("left"), follow("x_above", 5.05), door("right", 2))


def test_doors_on_the_same_wall_are_never_straight_across() -> None:
    same = _across_map(0.0, 1.0)
    same["rooms"][1] = {"number": 2, "x": [7.0, 11.0], "y": [1.0, 5.0],  # type: ignore[index]
                        "door": {"center": [7.6, 1.0], "width": 1.0}}
    m = map_from_dict(same)
    assert door_overlap(m, 1, 2) == pytest.approx(-1.6) and not straight_across(m, 1, 2)


def test_hand_derived_legs_through_both_corners_of_a_u() -> None:
    # base x 0-20 (y -1..1), left x 0-2 and right x 18-20 going north to y = 11; Room 1 on the left hallway's
    # east wall (door (2, 8)), Room 2 on the right one's west wall (door (18, 8)).
    u = map_from_dict({
        "name": "u", "hallways": [{"name": "base", "x": [0.0, 20.0], "y": [-1.0, 1.0]},
                                  {"name": "left", "x": [0.0, 2.0], "y": [1.0, 11.0]},
                                  {"name": "right", "x": [18.0, 20.0], "y": [1.0, 11.0]}],
        "rooms": [{"number": 1, "x": [2.0, 6.0], "y": [6.0, 10.0], "door": {"center": [2.0, 8.0], "width": 1.0}},
                  {"number": 2, "x": [14.0, 18.0], "y": [6.0, 10.0], "door": {"center": [18.0, 8.0], "width": 1.0}}]})
    np.testing.assert_array_equal(hallway_route(u, 1, 2), [[1.0, 8.0], [1.0, 0.0], [19.0, 0.0], [19.0, 8.0]])
    # out facing west, left to south; the base's mouth (y -1..1) is 2 m before its centre line: y = 2; left
    # to east; the right hallway's mouth (x 18-20) is the next opening on the left after the left hallway's
    # (x 0-2): halfway x = 10, but at most 2 m before its centre: x = 17; left to north; Room 2's door
    # (y 7.5-8.5) after the base's mouth (up to y = 1): halfway 4.25, at most 2 m before: y = 6; on the left.
    assert plan_route(u, 1, 2).legs == (
        EXIT, turn("left"), follow("y_below", 2.0), hallway("left"), follow("x_above", 17.0), hallway("left"),
        follow("y_above", 6.0), door("left", 2))
    assert plan_route(u, 2, 1).legs == (
        EXIT, turn("right"), follow("y_below", 2.0), hallway("right"), follow("x_below", 3.0), hallway("right"),
        follow("y_above", 6.0), door("right", 1))


def test_hand_derived_legs_across_an_h() -> None:
    # south x 0-20 (y -1..1), a connector x 9-11 up to y = 9, north x 4-24 (y 9..11); Room 1 south of the south
    # hallway (door (4, -1)), Room 2 north of the north one (door (20, 11)).
    h = map_from_dict({
        "name": "h", "hallways": [{"name": "south", "x": [0.0, 20.0], "y": [-1.0, 1.0]},
                                  {"name": "connector", "x": [9.0, 11.0], "y": [1.0, 9.0]},
                                  {"name": "north", "x": [4.0, 24.0], "y": [9.0, 11.0]}],
        "rooms": [{"number": 1, "x": [2.0, 6.0], "y": [-5.0, -1.0], "door": {"center": [4.0, -1.0], "width": 1.0}},
                  {"number": 2, "x": [18.0, 22.0], "y": [11.0, 15.0], "door": {"center": [20.0, 11.0], "width": 1.0}}]})
    assert [(i, j) for i, j, _ in junctions(h)] == [(0, 1), (1, 2)]  # the parallel hallways are not joined
    np.testing.assert_array_equal(hallway_route(h, 1, 2), [[4.0, 0.0], [10.0, 0.0], [10.0, 10.0], [20.0, 10.0]])
    # out facing north, right to east; the connector's mouth (x 9-11) is the first opening on the left:
    # halfway from the start (x = 4) is 6.5, at most 2 m before its centre: x = 8; left to north; the north
    # hallway's mouth after the south one's (up to y = 1): halfway 5, at most 2 m before: y = 8; right to
    # east; Room 2's door (x 19.5-20.5) the first opening on the left: at most 2 m before, x = 18.
    assert plan_route(h, 1, 2).legs == (
        EXIT, turn("right"), follow("x_above", 8.0), hallway("left"), follow("y_above", 8.0), hallway("right"),
        follow("x_above", 18.0), door("left", 2))
