"""The robot description: one table, read by the simulator and the reactive layer alike."""

import math

import numpy as np

from episodic_air import robot
from episodic_air.behavior import schemata, sensor_check
from episodic_air.world import pioneer

# ARIA p2dx.p, by hand: sonar headings in degrees, ARIA order.
ARIA_HEADINGS_DEG = [90, 50, 30, 10, -10, -30, -50, -90, -90, -130, -150, -170, 170, 150, 130, 90]


def test_sonar_angles_are_aria_headings() -> None:
    np.testing.assert_allclose(np.degrees(robot.SONAR_ANGLES), ARIA_HEADINGS_DEG, atol=1e-12)
    np.testing.assert_array_equal(robot.SONAR_ANGLES, robot.SONAR_POSES[:, 2])


def test_bumper_sectors_cover_the_hull() -> None:
    assert robot.BUMPER_ANGLES.shape == (robot.N_BUMPERS,)
    np.testing.assert_allclose(np.diff(robot.BUMPER_ANGLES), math.radians(22.5), rtol=1e-12)
    assert robot.BUMPER_ANGLES[0] == 0.0  # sector 0 faces forward
    for k, a in enumerate(robot.BUMPER_ANGLES):
        assert pioneer.bumper_sector(a) == k


def test_one_table_for_world_and_behavior() -> None:
    # The simulator and the schemata read the same objects, not copies that could drift apart.
    assert schemata.SONAR_ANGLES is robot.SONAR_ANGLES is sensor_check.SONAR_ANGLES
    assert schemata.BUMPER_ANGLES is robot.BUMPER_ANGLES is pioneer.BUMPER_ANGLES
    assert pioneer.SONAR_POSES is robot.SONAR_POSES


def test_counts_limits_and_period() -> None:
    assert robot.OBS_DIM == robot.N_SONARS + robot.N_BUMPERS == 32
    assert robot.CONTROL_DT == 0.1  # exactly: 10 physics steps of 0.01 s
    assert robot.ticks_in(300.0) == 3000 and robot.ticks_in(0.25) == 2
    assert robot.READING_FULL_SCALE == (5.0,) * 16 + (1.0,) * 16
    assert (robot.MAX_V, round(math.degrees(robot.MAX_OMEGA), 9)) == (0.5, 100.0)


def test_robot_is_a_leaf() -> None:
    import ast
    from pathlib import Path

    tree = ast.parse(Path(robot.__file__).read_text(encoding="utf-8"))
    imported = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    imported += [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert not [m for m in imported if m.startswith("episodic_air")]


def test_twin_sonars_are_the_pairs_of_one_heading() -> None:
    """By hand from the ARIA table: 0 and 15 look left (+90 deg), 7 and 8 right; no other two sonars
    share a heading (a naive loop over every pair)."""
    assert robot.TWIN_SONARS == (0, 15, 7, 8)
    same = {(i, j) for i in range(16) for j in range(i + 1, 16)
            if math.isclose(math.degrees(robot.SONAR_ANGLES[i]), math.degrees(robot.SONAR_ANGLES[j]))}
    assert same == {(0, 15), (7, 8)}
