"""The Pioneer 2-DX, described once (ARIA ``p2dx.p``; see ``DESIGN.md``): a leaf module.

Its sonar ring and bumpers, their ranges, the speed limits, the control period and the reading
count, for every layer that needs them: the simulator (:mod:`episodic_air.world`), the reactive
layer (:mod:`episodic_air.behavior`), the agent, the controllers, the CLI and the experiments. It
imports nothing of the package, so any of them can import it.

All lengths in metres, angles in radians, in the robot frame: origin at the drive axle, x forward,
y to the left. An observation is :data:`OBS_DIM` = 32 readings: :data:`N_SONARS` sonar ranges in
``[0, SONAR_MAX_RANGE]`` (ARIA order) then :data:`N_BUMPERS` bumpers in ``{0, 1}``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "BODY_LENGTH",
    "BODY_WIDTH",
    "BUMPER_ANGLES",
    "CONTROL_DT",
    "MASS",
    "MAX_OMEGA",
    "MAX_V",
    "N_BUMPERS",
    "N_SONARS",
    "OBS_DIM",
    "PHYSICS_DT",
    "PHYSICS_STEPS_PER_TICK",
    "READING_FULL_SCALE",
    "ROBOT_RADIUS",
    "SONAR_ANGLES",
    "SONAR_BEAM_WIDTH",
    "SONAR_HEIGHT",
    "SONAR_MAX_RANGE",
    "SONAR_POSES",
    "SONAR_RAYS",
    "TWIN_SONARS",
    "ticks_in",
]

ROBOT_RADIUS: float = 0.25
"""Collision radius of the hull (m)."""
BODY_WIDTH: float = 0.425
"""m."""
BODY_LENGTH: float = 0.511
"""m."""
MASS: float = 9.0
"""kg."""
MAX_V: float = 0.5
"""Maximum forward speed (m/s)."""
MAX_OMEGA: float = math.radians(100.0)
"""Maximum turn rate (rad/s)."""

N_SONARS: int = 16
N_BUMPERS: int = 16
OBS_DIM: int = N_SONARS + N_BUMPERS
"""Length of an observation: 16 sonar ranges (m) then 16 bumpers in {0, 1}."""

SONAR_MAX_RANGE: float = 5.0
"""m; no echo reads as this."""
SONAR_BEAM_WIDTH: float = math.radians(15.0)
"""Full width of the beam (rad), sampled by :data:`SONAR_RAYS` rays; the nearest hit is the reading."""
SONAR_RAYS: int = 5
"""Rays per sonar cone."""
SONAR_HEIGHT: float = 0.25
"""Height of the transducers above the floor (m); walls are 0.5 m high."""

READING_FULL_SCALE: tuple[float, ...] = (SONAR_MAX_RANGE,) * N_SONARS + (1.0,) * N_BUMPERS
"""The largest value of each reading: 5 m per sonar, 1 per bumper (what ``sampling.sensor_max``
is derived from when a configuration leaves it unset)."""

_ARIA_P2DX = [
    (69, 136, 90), (114, 119, 50), (148, 78, 30), (166, 27, 10),
    (166, -27, -10), (148, -78, -30), (114, -119, -50), (69, -136, -90),
    (-157, -136, -90), (-203, -119, -130), (-237, -78, -150), (-255, -27, -170),
    (-255, 27, 170), (-237, 78, 150), (-203, 119, 130), (-157, 136, 90),
]  # fmt: skip
SONAR_POSES: np.ndarray = np.array([(x / 1000.0, y / 1000.0, math.radians(h)) for x, y, h in _ARIA_P2DX])
"""``(16, 3)``: transducer ``x, y`` (m) and heading (rad) in the robot frame, ARIA order."""
SONAR_POSES.setflags(write=False)

SONAR_ANGLES: np.ndarray = np.ascontiguousarray(SONAR_POSES[:, 2])
"""``(16,)``: the heading (rad) of each sonar, robot frame; index = reading index."""
SONAR_ANGLES.setflags(write=False)

TWIN_SONARS: tuple[int, ...] = tuple(
    int(k) for i in range(N_SONARS) for j in range(i + 1, N_SONARS)
    if abs(SONAR_ANGLES[i] - SONAR_ANGLES[j]) < 1e-9 for k in (i, j))
"""The sonars that look the same way, pairwise (flat ``a1, b1, ...``): the side sonars fore and aft of
the axle, 0 and 15 (+90 deg), 7 and 8 (-90 deg)."""

BUMPER_ANGLES: np.ndarray = np.arange(N_BUMPERS) * (2.0 * math.pi / N_BUMPERS)
"""Centre bearing (rad, robot frame, CCW from forward) of each of the 16 bumper sectors; sector k
covers ``[k - 1/2, k + 1/2] * 22.5 deg``. Sector 0 faces forward, 4 left, 8 back, 12 right."""
BUMPER_ANGLES.setflags(write=False)

PHYSICS_DT: float = 0.01
"""Physics step (s)."""
PHYSICS_STEPS_PER_TICK: int = 10
CONTROL_DT: float = PHYSICS_DT * PHYSICS_STEPS_PER_TICK
"""Control period (s): 10 Hz (exactly 0.1 in float64)."""


def ticks_in(seconds: float) -> int:
    """The number of control ticks in ``seconds`` (rounded to the nearest tick)."""
    return int(round(seconds / CONTROL_DT))
