"""The doorway fit (Eq D1-D2) on rings of the project's ray caster, over random doors and poses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from episodic_air.behavior.doorway import fit_doorway
from episodic_air.world.raycast import box_segments, sonar_scan

WALL = 0.1  # m, the generated buildings' walls


def _doorway(width: float, hallway: float, left: float, right: float) -> np.ndarray:
    """A room's wall along x = 0 (faces at -0.05 and +0.05) with a gap y in [-width/2, width/2], a
    hallway's far wall ``hallway`` beyond it and the room's side walls ``left`` / ``right`` of the gap's centre."""
    t = WALL / 2
    boxes = [[(-t, width / 2), (t, width / 2), (t, 20), (-t, 20)],
             [(-t, -20), (t, -20), (t, -width / 2), (-t, -width / 2)],
             [(hallway, -20), (hallway + WALL, -20), (hallway + WALL, 20), (hallway, 20)],
             [(-10, left), (0, left), (0, left + WALL), (-10, left + WALL)],
             [(-10, -right - WALL), (0, -right - WALL), (0, -right), (-10, -right)]]
    return box_segments(np.array(boxes, dtype=float))


def _trial(rng: np.random.Generator) -> tuple[float, float, float, object]:
    """One random door and approach: (the caller's error along the wall, along the normal, the width, the fit)."""
    width = rng.uniform(0.8, 1.5)
    seg = _doorway(width, rng.uniform(1.6, 3.5), rng.uniform(width / 2 + 0.05, 4.0), rng.uniform(width / 2 + 0.05, 4.0))
    depth, lateral, phi0 = rng.uniform(0.4, 1.2), rng.uniform(-0.35, 0.35), math.radians(rng.uniform(-10, 10))
    guess_u, guess_v = rng.normal(0.0, 0.1), rng.normal(0.0, 0.2)  # where the caller believes the door is, off
    rings = []
    for turn in np.linspace(-30.0, 0.0, 8):  # squaring up: the last 30 deg of a turn in place
        phi = phi0 + math.radians(turn)
        r = sonar_scan(seg, (-WALL / 2 - depth, lateral, phi))
        r = np.clip(r + rng.normal(0.0, 0.05, r.shape), 0.0, 5.0)
        r[rng.random(r.shape) < 0.02] = 5.0  # dropouts
        rings.append((r, phi, -depth - guess_u, lateral - guess_v))
    return guess_v, guess_u, width, fit_doorway(rings)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_gap_is_placed_along_its_wall_over_random_doors_and_poses(seed: int) -> None:
    rng = np.random.default_rng(seed)
    centre_err, width_err, face_err, found = [], [], [], 0
    for _ in range(60):
        guess_v, guess_u, width, fit = _trial(rng)
        if fit is None:
            continue
        found += 1
        centre_err.append(abs(fit.centre + guess_v))  # the gap's centre is at v = -guess_v in the caller's frame
        width_err.append(abs(fit.width - width))
        face_err.append(abs(fit.distance + guess_u))
    assert found >= 54  # 90 % of approaches pin the gap down
    # the caller's guess was off by 0.2 m (sd) along the wall; the fit's error is a few centimetres
    assert np.median(centre_err) < 0.03 and np.percentile(centre_err, 90) < 0.06
    assert np.median(width_err) < 0.05 and np.median(face_err) < 0.04


