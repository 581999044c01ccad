"""Tests of the structure perception (``behavior/structure.py``) on rings of the project's ray caster.

Geometry is generated here as wall segments (straight hallways, doors with a room behind, L and T
junctions, dead ends, rooms), the robot placed at seeded random poses, the rings cast by
:func:`episodic_air.world.raycast.sonar_scan` and given the runs' sonar noise (0.05 m) and dropouts
(2 %) by :func:`episodic_air.world.simulation.add_sonar_noise`. Each measured figure is checked
against the bound in :data:`BOUNDS` (the module doc states the figures measured); a deliberately
wrong estimator must fail the same bounds. ``python tests/behavior/test_structure.py`` prints the
figures and the time per :func:`perceive` call.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
import timeit
from collections.abc import Callable

import numpy as np
import pytest

from episodic_air.behavior.structure import ScanMemory, Structure, perceive
from episodic_air.robot import CONTROL_DT, SONAR_MAX_RANGE, SONAR_POSES
from episodic_air.world.raycast import sonar_scan
from episodic_air.world.simulation import add_sonar_noise

SIGMA, DROPOUT = 0.05, 0.02
LONG = 30.0  # half-length of the generated hallways (m)

BOUNDS = {
    # straight hallways 1.6-3.5 m, heading +-40 deg, one ring (measured 0.25, 0.83 deg; 0.014, 0.042 m)
    "hall_axis_median_deg": 0.5,
    "hall_axis_p95_deg": 1.5,
    "hall_width_median_m": 0.03,
    "hall_width_p95_m": 0.08,
    "hall_offset_median_m": 0.02,
    "hall_found_min": 0.97,
    # plain hallway: openings invented (measured 0 of 300 rings; 3 % of 200 four-ring drives)
    "plain_fp_ring_max": 0.01,
    "plain_fp_memory_max": 0.06,
    # a door beside the robot, 4 rings driven at 0.3 m/s (measured 85 %, 4.7 deg, 0.18 m)
    "door_found_min": 0.75,
    "door_bearing_median_deg": 6.5,
    "door_width_median_m": 0.3,
    # L / T: the branch on its side (measured 74 %, 59 %, 1.6-2.1 deg); dead end: no opening on the
    # hallway's walls and the end found (measured 98 %, 71 %, 0.026 m)
    "L_found_min": 0.65,
    "T_found_min": 0.5,
    "branch_bearing_median_deg": 4.0,
    "dead_end_clean_min": 0.95,
    "dead_end_found_min": 0.6,
    "dead_end_error_median_m": 0.1,
    # rooms 3-7 m, turning in place (8 rings) (measured 81 %, 1.0 deg)
    "room_door_found_min": 0.7,
    "room_door_bearing_median_deg": 3.0,
}

Estimator = Callable[[np.ndarray, ScanMemory | None], Structure]


# ----------------------------------------------------------------------------- geometry


def straight_hallway(width: float) -> np.ndarray:
    """Two walls along x at y = +-width/2."""
    h = width / 2.0
    return np.array([[[-LONG, h], [LONG, h]], [[-LONG, -h], [LONG, -h]]], dtype=float)


def door_hallway(width: float, door_x: float, door_w: float, side: int, room_w: float, room_d: float) -> np.ndarray:
    """A straight hallway with a door centred at ``x = door_x`` in its ``side`` (+1 left) wall and a room
    ``room_w`` x ``room_d`` behind it, centred on the door."""
    yw = side * width / 2.0
    a, b = door_x - door_w / 2.0, door_x + door_w / 2.0
    r0, r1 = door_x - room_w / 2.0, door_x + room_w / 2.0
    yb = yw + side * room_d
    segs = [
        [[-LONG, -yw], [LONG, -yw]], [[-LONG, yw], [a, yw]], [[b, yw], [LONG, yw]],
        [[r0, yw], [r0, yb]], [[r1, yw], [r1, yb]], [[r0, yb], [r1, yb]],
    ]  # fmt: skip
    return np.array(segs, dtype=float)


def hallway_end(kind: str, width: float, branch_w: float, end_x: float) -> np.ndarray:
    """A hallway along +x ending at ``x = end_x``: ``"L"`` a branch ``branch_w`` wide to the left,
    ``"T"`` branches both ways, ``"D"`` a dead end."""
    h, near = width / 2.0, end_x - branch_w
    left, right = kind in ("L", "T"), kind == "T"
    segs = [[[-LONG, h], [near, h]], [[near, h], [near, h + LONG]]] if left else [[[-LONG, h], [end_x, h]]]
    segs += [[[-LONG, -h], [near, -h]], [[near, -h], [near, -h - LONG]]] if right else [[[-LONG, -h], [end_x, -h]]]
    segs += [[[end_x, -h - LONG if right else -h], [end_x, h + LONG if left else h]]]
    return np.array(segs, dtype=float)


def room(width: float, depth: float, door_y: float, door_w: float) -> np.ndarray:
    """A room ``x in [0, depth]``, ``y in [-width/2, width/2]``, its door centred at ``y = door_y`` in
    the wall ``x = depth``, a hallway 2 m wide beyond it."""
    h = width / 2.0
    a, b = door_y - door_w / 2.0, door_y + door_w / 2.0
    segs = [
        [[0.0, -h], [0.0, h]], [[0.0, -h], [depth, -h]], [[0.0, h], [depth, h]],
        [[depth, -h], [depth, a]], [[depth, b], [depth, h]],
        [[depth + 2.0, -LONG], [depth + 2.0, LONG]],
    ]  # fmt: skip
    return np.array(segs, dtype=float)


# ----------------------------------------------------------------------------- sensing


def noisy_ring(segments: np.ndarray, pose: tuple[float, float, float], rng: np.random.Generator) -> np.ndarray:
    """The ray caster's ring at ``pose`` with the runs' sonar noise and dropouts."""
    sonar = sonar_scan(segments, pose)
    add_sonar_noise(sonar, rng, SIGMA, DROPOUT)
    return sonar


def arc_back(pose: tuple[float, float, float], v: float, omega: float) -> tuple[float, float, float]:
    """The pose one control tick before ``pose`` under the constant command ``(v, omega)``."""
    x, y, yaw = pose
    back = yaw - omega * CONTROL_DT
    if abs(omega) < 1e-12:
        return x - v * CONTROL_DT * math.cos(yaw), y - v * CONTROL_DT * math.sin(yaw), back
    return (x - v / omega * (math.sin(yaw) - math.sin(back)), y + v / omega * (math.cos(yaw) - math.cos(back)), back)


def driven(segments: np.ndarray, pose: tuple[float, float, float], k: int, v: float, omega: float,
           rng: np.random.Generator) -> tuple[np.ndarray, ScanMemory]:
    """The last ring and a memory of ``k`` rings of a drive under ``(v, omega)`` that ends at ``pose``."""
    poses = [pose]
    for _ in range(k - 1):
        poses.append(arc_back(poses[-1], v, omega))
    memory = ScanMemory(k)
    sonar = np.empty(0)
    for p in reversed(poses):
        sonar = noisy_ring(segments, p, rng)
        memory.push(sonar, v, omega)
    return sonar, memory


def to_robot(point: tuple[float, float], pose: tuple[float, float, float]) -> tuple[float, float]:
    x, y, yaw = pose
    dx, dy = point[0] - x, point[1] - y
    c, s = math.cos(yaw), math.sin(yaw)
    return c * dx + s * dy, -s * dx + c * dy


def angle_error_deg(a: float, b: float, period: float = 2.0 * math.pi) -> float:
    return abs(math.degrees((a - b + period / 2.0) % period - period / 2.0))


# ----------------------------------------------------------------------------- measurements


def measure_hallways(seed: int, n: int = 300, estimator: Estimator = perceive) -> dict[str, np.ndarray]:
    """Axis, width and offset errors on ``n`` random straight-hallway poses (one ring each)."""
    rng = np.random.default_rng(seed)
    axis, width, offset, found, openings = [], [], [], 0, 0
    for _ in range(n):
        w = rng.uniform(1.6, 3.5)
        yaw = math.radians(rng.uniform(-40.0, 40.0))
        y = rng.uniform(-(w / 2 - 0.35), w / 2 - 0.35)
        st = estimator(noisy_ring(straight_hallway(w), (0.0, y, yaw), rng), None)
        openings += bool(st.openings)
        if st.axis is None or st.width is None or st.offset is None:
            continue
        found += 1
        axis.append(angle_error_deg(st.axis, -yaw, math.pi))  # the hallway runs along world x
        width.append(abs(st.width - w))
        # + left of the centre line facing along the axis; facing +x (|yaw| < 90) left is world +y
        offset.append(abs(st.offset - y))
    return {"axis": np.array(axis), "width": np.array(width), "offset": np.array(offset),
            "found": np.array(found / n), "fp": np.array(openings / n)}


def hallway_passes(m: dict[str, np.ndarray]) -> bool:
    return bool(
        np.median(m["axis"]) <= BOUNDS["hall_axis_median_deg"]
        and np.percentile(m["axis"], 95) <= BOUNDS["hall_axis_p95_deg"]
        and np.median(m["width"]) <= BOUNDS["hall_width_median_m"]
        and np.percentile(m["width"], 95) <= BOUNDS["hall_width_p95_m"]
        and np.median(m["offset"]) <= BOUNDS["hall_offset_median_m"]
        and float(m["found"]) >= BOUNDS["hall_found_min"]
    )


def measure_plain_memory(seed: int, n: int = 200) -> float:
    """Share of plain-hallway poses with an opening, from 4 rings driven at 0.3 m/s."""
    rng = np.random.default_rng(seed)
    bad = 0
    for _ in range(n):
        w = rng.uniform(1.6, 3.5)
        yaw = math.radians(rng.uniform(-40.0, 40.0))
        y = rng.uniform(-(w / 2 - 0.45), w / 2 - 0.45)
        sonar, memory = driven(straight_hallway(w), (0.0, y, yaw), 4, 0.3, 0.0, rng)
        bad += bool(perceive(sonar, memory).openings)
    return bad / n


def measure_doors(seed: int, n: int = 200, k: int = 4, estimator: Estimator = perceive) -> dict[str, np.ndarray]:
    """A door 0.8-1.5 m wide in the wall beside the robot (its centre within +-0.5 m of level), ``k``
    rings driven at 0.3 m/s: found (an opening within 20 deg of its bearing), bearing and width errors."""
    rng = np.random.default_rng(seed)
    found, bearing, width = 0, [], []
    for _ in range(n):
        w, dw, side = rng.uniform(1.6, 3.5), rng.uniform(0.8, 1.5), int(rng.choice([-1, 1]))
        yaw = math.radians(rng.uniform(-20.0, 20.0))
        y = rng.uniform(-(w / 2 - 0.45), w / 2 - 0.45)
        u = rng.uniform(-0.5, 0.5)
        segs = door_hallway(w, u, dw, side, rng.uniform(3.0, 6.0), rng.uniform(3.0, 5.0))
        pose = (0.0, y, yaw)
        sonar, memory = driven(segs, pose, k, 0.3, 0.0, rng)
        st = estimator(sonar, memory)
        tx, ty = to_robot((u, side * w / 2.0), pose)
        truth = math.atan2(ty, tx)
        near = [o for o in st.openings if angle_error_deg(o.bearing, truth) < 20.0]
        if near:
            o = min(near, key=lambda o: angle_error_deg(o.bearing, truth))
            found += 1
            bearing.append(angle_error_deg(o.bearing, truth))
            if o.width is not None:
                width.append(abs(o.width - dw))
    return {"found": np.array(found / n), "bearing": np.array(bearing), "width": np.array(width)}


def measure_ends(kind: str, seed: int, n: int = 150) -> dict[str, np.ndarray]:
    """L, T or dead end ahead, 4 rings driven at 0.3 m/s: the branches found on the hallway's walls
    (within 25 deg of bearing), openings on them where there is none, the end's distance error."""
    rng = np.random.default_rng(seed)
    ok, clean, bearing, end_err = 0, 0, [], []
    for _ in range(n):
        w, bw = rng.uniform(1.6, 3.5), rng.uniform(1.6, 3.5)
        yaw = math.radians(rng.uniform(-20.0, 20.0))
        y = rng.uniform(-(w / 2 - 0.45), w / 2 - 0.45)
        end_x = (bw if kind != "D" else 0.0) + rng.uniform(1.0, 2.0 if kind != "D" else 3.5)
        end_x = max(end_x, 1.5)
        pose = (0.0, y, yaw)
        sonar, memory = driven(hallway_end(kind, w, bw, end_x), pose, 4, 0.3, 0.0, rng)
        st = perceive(sonar, memory)
        hall = st.hallway
        on_hall = [o for o in st.openings if hall is not None and o.wall in hall]
        truths = [(end_x - bw / 2.0, w / 2.0)] if kind in ("L", "T") else []
        if kind == "T":
            truths.append((end_x - bw / 2.0, -w / 2.0))
        got = 0
        for p in truths:
            tx, ty = to_robot(p, pose)
            errs = [angle_error_deg(o.bearing, math.atan2(ty, tx)) for o in on_hall]
            if errs and min(errs) < 25.0:
                got += 1
                bearing.append(min(errs))
        ok += got == len(truths) and hall is not None
        clean += hall is not None and not on_hall
        end_err.append(abs(st.end - end_x) if st.end is not None else np.inf)
    return {"found": np.array(ok / n), "clean": np.array(clean / n), "bearing": np.array(bearing),
            "end": np.array(end_err)}


