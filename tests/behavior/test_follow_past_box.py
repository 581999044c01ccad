"""``follow_hallway`` past a box in narrow hallways, in the simulator (MuJoCo contact, noisy sonars).

A 0.4 m box 0.3 hallway widths off the centre line (as ``perturbed`` places it) leaves a gap of about
1-1.1 m in a 1.6-1.7 m hallway; the robot is 0.5 m across. The references: the true pose, and the same
starts driven with Arkin's radial repulsion (``beside = "push"``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from episodic_air.behavior.behavior import Behavior
from episodic_air.behavior.schemata import SchemaError, beside_path, make_schema
from episodic_air.behavior.subsystem import BehaviorSubsystem, default_library
from episodic_air.robot import SONAR_ANGLES, SONAR_POSES
from episodic_air.world.maps import Obstacle, map_from_dict
from episodic_air.world.noisy import simulation_with_noise

PASSED_M = 1.5


def _hallway_map(width: float) -> object:
    return map_from_dict({
        "name": f"hallway {width}",
        "hallways": [{"name": "main", "x": [0.0, 16.0], "y": [0.0, width]}],
        "rooms": [{"number": 1, "x": [12.0, 16.0], "y": [width, width + 4.0],
                   "door": {"center": [14.0, width], "width": 1.0}}],
    })


def _radial(library: dict[str, Behavior]) -> dict[str, Behavior]:
    """The library with ``follow_hallway``'s avoidance radial (no ``beside``)."""
    spec = [[name, {k: v for k, v in params.items() if k != "beside"}]
            for name, params in (s.spec for s in library["follow_hallway"].schemata)]
    assert spec != [s.spec for s in library["follow_hallway"].schemata]
    return {**library, "follow_hallway": Behavior.from_spec("follow_hallway", spec, keeps_course=True)}


def _pass(office: object, box: Obstacle, start: tuple[float, float, float], scale: float, seed: int,
          library: dict[str, Behavior]) -> tuple[bool, float]:
    """follow_hallway east from ``start``: (PASSED_M past the box within 60 s, heading error there, deg)."""
    sim = simulation_with_noise(office, seed, speed_scale=scale, extra_obstacles=(box,))
    obs = sim.reset(start)
    bs = BehaviorSubsystem()
    for _ in range(600):
        obs = sim.step(*bs.drive(library["follow_hallway"], bs.sense(obs)))
        if sim.truth.x >= box.center[0] + PASSED_M:
            break
    t = sim.truth
    return t.x >= box.center[0] + PASSED_M, abs(math.degrees(math.atan2(math.sin(t.yaw), math.cos(t.yaw))))


def test_an_echo_beside_the_path_against_a_wall_parallel_to_it() -> None:
    """A wall parallel to the robot's axis at lateral distance d: the front sonars' readings (the cone's
    outer edge meets it first) put the echo beside the path when d exceeds the robot's radius by the
    margin, on the path when d is under the radius; the back sonars never count."""
    half = math.radians(7.5)
    for d, beside in ((0.2, False), (0.6, True)):
        sonar = np.full(16, 5.0)
        for i in range(8):
            a = abs(SONAR_ANGLES[i])
            if a > 1e-6:
                sonar[i] = (d - abs(SONAR_POSES[i, 1])) / math.sin(min(a + half, math.pi / 2))
        got = beside_path(sonar)[[1, 2, 5, 6]]
        assert np.all(got == 1.0) if beside else np.all(got == 0.0), (d, got)
    assert np.all(beside_path(np.full(16, 0.3))[8:] == 0.0)
    with pytest.raises(SchemaError, match="'beside' expected 'push' or 'lateral'"):
        make_schema("AvoidObstacle", beside="sideways")


@pytest.mark.parametrize("width", [1.6, 1.7, 2.0])
def test_follow_hallway_passes_a_box_through_the_gap_beside_it(width: float) -> None:
    """From 2.5-3.5 m before the box (+-0.3 m across, +-15 deg), the drive's speed scaled 0.7-1.3:
    every start gets 1.5 m past the box within 60 s, heading within 45 deg of the hallway; with the radial
    repulsion the narrowest gaps hold some starts before the box (the gap's sides sum into a push back)."""
    rng = np.random.default_rng(int(width * 100))
    office = _hallway_map(width)
    lateral = {b.name: b for b in default_library()}
    radial = _radial(lateral)
    held_radial = 0
    errors = []
    for k in range(6):
        side = 1.0 if k % 2 else -1.0
        box = Obstacle(center=(6.0, width / 2 + side * 0.3 * width), size=(0.4, 0.4),
                       yaw=float(rng.uniform(0, math.pi / 2)))
        start = (6.0 - float(rng.uniform(2.5, 3.5)), width / 2 + float(rng.uniform(-0.3, 0.3)),
                 math.radians(float(rng.uniform(-15, 15))))
        scale, seed = float(rng.uniform(0.7, 1.3)), int(rng.integers(2**31))
        passed, err = _pass(office, box, start, scale, seed, lateral)
        assert passed and err < 45.0, (k, passed, err)
        errors.append(err)
        if width < 1.65:
            held_radial += not _pass(office, box, start, scale, seed, radial)[0]
    assert len(set(np.round(errors, 3))) > 1  # the starts differ
    if width < 1.65:
        assert held_radial >= 1
