"""Pioneer 2-DX geometry and limits (ARIA ``p2dx.p``; see ``DESIGN.md``).

All lengths in metres, angles in radians, in the robot frame: origin at the drive axle, x forward,
y to the left. Nothing here touches MuJoCo; the simulator and the numpy ray caster both read it.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "BUMPER_ANGLES",
    "BODY_LENGTH",
    "BODY_WIDTH",
    "CONTROL_DT",
    "MASS",
    "MAX_OMEGA",
    "MAX_V",
    "N_BUMPERS",
    "N_SONARS",
    "OBS_DIM",
    "PHYSICS_DT",
    "PHYSICS_STEPS_PER_TICK",
    "ROBOT_RADIUS",
    "SONAR_BEAM_WIDTH",
    "SONAR_HEIGHT",
    "SONAR_MAX_RANGE",
    "SONAR_POSES",
    "SONAR_RAYS",
    "bumper_sector",
    "sonar_rays_world",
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

_ARIA_P2DX = [
    (69, 136, 90), (114, 119, 50), (148, 78, 30), (166, 27, 10),
    (166, -27, -10), (148, -78, -30), (114, -119, -50), (69, -136, -90),
    (-157, -136, -90), (-203, -119, -130), (-237, -78, -150), (-255, -27, -170),
    (-255, 27, 170), (-237, 78, 150), (-203, 119, 130), (-157, 136, 90),
]  # fmt: skip
SONAR_POSES: np.ndarray = np.array([(x / 1000.0, y / 1000.0, math.radians(h)) for x, y, h in _ARIA_P2DX])
"""``(16, 3)``: transducer ``x, y`` (m) and heading (rad) in the robot frame, ARIA order."""
SONAR_POSES.setflags(write=False)

BUMPER_ANGLES: np.ndarray = np.arange(N_BUMPERS) * (2.0 * math.pi / N_BUMPERS)
"""Centre bearing (rad, robot frame, CCW from forward) of each of the 16 bumper sectors; sector k
covers ``[k - 1/2, k + 1/2] * 22.5 deg``. Sector 0 faces forward, 4 left, 8 back, 12 right."""
BUMPER_ANGLES.setflags(write=False)

PHYSICS_DT: float = 0.01
"""Physics step (s)."""
PHYSICS_STEPS_PER_TICK: int = 10
CONTROL_DT: float = PHYSICS_DT * PHYSICS_STEPS_PER_TICK
"""Control period (s): 10 Hz."""


def bumper_sector(bearing: float | np.ndarray) -> int | np.ndarray:
    """Index of the bumper sector covering ``bearing`` (rad, robot frame)."""
    k = np.floor(np.mod(np.asarray(bearing) + math.pi / N_BUMPERS, 2.0 * math.pi) / (2.0 * math.pi / N_BUMPERS))
    k = k.astype(int) % N_BUMPERS
    return int(k) if k.ndim == 0 else k


def sonar_rays_world(
    pose: tuple[float, float, float] | np.ndarray, rays: int = SONAR_RAYS, beam: float = SONAR_BEAM_WIDTH
) -> tuple[np.ndarray, np.ndarray]:
    """Origins ``(16, 2)`` and unit directions ``(16, rays, 2)`` of the sonar cones at ``pose = (x, y, yaw)``."""
    x, y, yaw = float(pose[0]), float(pose[1]), float(pose[2])
    c, s = math.cos(yaw), math.sin(yaw)
    ox = x + c * SONAR_POSES[:, 0] - s * SONAR_POSES[:, 1]
    oy = y + s * SONAR_POSES[:, 0] + c * SONAR_POSES[:, 1]
    offsets = np.linspace(-beam / 2.0, beam / 2.0, rays) if rays > 1 else np.zeros(1)
    ang = yaw + SONAR_POSES[:, 2:3] + offsets[None, :]
    return np.stack([ox, oy], axis=1), np.stack([np.cos(ang), np.sin(ang)], axis=2)