def measure_rooms(seed: int, n: int = 150, k: int = 8) -> dict[str, np.ndarray]:
    """Rooms 3-7 m wide and 3-6 m deep, a door 0.8-1.5 m anywhere on one wall, the robot turning in place
    at 60 deg/s somewhere inside (``k`` rings): the door found within 20 deg of its bearing."""
    rng = np.random.default_rng(seed)
    found, bearing = 0, []
    for _ in range(n):
        w, dep, dw = rng.uniform(3.0, 7.0), rng.uniform(3.0, 6.0), rng.uniform(0.8, 1.5)
        door_y = rng.uniform(-(w / 2 - dw / 2 - 0.2), w / 2 - dw / 2 - 0.2)
        pose = (rng.uniform(0.6, dep - 0.6), rng.uniform(-(w / 2 - 0.6), w / 2 - 0.6), rng.uniform(-math.pi, math.pi))
        sonar, memory = driven(room(w, dep, door_y, dw), pose, k, 0.0, math.radians(60.0), rng)
        st = perceive(sonar, memory)
        tx, ty = to_robot((dep, door_y), pose)
        truth = math.atan2(ty, tx)
        errs = [angle_error_deg(o.bearing, truth) for o in st.openings]
        if errs and min(errs) < 20.0:
            found += 1
            bearing.append(min(errs))
    return {"found": np.array(found / n), "bearing": np.array(bearing)}


