"""The MuJoCo Pioneer: sonar against an independent numpy caster, walls and bumpers, determinism,
noise, limits, speed scale, start poses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from episodic_air.world.maps import Obstacle, OfficeMap, load_map
from episodic_air.world.pioneer import (
    MAX_OMEGA,
    MAX_V,
    N_SONARS,
    OBS_DIM,
    ROBOT_RADIUS,
    SONAR_MAX_RANGE,
    bumper_sector,
    sonar_rays_world,
)
from episodic_air.world.raycast import cast_rays, map_segments, sonar_scan
from episodic_air.world.simulation import OfficeSimulation, start_pose


@pytest.fixture(scope="module")
def office() -> OfficeMap:
    return load_map("office")


@pytest.fixture(scope="module")
def sim(office: OfficeMap) -> OfficeSimulation:
    return OfficeSimulation(office, seed=0)


def _clear(office: OfficeMap, x: float, y: float, margin: float) -> bool:
    b = office.wall_boxes()
    dx = np.maximum(np.maximum(b[:, 0] - x, x - b[:, 2]), 0.0)
    dy = np.maximum(np.maximum(b[:, 1] - y, y - b[:, 3]), 0.0)
    inside = office.room_at(x, y) is not None or office.in_hallway(x, y)
    return inside and bool(np.hypot(dx, dy).min() > margin)


def _grid_poses(office: OfficeMap) -> list[tuple[float, float, float]]:
    poses = []
    for x in np.arange(0.4, 34.0, 1.3):
        for y in np.arange(-0.6, 9.0, 0.9):
            if _clear(office, x, y, ROBOT_RADIUS + 0.05):
                yaw = (x * 1.7 + y * 2.3) % (2 * math.pi) - math.pi
                poses.append((float(x), float(y), float(yaw)))
    return poses


def test_numpy_caster_on_a_hand_case() -> None:
    seg = np.array([[[2.0, -1.0], [2.0, 1.0]]])
    d = cast_rays(np.zeros((3, 2)), np.array([[1.0, 0.0], [math.cos(0.3), math.sin(0.3)], [-1.0, 0.0]]), seg, 5.0)
    np.testing.assert_allclose(d, [2.0, 2.0 / math.cos(0.3), 5.0])


def test_sonar_agrees_with_numpy_caster_over_a_grid_of_poses(office: OfficeMap, sim: OfficeSimulation) -> None:
    outlines = map_segments(office, outline=True)
    centres = map_segments(office, outline=False)
    poses = _grid_poses(office)
    assert len(poses) > 60
    hits = 0
    for pose in poses:
        obs = sim.reset(pose)
        mj = obs[:N_SONARS]
        # against the wall boxes as MuJoCo has them: exact up to rounding
        np.testing.assert_allclose(mj, sonar_scan(outlines, pose), atol=1e-6, err_msg=str(pose))
        # against the wall centre lines: never farther, and within the wall thickness head-on
        ref = sonar_scan(centres, pose)
        assert np.all(mj <= ref + 1e-9)
        head_on = sonar_scan(centres, pose, rays=1)
        near = head_on < SONAR_MAX_RANGE
        hits += int(near.sum())
        assert np.median(np.abs(mj - ref)[ref < SONAR_MAX_RANGE]) <= office.wall_thickness
    assert hits > 10 * len(poses)


def test_sonar_agrees_while_driving_and_with_obstacles(office: OfficeMap) -> None:
    extra = (Obstacle((20.0, 0.0), (0.4, 0.6), math.radians(30)),)
    s = OfficeSimulation(office, seed=1, extra_obstacles=extra)
    segs = map_segments(office, extra_obstacles=extra)
    s.reset((23.0, 0.0, math.pi))
    assert s.observation[3] < 3.0  # the new box is seen ahead
    for k in range(40):
        obs = s.step(0.3, 0.4 * math.sin(k / 5))
        np.testing.assert_allclose(obs[:N_SONARS], sonar_scan(segs, s.pose), atol=1e-6)


@pytest.mark.parametrize(
    ("yaw_deg", "v", "sector"),
    [(0.0, 0.5, 0), (180.0, -0.5, 8), (30.0, 0.5, 15), (-30.0, 0.5, 1), (90.0, 0.0, None)],
)
def test_wall_stops_robot_and_facing_bumper_fires(
    office: OfficeMap, yaw_deg: float, v: float, sector: int | None
) -> None:
    s = OfficeSimulation(office, seed=0)
    s.reset((32.0, 3.0, math.radians(yaw_deg)))
    limit = 34.0 - office.wall_thickness / 2 - ROBOT_RADIUS  # the east wall of Room 8
    first = None
    for _ in range(80):
        obs = s.step(v, 0.0)
        assert s.pose[0] <= limit + 0.01
        if first is None and obs[N_SONARS:].any():
            first = obs[N_SONARS:].copy()
    if sector is None:
        assert first is None and s.truth.collisions == 0
        return
    assert first is not None
    fired = set(np.flatnonzero(first))
    assert sector in fired and fired <= {(sector - 1) % 16, sector, (sector + 1) % 16}
    assert s.pose[0] > limit - 0.02  # it got to the wall and stays there
    assert s.truth.bumped and s.truth.collisions == 1
    assert np.all(np.isin(obs[N_SONARS:], (0.0, 1.0)))


def test_turning_away_from_the_wall_frees_the_robot(office: OfficeMap) -> None:
    s = OfficeSimulation(office, seed=0)
    s.reset((33.5, 3.0, 0.0))
    for _ in range(20):
        s.step(0.5, 0.0)
    assert s.truth.bumped
    for _ in range(20):
        s.step(0.0, MAX_OMEGA)  # turning in place against a wall is possible (frictionless hull)
    assert abs(s.pose[2]) > math.radians(150)
    for _ in range(20):
        s.step(0.5, 0.0)
    assert not s.truth.bumped and s.pose[0] < 33.0 and s.truth.collisions == 1


def _run(seed: int, office: OfficeMap) -> tuple[np.ndarray, np.ndarray]:
    s = OfficeSimulation(office, seed=seed, sonar_noise_sigma=0.05, dropout_prob=0.05, speed_scale=1.1)
    cmd = np.random.default_rng(42)
    s.reset((24.0, 3.0, -math.pi / 2))
    poses, obs = [], []
    for _ in range(150):
        obs.append(s.step(cmd.uniform(-0.2, 0.5), cmd.uniform(-1.5, 1.5)))
        poses.append(s.data.qpos[:3].copy())
    return np.array(poses), np.array(obs)


def test_same_seed_same_trajectory_bit_for_bit(office: OfficeMap) -> None:
    p1, o1 = _run(7, office)
    p2, o2 = _run(7, office)
    assert np.array_equal(p1, p2) and np.array_equal(o1, o2)
    _, o3 = _run(8, office)
    assert not np.array_equal(o1, o3)
    assert o1.shape == (150, OBS_DIM) and o1.dtype == np.float64


def test_noise_and_dropouts(office: OfficeMap) -> None:
    pose = (24.0, 3.0, 0.3)
    clean = OfficeSimulation(office, seed=0).reset(pose)[:N_SONARS]
    noisy = OfficeSimulation(office, seed=3, sonar_noise_sigma=0.05)
    diffs = np.array([noisy.reset(pose)[:N_SONARS] - clean for _ in range(200)])
    assert abs(diffs.mean()) < 0.01 and 0.045 < diffs.std() < 0.055
    drop = OfficeSimulation(office, seed=3, dropout_prob=0.25)
    rd = np.array([drop.reset(pose)[:N_SONARS] for _ in range(200)])
    assert 0.2 < np.mean(rd == SONAR_MAX_RANGE) < 0.3
    assert np.all((rd == SONAR_MAX_RANGE) | (rd == clean))
    with pytest.raises(ValueError):
        OfficeSimulation(office, seed=0, dropout_prob=1.5)


def test_limits_and_speed_scale(office: OfficeMap) -> None:
    fast = OfficeSimulation(office, seed=0)
    fast.reset((5.0, 0.0, 0.0))
    for _ in range(20):
        fast.step(10.0, 0.0)
    v, _ = fast.velocity
    assert v == pytest.approx(MAX_V, abs=1e-3)
    fast.reset((5.0, 0.0, 0.0))
    for _ in range(5):
        fast.step(0.0, 10.0)
    assert fast.velocity[1] == pytest.approx(MAX_OMEGA, abs=1e-3)
    slow = OfficeSimulation(office, seed=0, speed_scale=0.5)
    slow.reset((5.0, 0.0, 0.0))
    fast.reset((5.0, 0.0, 0.0))
    for _ in range(30):
        slow.step(0.4, 0.0)
        fast.step(0.4, 0.0)
    assert slow.truth.distance == pytest.approx(0.5 * fast.truth.distance, rel=0.03)
    assert fast.truth.time == pytest.approx(3.0)
    assert fast.truth.room is None and fast.truth.distance == pytest.approx(0.4 * 3.0, abs=0.05)


def test_start_pose_and_truth(office: OfficeMap) -> None:
    rng = np.random.default_rng(0)
    for _ in range(50):
        x, y, yaw = start_pose(office, 8, rng)
        assert office.room_at(x, y) == 8
        cx, cy = office.rooms[8].center
        assert abs(x - cx) <= 0.3 and abs(y - cy) <= 0.3
        to_door = math.atan2(1.0 - cy, 32.0 - cx)
        assert abs((yaw - to_door + math.pi) % (2 * math.pi) - math.pi) <= math.radians(15) + 1e-9
    s = OfficeSimulation(office, seed=0)
    s.reset((32.0, 3.0, 0.0))
    t = s.truth
    assert (t.room, t.distance, t.time, t.collisions, t.bumped) == (8, 0.0, 0.0, 0, False)
    assert t.pose == (32.0, 3.0, 0.0)


def test_geometry_helpers() -> None:
    assert bumper_sector(0.0) == 0 and bumper_sector(math.pi / 2) == 4 and bumper_sector(-math.pi / 2) == 12
    assert bumper_sector(math.radians(11.0)) == 0 and bumper_sector(math.radians(12.0)) == 1
    o, d = sonar_rays_world((0.0, 0.0, 0.0))
    np.testing.assert_allclose(o[0], [0.069, 0.136])
    np.testing.assert_allclose(d[0, 2], [0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(d, axis=2), 1.0)


def test_a_waypoint_follower_on_ground_truth_drives_room_8_to_room_2(office: OfficeMap) -> None:
    """The world is drivable: centre -> door -> hallway centre line -> door -> centre, no bumps."""
    s = OfficeSimulation(office, seed=0, sonar_noise_sigma=0.05, dropout_prob=0.02)
    s.reset(start_pose(office, 8, np.random.default_rng(0)))
    d8, d2 = office.door_of(8), office.door_of(2)
    route = [
        d8.inside(0.6),
        d8.outside(0.2),
        office.hallway_point(8),
        office.hallway_point(2),
        d2.outside(0.2),
        d2.inside(0.6),
        office.rooms[2].center,
    ]
    k = 0
    while k < len(route) and s.time < 120.0:
        x, y, yaw = s.pose
        gx, gy = route[k]
        if math.hypot(gx - x, gy - y) < 0.15:
            k += 1
            continue
        err = (math.atan2(gy - y, gx - x) - yaw + math.pi) % (2 * math.pi) - math.pi
        s.step(MAX_V * max(0.0, math.cos(err)) ** 4, 3.0 * err)
    t = s.truth
    assert t.room == 2 and t.collisions == 0
    assert 26.0 < t.distance < 32.0 and t.time < 80.0
