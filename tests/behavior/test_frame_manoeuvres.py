"""The heading in the building's frame, the room scan and the right-angle turns, on ray-cast geometry.

A point robot moved by its own commands (scaled, as a perturbed drive is) through hallways and rooms
of many widths; its sonars are the project's ray caster with the simulator's noise and dropouts. The
references are the true poses the test itself integrates.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from episodic_air.behavior.door_scan import DoorScan
from episodic_air.behavior.heading import HeadingTracker, Ring, frame_angle, wrap
from episodic_air.behavior.manoeuvres import TurnOntoHallway
from episodic_air.behavior.status import Status
from episodic_air.behavior.subsystem import BehaviorSubsystem, default_library
from episodic_air.robot import CONTROL_DT
from episodic_air.world.raycast import sonar_scan


def _hallway(width: float, length: float = 30.0) -> np.ndarray:
    return np.array([[[-length, -width / 2], [length, -width / 2]], [[-length, width / 2], [length, width / 2]]])


def _room(a: float, b: float, door: tuple[float, float] | None = None) -> np.ndarray:
    """A room ``a`` x ``b`` m from the origin; ``door``: (centre x, width) of a gap in its south wall."""
    south = [[[0.0, 0.0], [a, 0.0]]]
    if door is not None:
        c, w = door
        south = [[[0.0, 0.0], [c - w / 2, 0.0]], [[c + w / 2, 0.0], [a, 0.0]]]
    return np.array(south + [[[a, 0.0], [a, b]], [[a, b], [0.0, b]], [[0.0, b], [0.0, 0.0]]], dtype=float)


def _read(segs: np.ndarray, pose: tuple[float, float, float], rng: np.random.Generator) -> np.ndarray:
    r = sonar_scan(segs, pose) + rng.normal(0.0, 0.05, 16)
    r[rng.random(16) < 0.02] = 5.0
    return np.clip(r, 0.05, 5.0)


def _move(pose: tuple[float, float, float], v: float, omega: float, scale: float) -> tuple[float, float, float]:
    x, y, yaw = pose
    yaw2 = yaw + omega * scale * CONTROL_DT
    mid = (yaw + yaw2) / 2
    return x + v * scale * CONTROL_DT * math.cos(mid), y + v * scale * CONTROL_DT * math.sin(mid), yaw2


def test_frame_angle_of_one_ring_in_hallways_and_rooms() -> None:
    rng = np.random.default_rng(5)
    errors = []
    missing = 0
    for k in range(400):
        if k % 2:
            w = rng.uniform(1.6, 3.5)
            segs, pose = _hallway(w), (0.0, rng.uniform(-w / 2 + 0.35, w / 2 - 0.35), rng.uniform(-math.pi, math.pi))
        else:
            a, b = rng.uniform(3, 7), rng.uniform(3, 6)
            segs = _room(a, b)
            pose = (rng.uniform(0.5, a - 0.5), rng.uniform(0.5, b - 0.5), rng.uniform(-math.pi, math.pi))
        found = frame_angle(Ring.of(_read(segs, pose, rng)))
        if found is None:  # too few echoes on walls in one ring (the tracker then keeps to its commands)
            missing += 1
            continue
        errors.append(abs(math.degrees(((found[0] + pose[2]) + math.pi / 4) % (math.pi / 2) - math.pi / 4)))
    assert missing <= 8
    assert np.median(errors) < 3.0 and np.percentile(errors, 95) < 9.0, (np.median(errors), np.percentile(errors, 95))


@pytest.mark.parametrize("scale", [0.7, 1.3])
def test_tracked_heading_through_turns_never_slips_a_right_angle(scale: float) -> None:
    rng = np.random.default_rng(int(scale * 10))
    worst = 0.0
    commands_only = 0.0
    for _ in range(30):
        w = rng.uniform(1.6, 3.5)
        segs = _hallway(w)
        pose = (0.0, rng.uniform(-w / 2 + 0.4, w / 2 - 0.4), rng.uniform(-0.3, 0.3))
        tracker = HeadingTracker()
        tracker.advance(_read(segs, pose, rng))
        start = tracker.measure() - pose[2]  # the frame's offset from the true heading
        omega = math.radians(80.0) * rng.choice([-1.0, 1.0])
        for _ in range(45):  # a whole turn in place and some
            pose = _move(pose, 0.0, omega, scale)
            tracker.advance(_read(segs, pose, rng), 0.0, omega)
            worst = max(worst, abs(math.degrees(wrap(tracker.measure() - pose[2] - start))))
        commands_only = max(commands_only, abs(math.degrees(wrap(45 * omega * CONTROL_DT - (pose[2] - start)))))
    assert worst < 20.0  # never a right angle off (a slip reads ~90)
    assert commands_only > 45.0  # the commands alone drift by a right angle over such a turn: the fit is needed


@pytest.mark.parametrize("side", ["left", "right"])
@pytest.mark.parametrize("width", [1.6, 2.5, 3.5])
def test_turn_onto_the_hallway_ends_along_its_axis_on_the_asked_side(side: str, width: float) -> None:
    rng = np.random.default_rng(int(width * 10) + len(side))
    bs = BehaviorSubsystem()
    lib = default_library()
    for _ in range(5):
        bs.reset()
        # just out of a door in the hallway's south wall, facing across (north) +-12 deg
        pose = (0.0, rng.uniform(-width / 2 + 0.5, 0.0), math.pi / 2 + math.radians(rng.uniform(-12, 12)))
        scale = rng.uniform(0.7, 1.3)
        for _ in range(80):
            obs = np.concatenate([_read(_hallway(width), pose, rng), np.zeros(16)])
            v, omega = bs.drive(lib[f"turn_{side}"], obs)
            if bs.status is not Status.RUNNING:
                break
            pose = _move(pose, v, omega, scale)
        assert bs.status is Status.DONE
        want = math.pi if side == "left" else 0.0
        assert abs(math.degrees(wrap(pose[2] - want))) < 10.0, (side, width, math.degrees(pose[2]))


def test_manoeuvre_kinds_turn_the_requested_way_and_a_plain_behavior_is_always_running() -> None:
    lib = default_library()
    run = TurnOntoHallway("left")
    rng = np.random.default_rng(3)
    r = _read(_hallway(2.0), (0.0, -0.5, math.pi / 2), rng)
    vec, status = run.step(r, np.zeros(16))
    assert status is Status.RUNNING and vec[1] > 0  # turning left
    bs = BehaviorSubsystem()
    bs.drive(lib["follow_hallway"], np.concatenate([r, np.zeros(16)]))
    assert bs.status is Status.RUNNING


def test_room_scan_finds_the_door_from_the_centre_and_from_inside_it() -> None:
    rng = np.random.default_rng(8)
    hits = n = 0
    for _ in range(60):
        a, b = rng.uniform(3, 7), rng.uniform(3, 6)
        w = rng.uniform(0.8, 1.5)
        c = rng.uniform(w / 2 + 0.2, a - w / 2 - 0.2)
        segs = np.concatenate([_room(a, b, (c, w)), _hallway(3.0)[:1] - np.array([0.0, 1.5])])  # a hallway's far wall
        for start in ((a / 2, b / 2), (c, 1.25)):  # the room's centre; where an arrival stands
            pose = (start[0] + rng.uniform(-0.3, 0.3), start[1], rng.uniform(-math.pi, math.pi))
            scan = DoorScan()
            for t in range(40):
                yaw = pose[2] + t * math.radians(9.0)
                scan.add(_read(segs, (pose[0], pose[1], yaw), rng), yaw + math.radians(rng.normal(0.0, 2.0)))
            door = scan.door()
            true = math.atan2(-pose[1], c - pose[0])
            n += 1
            hits += door is not None and abs(math.degrees(wrap(door.bearing - true))) < 15.0
    # measured 97 of 120 (81 %) within 15 deg: a door farther than its cone can see through is the gap
    assert hits >= 0.75 * n, (hits, n)
    # a room without a door: nothing found, or nothing with the readings a door gives
    scan = DoorScan()
    for t in range(40):
        yaw = t * math.radians(9.0)
        scan.add(_read(_room(5.0, 4.0), (2.5, 2.0, yaw), rng), yaw)
    closed = scan.door()
    assert closed is None or closed.readings < 4


def _box(cx: float, cy: float, sx: float, sy: float) -> np.ndarray:
    x0, x1, y0, y1 = cx - sx / 2, cx + sx / 2, cy - sy / 2, cy + sy / 2
    return np.array([[[x0, y0], [x1, y0]], [[x1, y0], [x1, y1]], [[x1, y1], [x0, y1]], [[x0, y1], [x0, y0]]])


def _scan(segs: np.ndarray, pose: tuple[float, float, float], rng: np.random.Generator,
          dropout: float = 0.02) -> DoorScan:
    """A whole turn in place (40 rings 9 deg apart) with 2 deg of heading noise."""
    scan = DoorScan()
    for t in range(40):
        yaw = pose[2] + t * math.radians(9.0)
        r = sonar_scan(segs, (pose[0], pose[1], yaw)) + rng.normal(0.0, 0.05, 16)
        r[rng.random(16) < dropout] = 5.0
        scan.add(np.clip(r, 0.05, 5.0), yaw + math.radians(rng.normal(0.0, 2.0)))
    return scan


def test_a_wall_beyond_the_sonars_range_is_unknown_not_a_false_pile() -> None:
    """A 7 m room seen from near one end: the far wall is beyond the 5 m sonar, the scan leaves it
    unknown and finds the door; the other walls are where the geometry puts them."""
    rng = np.random.default_rng(3)
    for _ in range(8):
        a, b = 7.0, rng.uniform(3.0, 4.0)
        c, w = rng.uniform(0.8, 1.6), rng.uniform(0.9, 1.3)
        x, y = rng.uniform(1.0, 1.4), rng.uniform(1.0, 1.5)
        segs = np.concatenate([_room(a, b, (c, w)), _hallway(3.0)[:1] - np.array([0.0, 1.5])])
        scan = _scan(segs, (x, y, rng.uniform(-math.pi, math.pi)), rng)
        walls = scan.walls()  # east, north, west, south from the turn's centre
        assert not np.isfinite(walls[0]), walls
        np.testing.assert_allclose(walls[1:], [b - y, x, y], atol=0.3)
        door = scan.door()
        assert door is not None and abs(math.degrees(wrap(door.bearing - math.atan2(-y, c - x)))) < 15.0


def test_a_box_before_the_far_wall_makes_no_door() -> None:
    """A box against the far wall to one side of the robot: the beams past its face read the wall 0.75 m
    on, which is no door; the door (the room's geometry: the reference) is found."""
    rng = np.random.default_rng(4)
    hits = n = 0
    for _ in range(20):
        a, b = rng.uniform(3.5, 5.0), rng.uniform(4.5, 5.5)
        c, w = rng.uniform(1.0, a - 1.0), rng.uniform(0.9, 1.3)
        x, y = rng.uniform(1.2, a - 1.2), rng.uniform(1.0, 1.6)
        bx = x + rng.choice([-1.0, 1.0]) * rng.uniform(0.9, 1.3)
        box = _box(bx, b - 0.55, 0.7, 0.7)  # 0.2 m off the far wall: its face 0.75 m before it
        segs = np.concatenate([_room(a, b, (c, w)), _hallway(3.0)[:1] - np.array([0.0, 1.5]), box])
        scan = _scan(segs, (x, y, rng.uniform(-math.pi, math.pi)), rng)
        door = scan.door()
        n += 1
        hits += door is not None and abs(math.degrees(wrap(door.bearing - math.atan2(-y, c - x)))) < 15.0
    assert hits >= 0.9 * n, (hits, n)  # measured 20 of 20


def test_dropouts_make_no_door_in_a_closed_room() -> None:
    """The simulator's dropouts (2 % of readings at the maximum range): a closed room shows no door with
    the readings of one, in 30 rooms (at 4 % some do: a known limit)."""
    for seed in range(30):
        rng = np.random.default_rng(seed)
        a, b = rng.uniform(3.0, 6.0), rng.uniform(3.0, 5.0)
        scan = _scan(_room(a, b), (rng.uniform(1.0, a - 1.0), rng.uniform(1.0, b - 1.0), 0.0), rng, dropout=0.02)
        door = scan.door()
        assert door is None or door.readings < 4, (seed, door)


def _crossing(w1: float, w2: float, length: float = 12.0) -> np.ndarray:
    """Two hallways crossing at the origin (``w1`` wide along y, ``w2`` along x): four corners, no wall between."""
    segs = []
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            corner = (sx * w1 / 2, sy * w2 / 2)
            segs.append([corner, (sx * w1 / 2, sy * length)])
            segs.append([corner, (sx * length, sy * w2 / 2)])
    return np.array(segs, dtype=float)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_heading_holds_through_a_turn_in_the_open_middle_of_a_crossing(seed: int) -> None:
    """Driving into a + crossing and turning a right angle in its middle, where every echo is a corner
    or a far wall: the tracked heading stays on the true one (a corner seen again from a moving robot
    lines up with other corners along some normal; such a fit must not be taken for the frame)."""
    rng = np.random.default_rng(seed)
    worst = []
    for _ in range(12):
        w1, w2 = rng.uniform(2.0, 3.5), rng.uniform(1.6, 3.5)
        segs = _crossing(w1, w2)
        pose = (rng.uniform(-0.3, 0.3), w2 / 2 + 2.5, -math.pi / 2 + rng.uniform(-0.05, 0.05))
        tracker = HeadingTracker()
        tracker.advance(_read(segs, pose, rng))
        start = tracker.measure() - pose[2]
        err = 0.0
        stop_y = rng.uniform(-0.4, 0.4)
        while pose[1] > stop_y:  # along the hallway into the crossing
            pose = _move(pose, 0.5, 0.0, 1.0)
            tracker.advance(_read(segs, pose, rng), 0.5, 0.0)
            err = max(err, abs(math.degrees(wrap(tracker.measure() - pose[2] - start))))
        omega = math.radians(72.0) * rng.choice([-1.0, 1.0])
        for _ in range(13):  # a right angle in place, in the open
            pose = _move(pose, 0.0, omega, 1.0)
            tracker.advance(_read(segs, pose, rng), 0.0, omega)
            err = max(err, abs(math.degrees(wrap(tracker.measure() - pose[2] - start))))
        worst.append(err)
    # within the operator's 25 deg tolerance of a turn; a fit taken on the corners' coincidence slips 30-75
    assert np.median(worst) < 5.0 and max(worst) < 25.0, np.round(worst, 1)


def _drive(segs: np.ndarray, pose: tuple[float, float, float], rng: np.random.Generator, behavior: str,
           ticks: int) -> tuple[Status, list[tuple[float, float, float]]]:
    """``behavior`` driven from ``pose`` by its own commands (scaled 0.9-1.1) until it is no longer running:
    its status and the path."""
    bs = BehaviorSubsystem()
    lib = default_library()
    scale = rng.uniform(0.9, 1.1)
    path = [pose]
    for _ in range(ticks):
        obs = np.concatenate([_read(segs, pose, rng), np.zeros(16)])
        v, omega = bs.drive(lib[behavior], obs)
        if bs.status is not Status.RUNNING:
            break
        pose = _move(pose, v, omega, scale)
        path.append(pose)
    return bs.status, path


@pytest.mark.parametrize("a, b, w, c", [
    (7.0, 6.0, 0.8, 0.6),   # wide room, narrow door 0.2 m from its west corner
    (6.0, 6.0, 0.8, 5.45),  # 0.15 m from the east corner
    (5.5, 4.5, 0.9, 0.65),
    (3.2, 6.0, 0.8, 2.6),   # a deep narrow room, the door in its corner
])
def test_exit_finds_a_narrow_door_in_a_corner_that_the_scan_cannot_see(a: float, b: float, w: float,
                                                                           c: float) -> None:
    """Class 7: from the room's middle no 15 deg cone fits the gap of a narrow door 3.5-4.6 m off (``c``
    its centre along the south wall); the exit searches along the walls, passes the door through its
    gap and ends in the hallway."""
    segs = np.concatenate([_room(a, b, (c, w)), _hallway(2.0)[:1] - np.array([0.0, 1.0])])
    rng = np.random.default_rng(int(10 * a + b))
    for trial in range(2):
        pose = (a / 2 + rng.uniform(-0.3, 0.3), b / 2 + rng.uniform(-0.3, 0.3), rng.uniform(-math.pi, math.pi))
        status, path = _drive(segs, pose, rng, "exit_room", 2500)
        assert status is Status.DONE, (trial, path[-1])
        ys = np.array([p[1] for p in path])
        k = int(np.flatnonzero(ys < 0.0)[0])  # where the path crosses the door's line
        assert abs(path[k][0] - c) < w / 2 - 0.15, (trial, path[k])  # through the gap, clear of its jambs
        assert -2.0 + 0.25 < path[-1][1] < 0.0, path[-1]  # in the hallway, not through its far wall


def _side_hallway(w: float, branch: float) -> np.ndarray:
    """A hallway ``w`` wide along x, and on its left a side hallway ``branch`` wide from x = 3 running 10 m north."""
    h = w / 2
    return np.array([
        [[-5.0, -h], [20.0, -h]], [[-5.0, -h], [-5.0, h]], [[20.0, -h], [20.0, h]],
        [[-5.0, h], [3.0, h]], [[3.0 + branch, h], [20.0, h]],
        [[3.0, h], [3.0, h + 10.0]], [[3.0 + branch, h], [3.0 + branch, h + 10.0]],
    ], dtype=float)


@pytest.mark.parametrize("w, branch", [(1.75, 1.85), (1.6, 1.6), (2.2, 1.7)])
def test_take_hallway_turns_into_a_side_hallway_approached_near_its_side_and_skewed(w: float, branch: float) -> None:
    """A robot near the side hallway's side of its hallway and turned toward it by the follow sees the far
    corner of the side hallway's mouth with one forward sonar: that corner is no wall across the
    hallway, and the turn is taken in the mouth."""
    segs = _side_hallway(w, branch)
    rng = np.random.default_rng(int(100 * w + 10 * branch))
    for trial in range(4):
        start = (0.0, w / 2 - rng.uniform(0.55, 0.65), math.radians(rng.uniform(4, 9)))
        status, path = _drive(segs, start, rng, "take_hallway_left", 600)
        pose = path[-1]
        assert status is Status.DONE, (trial, pose)
        assert 3.0 + 0.2 < pose[0] < 3.0 + branch - 0.2, (trial, pose)  # in the side hallway's mouth
        assert abs(math.degrees(wrap(pose[2] - math.pi / 2))) < 15.0, (trial, pose)


def test_beams_along_a_near_wall_make_no_door_in_a_closed_room() -> None:
    """A robot 0.45-0.7 m from a wall of a closed room (no dropouts): beams nearly along that wall read
    far past where the closed room's range puts it for their cone's nearest ray; no door is made of them
    (the geometry, closed, is the reference)."""
    for seed in range(30):
        rng = np.random.default_rng(seed)
        a, b = rng.uniform(3.0, 6.0), rng.uniform(3.0, 5.0)
        near = rng.uniform(0.45, 0.7)
        pose = (float(rng.choice([near, a - near])), rng.uniform(1.0, b - 1.0), rng.uniform(-math.pi, math.pi))
        assert _scan(_room(a, b), pose, rng, dropout=0.0).door() is None, seed


@pytest.mark.parametrize("r", [0.8, 1.0, 1.5, 2.0])
def test_the_readings_a_narrowest_door_gives_match_the_ray_caster(r: float) -> None:
    """``DoorScan.door_readings`` (a closed form: each sonar once a ring while its cone fits the gap) against
    the through-readings the ray caster gives a 0.7 m door ``r`` m off, faced square, over six turns."""
    counts, expected = [], []
    for seed in range(6):
        rng = np.random.default_rng(seed)
        segs = np.concatenate([_room(5.0, 5.0, (2.5, 0.7)), _hallway(3.0)[:1] - np.array([0.0, 1.5])])
        scan = _scan(segs, (2.5 + rng.uniform(-0.1, 0.1), r, rng.uniform(-math.pi, math.pi)), rng, dropout=0.0)
        door = scan.door()
        counts.append(door.readings if door is not None else 0)
        expected.append(scan.door_readings(r))
    assert abs(np.mean(counts) - np.mean(expected)) <= 0.25 * np.mean(counts), (counts, np.round(expected, 1))


@pytest.mark.parametrize("a, b, off", [(3.3, 5.85, 0.4), (3.0, 6.0, -0.5), (4.0, 6.0, 0.0)])
def test_exit_scans_again_near_the_far_walls_of_a_deep_room(a: float, b: float, off: float) -> None:
    """A 0.8 m door in an end wall of a deep narrow room, 2.8-3.3 m from its middle (``off`` from the
    wall's middle): where the first scan misses it, the exit scans again 1.5 m from each far wall before
    it searches along the walls. Over eight starts the path to the door's line is on average within
    1.7x the straight line to the door (a search along the walls from the nearest one, at once,
    averages 1.8-2.1x on these starts), and never over 3.5x."""
    c, w = a / 2 + off, 0.8
    segs = np.concatenate([_room(a, b, (c, w)), _hallway(2.6)[:1] - np.array([0.0, 1.3])])
    rng = np.random.default_rng(int(10 * a + b))
    ratios = []
    for trial in range(8):
        pose = (a / 2 + rng.uniform(-0.3, 0.3), b / 2 + rng.uniform(-0.3, 0.3), rng.uniform(-math.pi, math.pi))
        status, path = _drive(segs, pose, rng, "exit_room", 3000)
        assert status is Status.DONE, (trial, path[-1])
        xy = np.array([p[:2] for p in path])
        k = int(np.flatnonzero(xy[:, 1] < 0.0)[0])  # where the path crosses the door's line
        assert abs(xy[k, 0] - c) < w / 2 - 0.15, (trial, xy[k])
        ratios.append(float(np.sum(np.hypot(*np.diff(xy[: k + 1], axis=0).T))) / math.hypot(pose[0] - c, pose[1]))
    assert np.mean(ratios) <= 1.7 and max(ratios) <= 3.5, np.round(ratios, 2)


def _hallway_and_room(c: float, w: float, width: float, depth: float, corner: float) -> np.ndarray:
    """A 2 m hallway along x and, north of it through a door ``w`` wide at x = ``c``, a room ``width`` x
    ``depth`` whose west wall is ``corner`` m from the door's west jamb."""
    x0 = c - w / 2 - corner
    return np.array([
        [[-5.0, -1.0], [20.0, -1.0]], [[-5.0, 1.0], [c - w / 2, 1.0]], [[c + w / 2, 1.0], [20.0, 1.0]],
        [[-5.0, -1.0], [-5.0, 1.0]], [[20.0, -1.0], [20.0, 1.0]],
        [[x0, 1.0], [x0, 1.0 + depth]], [[x0 + width, 1.0], [x0 + width, 1.0 + depth]],
        [[x0, 1.0 + depth], [x0 + width, 1.0 + depth]],
    ], dtype=float)


@pytest.mark.parametrize("w, width, depth, corner", [(0.9, 5.9, 6.0, 0.1), (1.5, 4.2, 5.5, 1.3), (1.2, 6.0, 6.0, 0.3),
                                                     (0.8, 3.0, 3.0, 1.1)])
def test_take_door_is_done_inside_a_deep_room_near_its_door(w: float, width: float, depth: float,
                                                             corner: float) -> None:
    """Into a room up to 6 m deep, its door near a corner or not: the side-door manoeuvre is done once the
    robot is through the doorway and in the room (0.4-2.5 m past the door's line, facing in), not when
    (if ever, in time) it has crossed the room to its far wall."""
    c = 6.0
    segs = _hallway_and_room(c, w, width, depth, corner)
    rng = np.random.default_rng(int(100 * w + depth))
    for trial in range(3):
        start = (c - rng.uniform(1.0, 2.0), rng.uniform(-0.2, 0.2), math.radians(rng.uniform(-8, 8)))
        status, path = _drive(segs, start, rng, "take_door_left", 1500)
        x, y, yaw = path[-1]
        assert status is Status.DONE, (trial, path[-1])
        assert 1.0 + 0.4 < y < 1.0 + 2.5, (trial, path[-1])
        assert abs(math.degrees(wrap(yaw - math.pi / 2))) < 30.0, (trial, path[-1])


_DOOR_ROOM = np.concatenate([_room(4.0, 4.0, (2.0, 1.0)), _hallway(2.0)[:1] - np.array([0.0, 1.0])])
"""A 4 x 4 m room with a 1 m door in the middle of its south wall, onto a 2 m hallway."""


def _drive_pass(run: Any, tracker: HeadingTracker, segs: np.ndarray, pose: tuple[float, float, float],
                rng: np.random.Generator, ticks: int) -> tuple[bool, tuple[float, float, float]]:
    """Drive the pass ``run`` from ``pose`` until it is done or blocked (at most ``ticks``): (done, pose)."""
    bs = BehaviorSubsystem()
    v = omega = 0.0
    done = False
    for _ in range(ticks):
        sonar = _read(segs, pose, rng)
        tracker.advance(sonar, v, omega)
        vec, done = run(sonar, sonar, np.zeros(16), tracker.position)
        if done or run.blocked:
            break
        v, omega = bs.blend(vec)
        pose = _move(pose, v, omega, 1.0)
    return done, pose


@pytest.mark.parametrize("door_at_east", [True, False])
def test_leaving_through_a_door_placed_on_a_solid_wall_stops_at_the_wall(door_at_east: bool) -> None:
    """Out of a 4 x 4 m room whose door is in the south wall: passed out toward a door placed on the
    solid east wall, the pass meets the wall and reports it blocked (the exit then scans again); toward
    the real door it is never blocked and ends in the hallway."""
    from episodic_air.behavior.door_scan import Door
    from episodic_air.behavior.manoeuvres import _PassOut

    segs = _DOOR_ROOM
    rng = np.random.default_rng(5)
    pose = (2.0, 2.0, 0.0)
    tracker = HeadingTracker()
    tracker.advance(_read(segs, pose, rng))
    door = Door(0.0, 0.0, 2.0, 20) if door_at_east else Door(-math.pi / 2, 3 * math.pi / 2, 2.0, 20)
    run = _PassOut(tracker, door)
    done, pose = _drive_pass(run, tracker, segs, pose, rng, 400)
    if door_at_east:
        assert run.blocked and not done and 2.6 < pose[0] < 4.0 - 0.2, pose
    else:
        assert done and not run.blocked and -2.0 < pose[1] < 0.0, pose


@pytest.mark.parametrize("x", [0.7, 0.9, 3.1, 3.3])
def test_leaving_from_beside_the_door_near_its_wall_is_never_blocked(x: float) -> None:
    """From 0.6-0.7 m off the door's wall and 1.1-1.3 m along it from the door's middle (a 1 m door
    in a 4 x 4 m room), too near the wall for the approach: the pass steers back onto the door's normal
    facing the wall beside the door, which is not a wall where the door was placed; it ends in the
    hallway. (The door is placed where it is, in the frame the tracker fitted to the room.)"""
    from episodic_air.behavior.door_scan import Door
    from episodic_air.behavior.manoeuvres import _PassOut

    segs = _DOOR_ROOM
    rng = np.random.default_rng(int(x * 10))
    for _ in range(3):
        pose = (x, rng.uniform(0.6, 0.7), rng.uniform(-math.pi, math.pi))
        tracker = HeadingTracker()
        tracker.advance(_read(segs, pose, rng))
        frame = pose[2] - tracker.measure()  # the frame's 0 in the room (a multiple of 90 deg, as fitted)
        south = round((3 * math.pi / 2 - frame) / (math.pi / 2)) * math.pi / 2  # the door's wall's direction
        bearing = math.atan2(-pose[1], 2.0 - pose[0]) - frame
        run = _PassOut(tracker, Door(bearing, south, math.hypot(2.0 - pose[0], pose[1]), 20))
        done, pose = _drive_pass(run, tracker, segs, pose, rng, 600)
        assert not run.blocked, pose
        assert done and -2.0 < pose[1] < 0.0 and 1.4 < pose[0] < 2.6, pose