# ----------------------------------------------------------------------------- tests


@pytest.fixture(scope="module")
def hallways() -> dict[str, np.ndarray]:
    return measure_hallways(seed=1)


def test_hallway_axis_width_offset_within_bounds(hallways: dict[str, np.ndarray]) -> None:
    assert hallway_passes(hallways), {k: (np.median(v), np.percentile(v, 95)) for k, v in hallways.items()}


def test_a_rotated_axis_fails_the_hallway_bounds() -> None:
    def rotated(sonar: np.ndarray, memory: ScanMemory | None) -> Structure:
        st = perceive(sonar, memory)
        axis = None if st.axis is None else st.axis + math.radians(5.0)
        return Structure(st.walls, axis, st.width, st.offset, st.openings, st.ahead, st.end, st.hallway)

    def axis_ray_width(sonar: np.ndarray, memory: ScanMemory | None) -> Structure:
        st = perceive(sonar, memory)
        width = None if st.width is None else st.width - 0.3  # the axis-ray fit's bias, uncorrected
        return Structure(st.walls, st.axis, width, st.offset, st.openings, st.ahead, st.end, st.hallway)

    assert not hallway_passes(measure_hallways(seed=1, n=100, estimator=rotated))
    assert not hallway_passes(measure_hallways(seed=1, n=100, estimator=axis_ray_width))