def test_a_noise_free_centred_door_by_hand_and_a_ring_with_no_gap() -> None:
    seg = _doorway(1.0, 2.5, 2.0, 2.0)
    rings = [(sonar_scan(seg, (-WALL / 2 - 0.7, 0.0, math.radians(a))), math.radians(a), -0.7, 0.0)
             for a in (-20.0, -14.0, -8.0, -4.0, 0.0, 4.0, 8.0, 14.0)]
    fit = fit_doorway(rings)
    assert fit is not None and abs(fit.centre) <= 0.02 and abs(fit.width - 1.0) <= 0.06 and abs(fit.distance) <= 0.03
    # the caller's guess 0.15 m to the left of the door (the axle at v = -0.15): the gap is at v = -0.15
    shifted = fit_doorway([(r, phi, u, v - 0.15) for r, phi, u, v in rings])
    assert shifted is not None and abs(shifted.centre + 0.15) <= 0.02
    closed = box_segments(np.array([[(-0.05, -20), (0.05, -20), (0.05, 20), (-0.05, 20)]], dtype=float))
    wall_only = [(sonar_scan(closed, (-0.75, 0.0, 0.0)), 0.0, -0.7, 0.0)] * 4
    assert fit_doorway(wall_only) is None  # nothing looks through: no gap
    assert fit_doorway([]) is None



def _exits_with_the_scan_off(fits: int, shift: float, rooms: int = 8) -> list[bool]:
    """``exit_room`` from a room's middle (start_pose's jitter) through doors of at most 1 m of generated
    tuning buildings, the room scan's door moved ``shift`` m along its wall and the door placed again at
    most ``fits`` times: past the door's line (centre >= the hull's radius beyond it) and facing out
    within 45 deg, for the first ``rooms`` such rooms."""
    import episodic_air.behavior.manoeuvres as mn
    from episodic_air.behavior.door_scan import Door, DoorScan
    from episodic_air.buildings import building_map
    from episodic_air.experiments.manoeuvres import drive_manoeuvre
    from episodic_air.robot import ROBOT_RADIUS
    from episodic_air.world.noisy import noisy_simulation
    from episodic_air.world.simulation import start_pose

    scanned = DoorScan.door

    def off_door(self: DoorScan, walls: np.ndarray | None = None) -> Door | None:
        d = scanned(self, walls)
        if d is None:
            return None
        p = d.distance * np.array([math.cos(d.bearing), math.sin(d.bearing)])
        q = p + shift * np.array([-math.sin(d.wall_direction), math.cos(d.wall_direction)])
        return Door(math.atan2(q[1], q[0]), d.wall_direction, float(np.hypot(*q)), d.readings)

    saved = mn.MAX_DOOR_FITS
    mn.MAX_DOOR_FITS, DoorScan.door = fits, off_door  # type: ignore[method-assign]
    out: list[bool] = []
    try:
        for seed in range(40):
            office = building_map(seed)
            for room_id, room in sorted(office.rooms.items()):
                if room.door.width > 1.0 or len(out) >= rooms:
                    continue
                sim = noisy_simulation(office, 1000 * seed + room_id)
                pose = start_pose(office, room_id, np.random.default_rng(100 * seed + room_id))
                drive_manoeuvre(sim, "exit_room", pose)
                t, (nx, ny) = sim.truth, room.door.normal
                beyond = (t.x - room.door.center[0]) * nx + (t.y - room.door.center[1]) * ny
                off = abs(math.atan2(math.sin(t.yaw - math.atan2(ny, nx)), math.cos(t.yaw - math.atan2(ny, nx))))
                out.append(bool(beyond >= ROBOT_RADIUS and off <= math.radians(45.0)))
            if len(out) >= rooms:
                break
    finally:
        mn.MAX_DOOR_FITS, DoorScan.door = saved, scanned  # type: ignore[method-assign]
    return out


def test_a_door_the_scan_placed_off_is_passed_once_placed_again_from_near() -> None:
    # doors of 0.8-1.0 m leave the 0.5 m hull 0.15-0.25 m either side; the scan's door put 0.25 m off
    placed_again = _exits_with_the_scan_off(12, 0.25) + _exits_with_the_scan_off(12, -0.25)
    scan_only = _exits_with_the_scan_off(0, 0.25) + _exits_with_the_scan_off(0, -0.25)
    # measured: 13 of 16 placed again, 10 of 16 on the scan's place alone
    assert sum(placed_again) >= 12 and sum(placed_again) >= sum(scan_only) + 2