def test_another_seed_gives_other_poses(hallways: dict[str, np.ndarray]) -> None:
    other = measure_hallways(seed=2, n=50)
    assert not np.array_equal(other["width"], hallways["width"][: other["width"].shape[0]])


def test_noiseless_hallway_is_exact() -> None:
    for yaw_deg, y in ((0.0, 0.0), (30.0, 0.3), (-40.0, -0.5)):
        yaw = math.radians(yaw_deg)
        st = perceive(sonar_scan(straight_hallway(2.5), (0.0, y, yaw)))
        assert st.axis is not None and st.width is not None and st.offset is not None
        assert angle_error_deg(st.axis, -yaw, math.pi) < 0.3
        assert abs(st.width - 2.5) < 0.03  # Eq 1: no cone bias left
        assert abs(st.offset - y) < 0.03
        assert st.hallway is not None and st.walls[st.hallway[0]].side * math.cos(st.axis) > 0
        assert not st.openings


def test_plain_hallway_invents_no_openings(hallways: dict[str, np.ndarray]) -> None:
    assert float(hallways["fp"]) <= BOUNDS["plain_fp_ring_max"]
    assert measure_plain_memory(seed=3) <= BOUNDS["plain_fp_memory_max"]


def test_door_beside_the_robot_is_found() -> None:
    m = measure_doors(seed=5)
    assert float(m["found"]) >= BOUNDS["door_found_min"], float(m["found"])
    assert np.median(m["bearing"]) <= BOUNDS["door_bearing_median_deg"], np.median(m["bearing"])
    assert np.median(m["width"]) <= BOUNDS["door_width_median_m"], np.median(m["width"])


def doors_pass(m: dict[str, np.ndarray]) -> bool:
    return bool(
        float(m["found"]) >= BOUNDS["door_found_min"]
        and np.median(m["bearing"]) <= BOUNDS["door_bearing_median_deg"]
        and np.median(m["width"]) <= BOUNDS["door_width_median_m"]
    )


def test_door_bearings_turned_by_ten_degrees_fail_the_door_bounds() -> None:
    def turned(sonar: np.ndarray, memory: ScanMemory | None) -> Structure:
        st = perceive(sonar, memory)
        ops = tuple(dataclasses.replace(o, bearing=o.bearing + math.radians(10.0)) for o in st.openings)
        return dataclasses.replace(st, openings=ops)

    assert doors_pass(measure_doors(seed=5, n=60))
    assert not doors_pass(measure_doors(seed=5, n=60, estimator=turned))


@pytest.mark.parametrize("kind", ["L", "T"])
def test_branch_ahead_is_found(kind: str) -> None:
    m = measure_ends(kind, seed=11)
    assert float(m["found"]) >= BOUNDS[f"{kind}_found_min"], float(m["found"])
    assert np.median(m["bearing"]) <= BOUNDS["branch_bearing_median_deg"], np.median(m["bearing"])


def test_dead_end_has_no_opening_and_its_end_is_found() -> None:
    m = measure_ends("D", seed=13)
    assert float(m["clean"]) >= BOUNDS["dead_end_clean_min"], float(m["clean"])
    assert np.mean(np.isfinite(m["end"])) >= BOUNDS["dead_end_found_min"], np.mean(np.isfinite(m["end"]))
    assert np.median(m["end"]) <= BOUNDS["dead_end_error_median_m"], np.median(m["end"])


def test_room_door_found_while_turning_in_place() -> None:
    m = measure_rooms(seed=17)
    assert float(m["found"]) >= BOUNDS["room_door_found_min"], float(m["found"])
    assert np.median(m["bearing"]) <= BOUNDS["room_door_bearing_median_deg"], np.median(m["bearing"])


def test_no_echo_anywhere_reads_no_structure() -> None:
    st = perceive(np.full(16, SONAR_MAX_RANGE))
    assert st.walls == () and st.openings == () and st.axis is None and st.width is None
    assert st.ahead == SONAR_MAX_RANGE and st.end is None


def test_far_walls_of_a_big_room_are_no_hallway() -> None:
    segs = np.array([[[-3.5, -3.5], [3.5, -3.5]], [[3.5, -3.5], [3.5, 3.5]], [[3.5, 3.5], [-3.5, 3.5]],
                     [[-3.5, 3.5], [-3.5, -3.5]]])
    rng = np.random.default_rng(4)
    for _ in range(20):
        st = perceive(noisy_ring(segs, (rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-3, 3)), rng))
        assert st.axis is None and st.width is None


def test_memory_moves_rings_by_the_commanded_arc() -> None:
    """Each kept ring's sonar poses equal the sonar poses at the robot's earlier poses, seen from the
    last pose (the poses integrated here tick by tick, independently of Eq 5)."""
    v, omega, k = 0.4, math.radians(50.0), 5
    memory = ScanMemory(k)
    poses = [(0.0, 0.0, 0.0)]
    for _ in range(k - 1):
        x, y, yaw = poses[-1]
        sub = 1000
        for _ in range(sub):  # fine Euler steps of the same command
            x += v * CONTROL_DT / sub * math.cos(yaw)
            y += v * CONTROL_DT / sub * math.sin(yaw)
            yaw += omega * CONTROL_DT / sub
        poses.append((x, y, yaw))
    for _ in poses:
        memory.push(np.full(16, 1.0), v, omega)
    rings = memory.rings()
    assert len(rings) == k
    last = poses[-1]
    for (pos, head, _), pose in zip(rings, poses, strict=True):
        c, s = math.cos(pose[2]), math.sin(pose[2])
        world = np.stack([pose[0] + c * SONAR_POSES[:, 0] - s * SONAR_POSES[:, 1],
                          pose[1] + s * SONAR_POSES[:, 0] + c * SONAR_POSES[:, 1]], axis=1)
        expect = np.array([to_robot((float(p[0]), float(p[1])), last) for p in world])
        np.testing.assert_allclose(pos, expect, atol=1e-4)
        np.testing.assert_allclose(head, SONAR_POSES[:, 2] + pose[2] - last[2], atol=1e-9)
    memory.reset()
    assert len(memory) == 0


def test_memory_ring_equal_to_the_current_is_not_counted_twice() -> None:
    rng = np.random.default_rng(6)
    sonar, memory = driven(straight_hallway(2.0), (0.0, 0.1, 0.2), 1, 0.3, 0.0, rng)
    assert perceive(sonar, memory) == perceive(sonar)


def test_bad_sonar_input_is_refused() -> None:
    with pytest.raises(ValueError, match="expected at least 16 ranges"):
        perceive(np.zeros(5))
    with pytest.raises(ValueError, match="k must be >= 1"):
        ScanMemory(0)


# ----------------------------------------------------------------------------- figures and timing


def time_perceive(repeats: int = 5, number: int = 200) -> dict[str, float]:
    """Best processor time per :func:`perceive` call (microseconds; the process's own CPU time, so that
    other work on a shared machine does not count): one ring, and with 4 and 8 kept rings."""
    rng = np.random.default_rng(0)
    segs = door_hallway(2.0, 0.0, 1.0, 1, 4.0, 4.0)
    out = {}
    for k in (1, 4, 8):
        sonar, memory = driven(segs, (0.0, 0.1, 0.2), k, 0.3, 0.0, rng)
        mem = memory if k > 1 else None
        timer = timeit.Timer(lambda: perceive(sonar, mem), timer=time.process_time)  # noqa: B023
        best = min(timer.repeat(number=number, repeat=repeats))
        out[f"rings_{k}_us"] = best / number * 1e6
    return out


def figures() -> dict[str, float]:
    """Every figure the bounds check, as measured."""
    h = measure_hallways(seed=1)
    d = measure_doors(seed=5)
    f: dict[str, float] = {
        "hall_axis_median_deg": float(np.median(h["axis"])), "hall_axis_p95_deg": float(np.percentile(h["axis"], 95)),
        "hall_width_median_m": float(np.median(h["width"])), "hall_width_p95_m": float(np.percentile(h["width"], 95)),
        "hall_offset_median_m": float(np.median(h["offset"])), "hall_found": float(h["found"]),
        "plain_fp_ring": float(h["fp"]), "plain_fp_memory": measure_plain_memory(seed=3),
        "door_found": float(d["found"]), "door_bearing_median_deg": float(np.median(d["bearing"])),
        "door_width_median_m": float(np.median(d["width"])),
    }  # fmt: skip
    for kind, seed in (("L", 11), ("T", 11), ("D", 13)):
        m = measure_ends(kind, seed)
        f[f"{kind}_found"] = float(m["found"])
        f[f"{kind}_clean"] = float(m["clean"])
        if m["bearing"].size:
            f[f"{kind}_bearing_median_deg"] = float(np.median(m["bearing"]))
        f[f"{kind}_end_found"] = float(np.mean(np.isfinite(m["end"])))
        f[f"{kind}_end_error_median_m"] = float(np.median(m["end"]))
    r = measure_rooms(seed=17)
    f["room_door_found"] = float(r["found"])
    f["room_door_bearing_median_deg"] = float(np.median(r["bearing"]))
    return f


if __name__ == "__main__":
    for name, value in {**figures(), **time_perceive()}.items():
        print(f"{name:32s} {value:8.3f}")
    sys.exit(0)
